"""Self-play: one PPO policy shared by every agent vessel of the multi-agent river.

    python baselines/train_selfplay.py --init baselines/models/ppo-dagger/seed_2 \
        --steps 1000000 --out runs/selfplay

Trains on :class:`asv_gym.sb3.MultiAgentVecEnv` (parameter sharing: every agent slot of
``--worlds`` multi-agent worlds is one SB3 environment, the worlds stepped in one Rust call), on
the training split's random family with every ship drawn an agent (2 to 4 agents, both
directions and ferries crossing, currents to 0.5 m/s), under the default reward, which each agent
earns from its own side. Why SB3 rather than RLlib's multi-agent API: with one shared policy the
slots are plain environments, and the Rust batch feeds SB3 directly (no per-agent dicts, no Ray
workers on a two-core machine); a dead agent's slot reads zeros until its world resets
(SuperSuit's black death).

``--init DIR`` starts from a single-agent model (``baselines/train_ppo.py``'s): the observation
and action are the same from every agent's side, so the single-agent policy is a self-play
policy from the first step; its observation statistics start VecNormalize's, its action noise is
set to ``--init-std``, and for the first ``--critic-warmup`` steps only the value network learns.
Writes ``OUT/model.zip`` and ``OUT/normalization.json`` as ``train_ppo.py`` does, and
``OUT/progress.csv``.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from asv_gym.bench.models import NORMALIZATION_FILE, load_model, save_normalization
from asv_gym.sb3 import MultiAgentVecEnv
from baselines.train_ppo import load_statistics, set_actor_trainable

#: The training family: the default random family's rivers and obstacles, more ships, all agents.
TRAINING = {"targets": [1, 3], "agents": 1.0}


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=1_000_000, help="agent-slot steps to train for")
    parser.add_argument("--worlds", type=int, default=8, help="parallel multi-agent worlds")
    parser.add_argument("--out", default="runs/selfplay", help="output folder")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--lr", type=float, default=1e-4, help="learning rate")
    parser.add_argument("--init", metavar="DIR", help="start from the single-agent model in DIR")
    parser.add_argument("--init-std", type=float, default=0.3, help="action noise of the --init policy")
    parser.add_argument("--critic-warmup", type=int, default=100_000, help="value-only steps after --init")
    args = parser.parse_args()

    torch.set_num_threads(1)
    os.makedirs(args.out, exist_ok=True)
    venv = MultiAgentVecEnv(args.worlds, seed=args.seed, **TRAINING)
    venv.seed(args.seed)
    env = VecNormalize(VecMonitor(venv), norm_reward=True, clip_obs=10.0)
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=128,
        batch_size=1024,
        n_epochs=5,
        gamma=0.99,
        gae_lambda=0.95,
        learning_rate=args.lr,
        ent_coef=0.0,
        policy_kwargs={"net_arch": [128, 128]},
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    model.set_logger(configure(args.out, ["csv"]))
    warmup = 0
    if args.init:
        model.policy.load_state_dict(load_model(os.path.join(args.init, "model.zip")).policy.state_dict())
        with torch.no_grad():
            model.policy.log_std.fill_(math.log(args.init_std))
        load_statistics(env, os.path.join(args.init, NORMALIZATION_FILE))
        warmup = min(args.critic_warmup, args.steps)
    start = time.perf_counter()
    if warmup:
        set_actor_trainable(model, False)
        model.learn(total_timesteps=warmup)
        set_actor_trainable(model, True)
    model.learn(total_timesteps=args.steps - warmup, reset_num_timesteps=not warmup)
    model.save(os.path.join(args.out, "model.zip"))
    save_normalization(env, os.path.join(args.out, NORMALIZATION_FILE))
    print(
        f"saved {args.out}/model.zip and {args.out}/{NORMALIZATION_FILE}"
        f" in {time.perf_counter() - start:.0f} s"
    )


if __name__ == "__main__":
    main()
