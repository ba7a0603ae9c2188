"""Train a PPO heading policy on the native vector env, from scratch or from a DAgger policy.

    python baselines/train_ppo.py --steps 2000000 --out runs/ppo
    python baselines/train_ppo.py --init runs/dagger --steps 1000000 --out runs/ppo-dagger

Trains on the training split: the environment's default random family, with ``--dense-envs``
of the environments in denser traffic, ``--river-envs`` on narrower, bendier rivers and
``--tight-envs`` on blocked shoals (``baselines/mixture.py``), under the default
reward (its COLREGs, Rule 9 and Rule 8 terms charge what the benchmark scores). With
``--shoal-guidance N``, after each PPO update the policy also takes N passes of least squares
towards a planner's actions (``--guidance-teacher``, ``colreg-apf-r2`` by default) at the
states it visited on the blocked shoals with an obstacle in range (``--guidance-reach``), for
the first ``--guidance-until`` share of the steps (``baselines/guidance.py``; measured, and
left out of the committed recipe, in baselines/README.md).
Writes ``OUT/model.zip`` (the SB3 model) and ``OUT/normalization.json`` (observation statistics,
as JSON, so that loading them runs no code), which ``asv-gym benchmark --policy sb3:OUT/model.zip``
loads together; checkpoints every ``--checkpoint`` steps under ``OUT/checkpoints``; the training
log as ``OUT/progress.csv`` and, when tensorboard is installed, TensorBoard logs under ``OUT/tb``;
a progress bar when tqdm and rich are (the ``train`` extra).

``--init DIR`` starts from the policy ``baselines/bc_dagger.py`` wrote to DIR: its weights, and its
observation statistics as VecNormalize's starting point. The imitated policy's action noise is
set to ``--init-std``, and for the first ``--critic-warmup`` steps only the value network learns,
so that the policy-gradient steps start from a critic that knows the imitated policy's returns
rather than undoing the imitation against a random one.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from asv_gym.bench.models import NORMALIZATION_FILE, load_model, read_normalization, save_normalization
from asv_gym.env import EXPERTS
from baselines.guidance import TEACHER, ShoalGuidance
from baselines.mixture import training_mixture


def load_statistics(env: VecNormalize, path: str) -> None:
    """Starts ``env``'s observation statistics from a ``normalization.json``."""
    stats = read_normalization(path)
    env.obs_rms.mean, env.obs_rms.var, env.obs_rms.count = stats.mean, stats.var, stats.count


def set_actor_trainable(model: PPO, trainable: bool) -> None:
    """Freezes or frees the policy half of the network (the value half always learns)."""
    policy = model.policy
    for module in (policy.mlp_extractor.policy_net, policy.action_net):
        for p in module.parameters():
            p.requires_grad_(trainable)
    policy.log_std.requires_grad_(trainable)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=2_000_000, help="environment steps to train for")
    parser.add_argument("--envs", type=int, default=16, help="parallel environments")
    parser.add_argument("--dense-envs", type=int, default=4, help="of them, in denser traffic")
    parser.add_argument("--river-envs", type=int, default=4, help="of them, on narrower, bendier rivers")
    parser.add_argument("--tight-envs", type=int, default=2, help="of them, on blocked shoals")
    parser.add_argument(
        "--randomise-dynamics", action="store_true", help="draw the ASV's Nomoto K and T each episode"
    )
    parser.add_argument("--out", default="runs/ppo", help="output folder")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--checkpoint", type=int, default=500_000, help="steps between checkpoints")
    parser.add_argument("--lr", type=float, default=3e-4, help="learning rate")
    parser.add_argument("--init", metavar="DIR", help="start from the DAgger policy in DIR")
    parser.add_argument("--init-std", type=float, default=0.3, help="action noise of the --init policy")
    parser.add_argument(
        "--critic-warmup", type=int, default=100_000, help="steps of value-only training after --init"
    )
    parser.add_argument(
        "--shoal-guidance",
        type=int,
        default=0,
        metavar="N",
        help="passes of imitation of --guidance-teacher on the blocked shoals after each update (0: none)",
    )
    parser.add_argument(
        "--guidance-until",
        type=float,
        default=1.0,
        metavar="F",
        help="the share of --steps after which --shoal-guidance stops (1: to the end)",
    )
    parser.add_argument(
        "--guidance-reach",
        type=float,
        default=1.0,
        metavar="F",
        help="--shoal-guidance imitates where an obstacle lies within this share of the sensor range",
    )
    parser.add_argument(
        "--guidance-teacher",
        default=TEACHER,
        choices=sorted(EXPERTS),
        help="the planner --shoal-guidance imitates",
    )
    args = parser.parse_args()
    if not 0.0 < args.guidance_reach <= 1.0:
        parser.error(f"--guidance-reach must be in (0, 1], got {args.guidance_reach}")
    if not 0.0 <= args.guidance_until <= 1.0:
        parser.error(f"--guidance-until must be in [0, 1], got {args.guidance_until}")
    if args.shoal_guidance < 0:
        parser.error(f"--shoal-guidance must be 0 or more, got {args.shoal_guidance}")
    if args.shoal_guidance and not args.tight_envs:
        parser.error("--shoal-guidance needs --tight-envs of 1 or more: it imitates on the blocked shoals")

    torch.set_num_threads(1)
    os.makedirs(args.out, exist_ok=True)
    venv = training_mixture(
        args.envs, args.tight_envs, args.dense_envs, args.river_envs, args.randomise_dynamics
    )
    venv.seed(args.seed)
    env = VecNormalize(VecMonitor(venv), norm_reward=True, clip_obs=10.0)
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=256,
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
    outputs = ["csv", "tensorboard"] if importlib.util.find_spec("tensorboard") else ["csv"]
    model.set_logger(configure(args.out, outputs))
    checkpoints = CheckpointCallback(
        max(args.checkpoint // args.envs, 1), os.path.join(args.out, "checkpoints"), save_vecnormalize=True
    )
    bar = importlib.util.find_spec("tqdm") is not None and importlib.util.find_spec("rich") is not None
    warmup = 0
    if args.init:
        imitated = load_model(os.path.join(args.init, "model.zip"))
        model.policy.load_state_dict(imitated.policy.state_dict())
        with torch.no_grad():
            model.policy.log_std.fill_(math.log(args.init_std))
        load_statistics(env, os.path.join(args.init, NORMALIZATION_FILE))
        warmup = min(args.critic_warmup, args.steps)
    if warmup:
        set_actor_trainable(model, False)
        model.learn(total_timesteps=warmup, callback=checkpoints, progress_bar=bar)
        set_actor_trainable(model, True)
    callbacks: list[BaseCallback] = [checkpoints]
    if args.shoal_guidance:
        until = round(args.guidance_until * args.steps)
        guidance = ShoalGuidance(
            venv, env, args.shoal_guidance, args.lr, until, args.guidance_reach, args.guidance_teacher
        )
        callbacks.append(guidance)
    model.learn(
        total_timesteps=args.steps - warmup,
        callback=CallbackList(callbacks),
        progress_bar=bar,
        reset_num_timesteps=not warmup,
    )
    model.save(os.path.join(args.out, "model.zip"))
    save_normalization(env, os.path.join(args.out, NORMALIZATION_FILE))
    print(f"saved {args.out}/model.zip and {args.out}/{NORMALIZATION_FILE}")


if __name__ == "__main__":
    main()
