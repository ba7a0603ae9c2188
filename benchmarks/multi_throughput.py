"""Throughput of the multi-agent batch beside the single-agent batch at the same vessel count.

    RAYON_NUM_THREADS=1 python -m benchmarks.multi_throughput [--seconds 2]    (one core)

For K = 2, 4 and 8 vessels (the ASV and K − 1 ships on lanes, no ferries, the default random
family otherwise) and N = 1, 16, 256 and 1024 worlds, measures:
- agent-steps per second of ``asv_gym._core.MultiBatch.step`` with every ship an agent (one
  agent-step = one agent's 1 s control period; slots of agents whose part has ended are not
  counted);
- env-steps per second of ``asv_gym._core.Batch.step`` on the same family with the ships
  scripted (one env-step moves the same K vessels, but only the ASV is judged and observed),
  and its vessel-steps (K per env-step);
both stepped with the same sine-wave actions, autoresets included. Each figure is the median of
five slices, the two measured in turn. Prints Markdown.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from asv_gym import _core
from asv_gym.env import REWARD_DEFAULTS, TASK_DEFAULTS


def family(vessels: int, agents: bool) -> dict[str, object]:
    return {
        "targets": [vessels - 1, vessels - 1],
        "encounter_weights": [1.0, 1.0, 1.0, 0.0],
        "agents": 1.0 if agents else 0.0,
    }


def config() -> dict[str, object]:
    return {**TASK_DEFAULTS, "reward": dict(REWARD_DEFAULTS)}


def multi_rate(vessels: int, n: int, seconds: float) -> float:
    b = _core.MultiBatch(config(), "random", n, random=family(vessels, True), seed=1)
    k, d = b.agent_slots, b.observation_size
    obs, fo = np.zeros((n * k, d), np.float32), np.zeros((n * k, d), np.float32)
    rew, terms = np.zeros(n * k), np.zeros((n * k, len(_core.REWARD_TERMS)))
    te, tr, alive = (np.zeros(n * k, bool) for _ in range(3))
    b.reset([None] * n, obs, alive)
    t, steps, start = 0, 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        running = int(alive.sum())
        actions = np.sin(np.arange(n * k) * 0.7 + t * 0.3)
        b.step(actions, obs, rew, te, tr, alive, fo, terms)
        steps += running
        t += 1
    return steps / elapsed


def single_rate(vessels: int, n: int, seconds: float) -> float:
    b = _core.Batch(config(), "random", n, random=family(vessels, False), seed=1, autoreset="SameStep")
    d = b.observation_size
    obs, fo = np.zeros((n, d), np.float32), np.zeros((n, d), np.float32)
    rew, terms = np.zeros(n), np.zeros((n, len(_core.REWARD_TERMS)))
    te, tr = np.zeros(n, bool), np.zeros(n, bool)
    b.reset([None] * n, obs)
    t, steps, start = 0, 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        b.step(np.sin(np.arange(n) * 0.7 + t * 0.3), obs, rew, te, tr, fo, terms)
        steps += n
        t += 1
    return steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seconds", type=float, default=2.0, help="length of one slice")
    args = parser.parse_args()
    threads = os.environ.get("RAYON_NUM_THREADS", "all")
    print(
        f"{platform.processor() or platform.machine()}, RAYON_NUM_THREADS={threads},"
        f" slices of {args.seconds} s\n"
    )
    print(
        "| vessels K | worlds N | multi-agent agent-steps/s | single-agent env-steps/s | its vessel-steps/s |"
        " agent-steps / single env-steps |"
    )
    print("|---|---|---|---|---|---|")
    for vessels in (2, 4, 8):
        for n in (1, 16, 256, 1024):
            slice_s = args.seconds / 5
            m, s = [], []
            for _ in range(5):
                m.append(multi_rate(vessels, n, slice_s))
                s.append(single_rate(vessels, n, slice_s))
            mm, ss = float(np.median(m)), float(np.median(s))
            print(
                f"| {vessels} | {n} | {mm:,.0f} [{min(m):,.0f}–{max(m):,.0f}]"
                f" | {ss:,.0f} [{min(s):,.0f}–{max(s):,.0f}]"
                f" | {ss * vessels:,.0f} | {mm / ss:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
