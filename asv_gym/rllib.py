"""RLlib on the native vector environment: a PPO configuration and checkpoints as benchmark policies.

Needs the ``ray`` extra (``pip install -e ".[ray]"``; RLlib pins gymnasium 1.2.2). Every RLlib
EnvRunner steps one :class:`asv_gym.vector.RiverVectorEnv` of ``num_envs_per_env_runner``
environments, made through gymnasium's vector entry point (RLlib's
``gym_env_vectorize_mode="vector_entry_point"``), so no Python loop over single environments runs
anywhere.

Seeding: RLlib resets EnvRunner ``w`` with ``seed + w``, which would give runner 2's first
environment runner 1's second environment's episodes. The environments made here reset runner
``w``'s environment ``i`` with ``seed + w * num_envs + i`` instead, so that no two environments
of a run share an episode stream, and the same config gives the same episodes per runner.

- :func:`ppo_config` — RLlib's PPO on its current API stack for ``River-v0`` (continuous) or
  ``RiverDiscrete-v0`` (``discrete_actions``);
- :func:`load_policy` — a saved checkpoint (an ``Algorithm.save`` folder) as a batched
  deterministic policy for :mod:`asv_gym.bench` (``asv-gym benchmark --policy rllib:PATH``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from asv_gym.env import RiverEnv, action_levels
from asv_gym.vector import RiverVectorEnv

#: The name the environments are registered under in RLlib's registry (per Ray worker).
ENV_NAME = "asv_gym_river"
#: Where an ``Algorithm.save`` checkpoint keeps the policy's RLModule.
MODULE_PATH = ("learner_group", "learner", "rl_module", "default_policy")


class RunnerSeeds(gym.vector.VectorWrapper):
    """Resets the environments of EnvRunner ``worker_index`` with seeds that no other runner of
    the same run uses: RLlib passes ``seed + worker_index``; environment ``i`` gets
    ``seed + worker_index * num_envs + i``."""

    def __init__(self, env: RiverVectorEnv, worker_index: int = 0) -> None:
        super().__init__(env)
        self.river = env
        #: Set by :func:`on_environment_created` (RLlib's creator context loses it).
        self.worker_index = int(worker_index)
        #: The per-environment seeds of the last seeded reset.
        self.seeds: list[int] | None = None

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        if isinstance(seed, int | np.integer):
            base = int(seed) - self.worker_index
            n = self.num_envs
            self.seeds = [base + self.worker_index * n + i for i in range(n)]
            return self.river.reset(seed=self.seeds, options=options)
        return self.river.reset(seed=seed, options=options)


def make_env(config: Mapping[str, Any]) -> gym.Env[Any, Any] | gym.vector.VectorEnv[Any, Any, Any]:
    """RLlib's environment creator: ``config`` holds the ``env_config`` settings of
    :class:`asv_gym.RiverEnv`, plus ``num_envs`` when RLlib asks for the vector entry point."""
    settings = dict(config)
    num_envs = settings.pop("num_envs", None)
    if num_envs is None:
        settings.pop("reward_terms", None)
        return RiverEnv(**settings)
    return RunnerSeeds(RiverVectorEnv(int(num_envs), **settings))


def on_environment_created(*, env_runner: Any, **kwargs: Any) -> None:
    """RLlib callback: tells the runner's :class:`RunnerSeeds` its ``worker_index`` (RLlib
    passes the vector entry point a plain dict, without the ``EnvContext``'s index)."""
    env = env_runner.env
    while not isinstance(env, RunnerSeeds):
        env = env.env
    env.worker_index = int(env_runner.worker_index)


def register() -> None:
    """Registers :func:`make_env` under :data:`ENV_NAME` in RLlib's registry."""
    from ray.tune.registry import register_env

    register_env(ENV_NAME, make_env)


def ppo_config(
    *,
    env_runners: int = 2,
    envs_per_runner: int = 16,
    env_config: Mapping[str, Any] | None = None,
    discrete_actions: int | None = None,
    seed: int = 0,
    rollout_steps: int = 128,
    lr: float = 3e-4,
) -> Any:
    """RLlib PPO (current API stack) on the native vector environment.

    Args:
        env_runners: RLlib EnvRunners (each a Ray actor with one vector env; 0 samples in the
            driver).
        envs_per_runner: environments in each runner's vector env.
        env_config: settings of :class:`asv_gym.RiverEnv` (``scenario``, ``rays``, ...).
        discrete_actions: turn levels for the discrete-action variant, or ``None`` (continuous).
        seed: the run's seed (RLlib's ``debugging(seed=...)``).
        rollout_steps: steps per environment per training iteration (the train batch is
            ``max(env_runners, 1) * envs_per_runner * rollout_steps``).
        lr: Adam learning rate.
    """
    from ray.rllib.algorithms.ppo import PPOConfig

    register()
    settings = dict(env_config or {})
    if discrete_actions is not None:
        settings["discrete_actions"] = discrete_actions
    # Reward terms are not read by RLlib: skip computing their info arrays.
    settings.setdefault("reward_terms", False)
    batch = max(env_runners, 1) * envs_per_runner * rollout_steps
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=settings)
        .env_runners(
            num_env_runners=env_runners,
            num_envs_per_env_runner=envs_per_runner,
            gym_env_vectorize_mode=gym.VectorizeMode.VECTOR_ENTRY_POINT.value,
            rollout_fragment_length=rollout_steps,
            num_cpus_per_env_runner=1,
        )
        .training(
            train_batch_size_per_learner=batch,
            minibatch_size=min(batch, 4096),
            num_epochs=10,
            lr=lr,
            gamma=0.99,
            lambda_=0.95,
            clip_param=0.2,
        )
        .callbacks(on_environment_created=on_environment_created)
        .debugging(seed=seed)
    )


def load_policy(path: str | os.PathLike[str]) -> Any:
    """The policy of an RLlib checkpoint (the folder ``Algorithm.save`` wrote, or its RLModule
    folder) as a function ``obs (N, D) -> actions (N, 1)`` in the continuous action's units: the
    action distribution's deterministic action (the Gaussian's mean, clipped to ``[-1, 1]`` as
    RLlib's ``normalize_actions`` does for this ``Box(-1, 1)``; or the likeliest turn level of a
    discrete-action policy, as the value that level stands for)."""
    import torch
    from ray.rllib.core.columns import Columns
    from ray.rllib.core.rl_module.rl_module import RLModule

    root = os.fspath(path)
    if not os.path.isdir(root):
        raise FileNotFoundError(f"invalid `rllib:` checkpoint {root!r}: no such folder")
    module_dir = os.path.join(root, *MODULE_PATH)
    module = RLModule.from_checkpoint(module_dir if os.path.isdir(module_dir) else root)
    module.eval()
    dist_cls = module.get_inference_action_dist_cls()
    space = module.action_space
    levels = action_levels(int(space.n)) if isinstance(space, gym.spaces.Discrete) else None

    def act(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            out = module.forward_inference({Columns.OBS: torch.from_numpy(np.asarray(obs, np.float32))})
            dist = dist_cls.from_logits(out[Columns.ACTION_DIST_INPUTS]).to_deterministic()
            actions = dist.sample().numpy()
        values = levels[actions.astype(np.int64)] if levels is not None else np.clip(actions, -1.0, 1.0)
        return np.asarray(values, dtype=np.float32).reshape(len(obs), 1)

    return act
