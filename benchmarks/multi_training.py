"""Training throughput with one policy shared by every agent: stable-baselines3 PPO on the native
multi-agent batch against RLlib PPO's multi-agent API on the PettingZoo env.

    python -m benchmarks.multi_training --trainer sb3           (the main venv)
    python -m benchmarks.multi_training --trainer rllib         (the Ray venv: the ray extra)

Both train on one fixed scenario with three agents (the ASV, a ship bound upstream head-on, a
slower one ahead to overtake), the PPO settings of ``baselines/train_selfplay.py`` (epochs 5;
SB3: 8 worlds, 128 steps each per rollout, minibatch 1024; RLlib: train batch 2048, minibatch
256, sampled in the driver and with one EnvRunner). Prints agent-steps per second of training
over ten (SB3) or three (RLlib) iterations after a warm-up one. SB3 counts every agent slot,
the padding of ended agents included; RLlib counts the agents' own steps.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

SCENARIO: dict[str, Any] = {
    "asv": {"station": 100.0},
    "targets": [
        {"station": 500.0, "direction": "upstream", "speed": 2.0, "conduct": "agent"},
        {
            "station": 300.0,
            "direction": "downstream",
            "speed": 1.5,
            "conduct": "agent",
            "offset": -10.0,
            "lane_offset": -10.0,
        },
    ],
}


def sb3() -> None:
    import torch
    from stable_baselines3 import PPO

    from asv_gym.sb3 import MultiAgentVecEnv

    torch.set_num_threads(1)
    venv = MultiAgentVecEnv(8, SCENARIO)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=128,
        batch_size=1024,
        n_epochs=5,
        device="cpu",
        seed=0,
        policy_kwargs={"net_arch": [128, 128]},
    )
    rollout = 128 * venv.num_envs
    model.learn(rollout)
    start = time.perf_counter()
    model.learn(10 * rollout, reset_num_timesteps=False)
    elapsed = time.perf_counter() - start
    print(f"sb3: {10 * rollout} agent-slot steps in {elapsed:.1f} s: {10 * rollout / elapsed:,.0f}/s")


def rllib() -> None:
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.tune.registry import register_env

    from asv_gym.multi import MultiRiverEnv

    register_env("asv_gym_multi", lambda cfg: ParallelPettingZooEnv(MultiRiverEnv(**cfg)))
    for runners in (0, 1):
        config = (
            PPOConfig()
            .environment("asv_gym_multi", env_config={"scenario": SCENARIO})
            .env_runners(num_env_runners=runners, rollout_fragment_length=256)
            .multi_agent(policies={"shared"}, policy_mapping_fn=lambda agent_id, *a, **k: "shared")
            .training(train_batch_size=2048, minibatch_size=256, num_epochs=5)
            .debugging(seed=0)
        )
        algo = config.build_algo()
        try:
            before = algo.train()["env_runners"]["num_module_steps_sampled_lifetime"]["shared"]
            start = time.perf_counter()
            for _ in range(3):
                result = algo.train()
            elapsed = time.perf_counter() - start
        finally:
            algo.stop()
        steps = result["env_runners"]["num_module_steps_sampled_lifetime"]["shared"] - before
        print(
            f"rllib, {runners} EnvRunners: {steps:.0f} agent-steps in {elapsed:.1f} s:"
            f" {steps / elapsed:,.0f}/s"
        )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--trainer", choices=("sb3", "rllib"), required=True)
    args = parser.parse_args()
    sb3() if args.trainer == "sb3" else rllib()


if __name__ == "__main__":
    main()
