"""Sampling throughput of RLlib PPO with 1 and 2 EnvRunners against SB3 PPO, in one run.

    python -m benchmarks.rllib_sampling --envs 16 --steps 32768 --repeats 3

Needs the ``ray`` extra. Each sampler steps the same default ``River-v0`` with its own untrained
policy network (RLlib's default 256×256 MLP, SB3's ``MlpPolicy`` 64×64) choosing every action:
- RLlib: ``--envs`` environments per EnvRunner (one :class:`asv_gym.vector.RiverVectorEnv` each),
  sampled by ``synchronous_parallel_sample`` from all runners at once, with 1 and with 2
  EnvRunners on a local Ray instance;
- SB3: ``collect_rollouts`` of PPO on ``RiverVecEnv(--envs)`` in this process (torch on one
  thread, as ``baselines/train_ppo.py`` trains).
Prints a Markdown table of env-steps per second (median and range over ``--repeats``) and the
scaling efficiency of the second EnvRunner: ``rate(2) / (2 rate(1))``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np


def _timed(sample: Callable[[], int], repeats: int) -> list[float]:
    sample()  # warm-up: workers started, first reset, JIT-free but caches warm
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        steps = sample()
        rates.append(steps / (time.perf_counter() - t))
    return rates


def rllib_rates(runners: int, envs: int, steps: int, repeats: int) -> list[float]:
    from ray.rllib.execution.rollout_ops import synchronous_parallel_sample

    from asv_gym import rllib

    config = rllib.ppo_config(env_runners=runners, envs_per_runner=envs, rollout_steps=128, seed=0)
    algo = config.build_algo()
    group = algo.env_runner_group

    def sample() -> int:
        episodes = synchronous_parallel_sample(
            worker_set=group, max_env_steps=steps, concat=True, _uses_new_env_runners=True
        )
        return sum(len(e) for e in episodes)

    try:
        return _timed(sample, repeats)
    finally:
        algo.stop()


def sb3_rates(envs: int, steps: int, repeats: int) -> list[float]:
    import torch
    from stable_baselines3 import PPO

    from asv_gym.sb3 import RiverVecEnv

    torch.set_num_threads(1)
    n_steps = max(steps // envs, 1)
    model = PPO("MlpPolicy", RiverVecEnv(envs), n_steps=n_steps, device="cpu", seed=0)
    _, callback = model._setup_learn(n_steps * envs * (repeats + 1))

    def sample() -> int:
        model.collect_rollouts(model.env, callback, model.rollout_buffer, n_rollout_steps=n_steps)
        return n_steps * envs

    return _timed(sample, repeats)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--envs", type=int, default=16, help="environments per sampler")
    parser.add_argument("--steps", type=int, default=32768, help="env-steps per timed sample")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    import ray

    ray.init(include_dashboard=False, log_to_driver=False)
    rows = [
        (
            f"SB3 PPO `collect_rollouts`, `RiverVecEnv({args.envs})`, 1 process",
            sb3_rates(args.envs, args.steps, args.repeats),
        ),
        (f"RLlib PPO, 1 EnvRunner × {args.envs} envs", rllib_rates(1, args.envs, args.steps, args.repeats)),
        (f"RLlib PPO, 2 EnvRunners × {args.envs} envs", rllib_rates(2, args.envs, args.steps, args.repeats)),
    ]
    print("| sampler | env-steps/s (median) | range |")
    print("|---|---|---|")
    for name, rates in rows:
        print(f"| {name} | {np.median(rates):,.0f} | {min(rates):,.0f}–{max(rates):,.0f} |")
    one, two = np.median(rows[1][1]), np.median(rows[2][1])
    print(f"\nScaling efficiency of the second EnvRunner: {two / (2 * one):.2f} (rate(2) / (2 rate(1)))")


if __name__ == "__main__":
    main()
