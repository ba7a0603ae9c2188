"""Behaviour cloning and DAgger from batched experts: ``--expert`` everywhere but on the blocked
shoals, where ``--tight-expert`` is imitated (both ``colreg-apf-r2`` by default: the
COLREGs-APF rule with its Rule 2(b) exception, which passes every ``tight`` shoal).

    python baselines/bc_dagger.py --iterations 6 --out runs/dagger [--expert vo]

Iteration 0 rolls the experts themselves through the training mixture
(``baselines/mixture.py``: the default random family on the training split, with
``--dense-envs`` of the environments in denser traffic, ``--river-envs`` on narrower, bendier
rivers and ``--tight-envs`` on blocked shoals)
and records (observation, expert action) pairs; each later iteration rolls the learned policy
(DAgger) and labels the states it visits with the experts' actions, each part's in one Rust
call. The policy is an SB3 ``MlpPolicy`` (the network PPO would use) fitted by least squares on
its mean action, saved as a PPO model so that ``asv-gym benchmark --policy sb3:OUT/model.zip``
loads it. The network sees observations normalised by the statistics of the experts' own
rollout, stored beside the model as ``OUT/normalization.json`` (applied by ``sb3:`` and by
``train_ppo.py --init OUT``); ``OUT/progress.csv`` logs each iteration's samples and loss.
"""

from __future__ import annotations

import argparse
import csv
import os
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO

from asv_gym.bench.models import NORMALIZATION_FILE, Normalization, load_normalization, write_normalization
from asv_gym.env import EXPERTS
from asv_gym.sb3 import MixedVecEnv, RiverVecEnv
from baselines.mixture import training_mixture

#: VecNormalize's defaults, so that the statistics written here load like PPO's.
CLIP_OBS, EPSILON = 10.0, 1e-8


def rollout(
    venv: MixedVecEnv,
    model: PPO | None,
    steps: int,
    seed: int,
    experts: Sequence[str],
    normalize: Callable[[np.ndarray], np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """States visited by the experts (``model`` None) or the learner, labelled by the expert of
    each part of ``venv`` (``experts``, one planner name per part); the raw observations (the
    learner sees them through ``normalize``)."""
    venv.seed(seed)
    obs = venv.reset()
    xs, ys = [], []
    for _ in range(steps):
        expert = venv.expert_actions(experts)
        xs.append(obs.copy())
        ys.append(expert.copy())
        if model is None:
            actions = expert
        else:
            assert normalize is not None
            actions, _ = model.predict(normalize(obs), deterministic=True)
        obs, *_ = venv.step(np.asarray(actions, dtype=np.float32))
    return np.concatenate(xs), np.concatenate(ys)


def fit(model: PPO, x: np.ndarray, y: np.ndarray, epochs: int, seed: int) -> float:
    policy = model.policy
    opt = torch.optim.Adam(policy.parameters(), lr=1e-3)
    xt, yt = torch.as_tensor(x), torch.as_tensor(y)
    gen = torch.Generator().manual_seed(seed)
    loss = torch.tensor(0.0)
    for _ in range(epochs):
        for idx in torch.randperm(len(xt), generator=gen).split(1024):
            dist: Any = policy.get_distribution(xt[idx]).distribution
            mean = dist.mean
            loss = torch.nn.functional.mse_loss(mean, yt[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
    return float(loss.detach())


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--iterations", type=int, default=6, help="DAgger iterations (0 = behaviour cloning only)"
    )
    parser.add_argument("--envs", type=int, default=64)
    parser.add_argument("--dense-envs", type=int, default=16, help="of them, in denser traffic")
    parser.add_argument("--river-envs", type=int, default=0, help="of them, on narrower, bendier rivers")
    parser.add_argument("--tight-envs", type=int, default=8, help="of them, on blocked shoals")
    parser.add_argument(
        "--randomise-dynamics", action="store_true", help="draw the ASV's Nomoto K and T each episode"
    )
    parser.add_argument(
        "--nearest",
        type=int,
        default=None,
        help="obstacle and ship slots of the observation (default: the environment's); "
        "`asv-gym benchmark` runs only the default, `asv_gym.bench.run.run_family(..., nearest=K)` any",
    )
    parser.add_argument("--steps", type=int, default=400, help="control steps per rollout")
    parser.add_argument("--epochs", type=int, default=8)
    parser.add_argument("--out", default="runs/dagger")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--expert", choices=EXPERTS, default="colreg-apf-r2", help="the planner imitated")
    parser.add_argument(
        "--dense-expert",
        choices=EXPERTS,
        default=None,
        help="the planner imitated in denser traffic (default: --expert)",
    )
    parser.add_argument(
        "--tight-expert",
        choices=EXPERTS,
        default="colreg-apf-r2",
        help="the planner imitated on blocked shoals",
    )
    args = parser.parse_args()
    if args.dense_expert and not args.dense_envs:
        parser.error(f"--dense-expert {args.dense_expert} needs --dense-envs above 0")

    torch.set_num_threads(1)
    torch.manual_seed(args.seed)
    os.makedirs(args.out, exist_ok=True)
    settings = {} if args.nearest is None else {"nearest": args.nearest}
    venv = training_mixture(
        args.envs, args.tight_envs, args.dense_envs, args.river_envs, args.randomise_dynamics, **settings
    )
    experts = [args.expert] * len(venv.parts)
    if args.dense_expert:
        experts[1] = args.dense_expert  # the mixture's second part
    if args.tight_envs:
        experts[-1] = args.tight_expert  # the mixture's last part
    model = PPO(
        "MlpPolicy",
        RiverVecEnv(1, **settings),
        policy_kwargs={"net_arch": [128, 128]},
        seed=args.seed,
        device="cpu",
    )
    x, y = rollout(venv, None, args.steps, args.seed, experts)
    stats = os.path.join(args.out, NORMALIZATION_FILE)
    write_normalization(
        stats,
        Normalization(
            x.mean(axis=0, dtype=np.float64), x.var(axis=0, dtype=np.float64), len(x), CLIP_OBS, EPSILON
        ),
    )
    normalize = load_normalization(stats)
    with open(os.path.join(args.out, "progress.csv"), "w", newline="", encoding="utf-8") as log:
        writer = csv.writer(log)
        writer.writerow(["iteration", "samples", "mse"])
        for it in range(args.iterations + 1):
            loss = fit(model, normalize(x), y, args.epochs, args.seed + it)
            writer.writerow([it, len(x), loss])
            print(f"iteration {it}: {len(x)} samples, mse {loss:.4f}", flush=True)
            if it < args.iterations:
                xi, yi = rollout(venv, model, args.steps, args.seed + 1000 * (it + 1), experts, normalize)
                x, y = np.concatenate([x, xi]), np.concatenate([y, yi])
    model.save(os.path.join(args.out, "model.zip"))
    print(f"saved {args.out}/model.zip and {stats}")


if __name__ == "__main__":
    main()
