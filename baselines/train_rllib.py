"""Train RLlib PPO on the native vector env, on this machine or on a Ray cluster.

    python baselines/train_rllib.py --steps 200000 --env-runners 2 --envs-per-runner 16 --out runs/rllib
    python baselines/train_rllib.py --address HEAD:6379 --env-runners 8 --seeds 0 1 2 --out runs/rllib

Each EnvRunner (a Ray actor) steps one ``RiverVectorEnv`` of ``--envs-per-runner`` environments
(:mod:`asv_gym.rllib`). Without ``--address`` a local Ray instance is started. Writes the final
checkpoint to ``OUT/checkpoint`` (``asv-gym benchmark --policy rllib:OUT/checkpoint``) and one every
``--checkpoint`` steps under ``OUT/checkpoints``, with a progress bar when tqdm is installed. With
several ``--seeds``, each seed is one Ray job in a placement group of its own (its trainer and its
EnvRunners, one CPU each, reserved together), all running in parallel, writing ``OUT/seed_K/``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import time
from typing import Any

from asv_gym import rllib
from asv_gym.env import action_levels


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text}")
    return value


def train(
    seed: int,
    out: str,
    *,
    steps: int,
    env_runners: int,
    envs_per_runner: int,
    rollout_steps: int,
    checkpoint: int,
    discrete: int | None,
    bar: bool,
) -> dict[str, Any]:
    """Trains one seed; returns its summary (steps, wall time, final mean return)."""
    config = rllib.ppo_config(
        env_runners=env_runners,
        envs_per_runner=envs_per_runner,
        discrete_actions=discrete,
        seed=seed,
        rollout_steps=rollout_steps,
    )
    algo = config.build_algo()
    progress: Any = None
    if bar and importlib.util.find_spec("tqdm") is not None:
        from tqdm import tqdm

        progress = tqdm(total=steps, unit="step", desc=f"seed {seed}")
    started = time.monotonic()
    done, next_checkpoint, ret = 0, checkpoint, float("nan")
    while done < steps:
        result = algo.train()
        runners = result.get("env_runners", {})
        now = int(runners.get("num_env_steps_sampled_lifetime", done))
        ret = float(runners.get("episode_return_mean", ret))
        if progress is not None:
            progress.update(min(now, steps) - min(done, steps))
            progress.set_postfix(ret=f"{ret:.1f}")
        done = now
        if done >= next_checkpoint and done < steps:
            algo.save(os.path.abspath(os.path.join(out, "checkpoints", f"step_{done:09d}")))
            next_checkpoint += checkpoint
    path = algo.save(os.path.abspath(os.path.join(out, "checkpoint"))).checkpoint.path
    if progress is not None:
        progress.close()
    algo.stop()
    return {"seed": seed, "steps": done, "wall_s": time.monotonic() - started, "return": ret, "path": path}


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--address", default=None, help="Ray cluster address (default: start one here)")
    parser.add_argument(
        "--env-runners", type=int, default=2, help="RLlib EnvRunners per seed (0: sample in the trainer)"
    )
    parser.add_argument("--envs-per-runner", type=_positive, default=16, help="environments per EnvRunner")
    parser.add_argument("--steps", type=_positive, default=200_000, help="environment steps per seed")
    parser.add_argument(
        "--rollout-steps", type=_positive, default=128, help="steps per environment per iteration"
    )
    parser.add_argument("--checkpoint", type=_positive, default=100_000, help="steps between checkpoints")
    parser.add_argument("--discrete", type=int, default=None, metavar="LEVELS", help="discrete turn levels")
    parser.add_argument(
        "--seeds", type=int, nargs="+", default=[0], help="training seeds (several run in parallel)"
    )
    parser.add_argument("--out", default="runs/rllib", help="output folder")
    args = parser.parse_args()
    if args.env_runners < 0:
        parser.error(f"argument --env-runners: expected 0 or more, got {args.env_runners}")
    if len(set(args.seeds)) != len(args.seeds):
        parser.error(f"argument --seeds: each seed once, got {args.seeds}")
    try:
        action_levels(args.discrete)
    except ValueError as e:
        parser.error(f"argument --discrete: {e}")

    import ray

    ray.init(address=args.address, include_dashboard=False, log_to_driver=False)
    options = {
        "steps": args.steps,
        "env_runners": args.env_runners,
        "envs_per_runner": args.envs_per_runner,
        "rollout_steps": args.rollout_steps,
        "checkpoint": args.checkpoint,
        "discrete": args.discrete,
    }
    if len(args.seeds) == 1:
        summaries = [train(args.seeds[0], args.out, bar=True, **options)]
    else:
        from ray.util.placement_group import placement_group, remove_placement_group
        from ray.util.scheduling_strategies import PlacementGroupSchedulingStrategy

        job = ray.remote(train)
        groups = {}
        for seed in args.seeds:
            # The trainer and its EnvRunners are reserved together, so that seeds never hold
            # part of what they need while waiting for the rest; released when the seed is done.
            group = placement_group([{"CPU": 1}] * (1 + args.env_runners), strategy="PACK")
            strategy = PlacementGroupSchedulingStrategy(group, placement_group_capture_child_tasks=True)
            out = os.path.join(args.out, f"seed_{seed}")
            ref = job.options(num_cpus=1, scheduling_strategy=strategy).remote(
                seed, out, bar=False, **options
            )
            groups[ref] = group
        summaries = []
        pending = list(groups)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            summaries.append(ray.get(ready[0]))
            remove_placement_group(groups[ready[0]])
            print(f"{len(summaries)}/{len(groups)} seeds done", flush=True)
        summaries.sort(key=lambda s: s["seed"])
    for s in summaries:
        print(
            f"seed {s['seed']}: {s['steps']} steps in {s['wall_s']:.0f} s, mean return {s['return']:.1f}, "
            f"checkpoint {s['path']}"
        )


if __name__ == "__main__":
    main()
