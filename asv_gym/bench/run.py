"""Running policies over a suite's families, one vector env per family."""

from __future__ import annotations

import sys
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from asv_gym.bench.metrics import FamilyResult, Sample, cluster_label, river_label
from asv_gym.env import TASK_DEFAULTS
from asv_gym.policies import Policy
from asv_gym.suites import Family, Suite
from asv_gym.vector import RiverVectorEnv


def family_env(
    suite: Suite, family: Family, seeds: Sequence[int], max_steps: int, **settings: Any
) -> RiverVectorEnv:
    """The vector env a family's episodes run in: one environment per seed, with the family's
    settings and ``settings`` on top (a render mode, which changes nothing of what happens, or a
    physics step, which does)."""
    params = {**family.env_params(suite.split), **settings}
    return RiverVectorEnv(len(seeds), family.scenario, max_steps=max_steps, **params)


def family_steps(
    policy: Policy, venv: RiverVectorEnv, seeds: Sequence[int], family: Family
) -> Iterator[np.ndarray]:
    """Steps ``venv`` under ``policy`` from the episodes seeded ``seeds`` until each environment's
    first episode has ended. Yields once after the reset (nothing has ended: an empty array),
    then after each step the environments whose first episode ended on it. The benchmark and its
    replays (:mod:`asv_gym.replay`) both step a family this way, so a replay sees the policy act
    on the same batches, bit for bit."""
    policy.start(family.name)
    obs, _ = venv.reset(seed=list(seeds))
    done = np.zeros(len(seeds), dtype=np.bool_)
    yield np.flatnonzero(done)
    while not done.all():
        obs, _, terminated, truncated, _ = venv.step(policy.act(obs, venv))
        ended = np.flatnonzero((terminated | truncated) & ~done)
        done[ended] = True
        yield ended


def run_family(
    policy: Policy,
    suite: Suite,
    family: Family,
    *,
    episodes: int | None = None,
    max_steps: int = TASK_DEFAULTS["max_steps"],
    samples: int = 2,
    **settings: Any,
) -> FamilyResult:
    """Runs ``policy`` on every episode of ``family`` (the first episode of each environment),
    with the family's settings and ``settings`` (e.g. ``physics_dt``) on top."""
    seeds = suite.seeds(family, episodes)
    venv = family_env(suite, family, seeds, max_steps, **settings)
    metrics: list[dict[str, Any] | None] = [None] * len(seeds)
    kept: list[Sample] = []
    for ended in family_steps(policy, venv, seeds, family):
        for i in ended:
            m = venv._final_metrics(int(i))
            if m is not None:
                m["seed"] = seeds[i]
                m["river"] = river_label(family, m["river_seed"])
                m["cluster"] = cluster_label(family, m["river_seed"], seeds[i])
            metrics[i] = m
            if i < samples and m is not None:
                left, right, obstacles = venv.scene(int(i))
                kept.append(Sample(seeds[i], venv.trail(int(i)), left, right, obstacles, m["end_reason"]))
    episodes_done = [m for m in metrics if m is not None]
    return FamilyResult(policy.name, family.name, seeds, episodes_done, sorted(kept, key=lambda s: s.seed))


def check_policies(
    policies: Sequence[Policy], suite: Suite, *, max_steps: int = TASK_DEFAULTS["max_steps"]
) -> None:
    """Before a run: raises ``ValueError`` if a family cannot be built with these settings or a
    policy was made for observations of another size than a family's (a model trained with
    other sensor settings), naming both."""
    for family in suite.families:
        venv = family_env(suite, family, [0], max_steps)
        (size,) = venv.single_observation_space.shape or (0,)
        for policy in policies:
            if policy.observation_size is not None and policy.observation_size != size:
                raise ValueError(
                    f"policy {policy.name!r} takes observations of {policy.observation_size} slots, but "
                    f"family {family.name!r} gives {size} (was it trained with other `rays` or `nearest`?)"
                )


def run_suite(
    policies: Sequence[Policy],
    suite: Suite,
    *,
    episodes: int | None = None,
    max_steps: int = TASK_DEFAULTS["max_steps"],
    progress: bool = True,
) -> list[FamilyResult]:
    """Runs every policy on every family of ``suite``."""
    results = []
    total = len(policies) * len(suite.families)
    for k, (policy, family) in enumerate((p, f) for p in policies for f in suite.families):
        if progress:
            print_progress(k, total, f"{policy.name} on {suite.id}/{family.name}")
        results.append(run_family(policy, suite, family, episodes=episodes, max_steps=max_steps))
    if progress:
        print_progress(total, total, "done")
    return results


def print_progress(done: int, total: int, what: str) -> None:
    """A one-line progress bar on stderr (a plain line per update when stderr is not a terminal)."""
    width = 30
    filled = width * done // max(total, 1)
    bar = f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {what}"
    if sys.stderr.isatty():
        end = "\n" if done == total else ""
        print(f"\r{bar[:100]:<100}", end=end, file=sys.stderr, flush=True)
    else:
        print(bar, file=sys.stderr, flush=True)
