"""Running policies over a suite's families, one vector env per family."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from asv_gym.bench.metrics import FamilyResult, Sample, cluster_label, river_label
from asv_gym.env import TASK_DEFAULTS
from asv_gym.policies import Policy
from asv_gym.suites import Family, Suite
from asv_gym.vector import RiverVectorEnv


def run_family(
    policy: Policy,
    suite: Suite,
    family: Family,
    *,
    episodes: int | None = None,
    max_steps: int = TASK_DEFAULTS["max_steps"],
    samples: int = 2,
) -> FamilyResult:
    """Runs ``policy`` on every episode of ``family`` (the first episode of each environment)."""
    seeds = suite.seeds(family, episodes)
    policy.start(family.name)
    venv = RiverVectorEnv(len(seeds), family.scenario, max_steps=max_steps, **family.env_params(suite.split))
    obs, _ = venv.reset(seed=seeds)
    done = np.zeros(len(seeds), dtype=np.bool_)
    metrics: list[dict[str, Any] | None] = [None] * len(seeds)
    kept: list[Sample] = []
    while not done.all():
        obs, _, terminated, truncated, _ = venv.step(policy.act(obs, venv))
        for i in np.flatnonzero((terminated | truncated) & ~done):
            m = venv._final_metrics(int(i))
            if m is not None:
                m["river"] = river_label(family, m["river_seed"])
                m["cluster"] = cluster_label(family, m["river_seed"], seeds[i])
            metrics[i] = m
            done[i] = True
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
        venv = RiverVectorEnv(1, family.scenario, max_steps=max_steps, **family.env_params(suite.split))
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
