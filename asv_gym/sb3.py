"""A stable-baselines3 ``VecEnv`` stepping the native Rust batch directly.

SB3 resets finished environments at once and hands back the final observation in
``infos[i]["terminal_observation"]``, with ``infos[i]["TimeLimit.truncated"]`` telling a
truncation from a termination; that is Gymnasium's same-step autoreset, so :class:`RiverVecEnv`
wraps a :class:`asv_gym.vector.RiverVectorEnv` in that mode. Works under ``VecNormalize`` and
``VecMonitor``; ``infos[i]["episode_metrics"]`` carries the environment's own episode metrics.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from asv_gym.vector import RiverVectorEnv


class RiverVecEnv(VecEnv):
    """``num_envs`` river environments for stable-baselines3.

    Args:
        num_envs: number of environments.
        scenario, **kwargs: as for :class:`asv_gym.RiverEnv`.
    """

    def __init__(
        self,
        num_envs: int = 8,
        scenario: str | os.PathLike[str] | Mapping[str, Any] = "random",
        **kwargs: Any,
    ) -> None:
        self.venv = RiverVectorEnv(
            num_envs, scenario, autoreset_mode=AutoresetMode.SAME_STEP, reward_terms=False, **kwargs
        )
        self._actions: np.ndarray | None = None
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)

    # -- the VecEnv API ----------------------------------------------------------------------------

    def reset(self) -> VecEnvObs:
        seeds: list[int | None] = list(self._seeds)
        options = self._options[0] if self._options else {}
        if any(o != options for o in self._options):
            raise ValueError("RiverVecEnv takes the same reset options for every environment")
        obs, _ = self.venv.reset(seed=seeds, options=options or None)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() called before step_async()")
        obs, rewards, terminated, truncated, vinfos = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            final_obs = vinfos["final_obs"]
            for i in np.flatnonzero(dones):
                metrics = self.venv.final_metrics(int(i))
                infos[i] = {
                    "terminal_observation": final_obs[i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                    "episode_metrics": metrics,
                    "is_success": metrics is not None and metrics["end_reason"] == "end-of-reach",
                }
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        # Every environment of the batch shares the single env's settings.
        value = getattr(self.venv._single, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(
            f"RiverVecEnv environments are configured at construction; cannot set {attr_name!r}"
        )

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        if method_name == "expert_action":
            actions = self.venv.expert_actions(*method_args, **method_kwargs)
            return [actions[i] for i in self._indices(indices)]
        if method_name == "episode_metrics":
            return [self.venv.episode_metrics(i) for i in self._indices(indices)]
        if method_name == "observation_names":
            return [self.venv.observation_names() for _ in self._indices(indices)]
        raise AttributeError(
            f"RiverVecEnv has no per-environment method {method_name!r} "
            "(available: expert_action, episode_metrics, observation_names)"
        )

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper[Any, Any, Any, Any]], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs

    # -- extras ------------------------------------------------------------------------------------

    def expert_actions(self, name: str = "colreg-apf") -> np.ndarray:
        """Batched expert actions (one Rust call)."""
        return self.venv.expert_actions(name)

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)
