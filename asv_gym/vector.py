"""The native vector environment: N rivers stepped together in Rust, no Python in the loop.

``gymnasium.make_vec("asv_gym/River-v0", num_envs=N)`` returns a :class:`RiverVectorEnv`. It
computes, environment by environment, exactly what a ``SyncVectorEnv`` of ``River-v0`` computes
with the same seeds (tested bit for bit), in both of Gymnasium's autoreset modes:

- ``NEXT_STEP`` (default): the step where an episode ends returns its final observation, reward
  and flags; the next step resets that environment, ignores its action, and returns the first
  observation with reward 0 and both flags false.
- ``SAME_STEP``: the step where an episode ends returns the first observation of the next
  episode with the final reward and flags; ``infos["final_obs"]`` and ``infos["final_info"]``
  hold the final observation and info.

``reset(seed=s)`` seeds environment ``i`` with ``s + i`` (a list gives one seed per environment);
``reset(options={"reset_mask": mask})`` resets only the environments where ``mask`` is true.
Infos are dicts of arrays with ``_key`` masks, per Gymnasium's conventions: ``reward_terms`` every
step, and for environments whose episode ended ``episode_metrics`` and ``is_success``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from asv_gym import _core
from asv_gym.env import REWARD_DEFAULTS, RiverEnv, task_arguments

_TERMS = tuple(REWARD_DEFAULTS)


class RiverVectorEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    """``num_envs`` river environments in one Rust batch.

    Args:
        num_envs: number of environments.
        scenario, render_mode, discrete_actions, render_size, render_view_m, **settings: as for
            :class:`asv_gym.RiverEnv`; ``render()`` returns a frame per environment.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default) or ``SAME_STEP`` (or their names).
        copy: return fresh arrays from ``reset``/``step`` (default); ``False`` returns the
            environment's own buffers, which the next call overwrites.
    """

    def __init__(
        self,
        num_envs: int = 1,
        scenario: str | os.PathLike[str] | Mapping[str, Any] = "random",
        *,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
        discrete_actions: int | None = None,
        render_size: tuple[int, int] = (640, 480),
        render_view_m: float = 200.0,
        copy: bool = True,
        reward_terms: bool = True,
        max_episode_steps: int | None = None,
        **settings: Any,
    ) -> None:
        # gymnasium.make_vec passes the registered step limit; it caps the env's own max_steps.
        if max_episode_steps is not None:
            settings["max_steps"] = min(
                int(settings.get("max_steps", max_episode_steps)), int(max_episode_steps)
            )
        mode = AutoresetMode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"invalid `autoreset_mode` = {mode}: expected NEXT_STEP or SAME_STEP")
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"invalid `num_envs` = {num_envs!r}: expected a positive integer")
        # One single env describes the spaces, the action levels and the render settings.
        self._single = RiverEnv(
            scenario,
            render_mode=render_mode,
            discrete_actions=discrete_actions,
            render_size=render_size,
            render_view_m=render_view_m,
            **settings,
        )
        config, source, random_params = task_arguments(scenario, settings)
        self._batch = _core.Batch(
            config,
            source,
            num_envs,
            random=random_params,
            seed=0,
            autoreset="next-step" if mode == AutoresetMode.NEXT_STEP else "same-step",
        )
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.copy = copy
        self.reward_terms = reward_terms
        self.single_observation_space = self._single.observation_space
        self.single_action_space = self._single.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.metadata = {**self._single.metadata, "autoreset_mode": mode}
        size = self._batch.observation_size
        self._obs = np.zeros((num_envs, size), dtype=np.float32)
        self._final_obs = np.zeros((num_envs, size), dtype=np.float32)
        self._rewards = np.zeros(num_envs, dtype=np.float64)
        self._terminated = np.zeros(num_envs, dtype=np.bool_)
        self._truncated = np.zeros(num_envs, dtype=np.bool_)
        self._terms = np.zeros((num_envs, len(_TERMS)), dtype=np.float64)
        self._actions = np.zeros(num_envs, dtype=np.float64)
        self._seeded = False

    # -- the Gymnasium API -------------------------------------------------------------------------

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"invalid `options`: only `reset_mask` is understood, got {sorted(options)}")
        if isinstance(seed, int) or seed is None:
            if seed is None and not self._seeded:
                seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> np.uint64(1))
            seeds: list[int | None] = [None if seed is None else seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"invalid `seed`: expected {self.num_envs} seeds, got {len(seeds)}")
        self._seeded = True
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_:
                raise ValueError(f"invalid `reset_mask`: expected a bool array of shape ({self.num_envs},)")
            mask = np.ascontiguousarray(mask)
        self._batch.reset(seeds, self._obs, mask)
        return self._out(self._obs), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        self._actions[:] = self._action_values(actions)
        self._batch.step(
            self._actions,
            self._obs,
            self._rewards,
            self._terminated,
            self._truncated,
            self._final_obs,
            self._terms,
        )
        infos = self._infos()
        return (
            self._out(self._obs),
            self._out(self._rewards),
            self._out(self._terminated),
            self._out(self._truncated),
            infos,
        )

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            gym.logger.warn("RiverVectorEnv.render() called without a render_mode")
            return None
        width, height = self._single.render_size
        view = self._single.render_view_m
        return tuple(self._batch.render(i, width, height, view) for i in range(self.num_envs))

    # -- extras ------------------------------------------------------------------------------------

    def expert_actions(self, name: str = "colreg-apf") -> np.ndarray:
        """The action planner ``name`` would take now in every environment, in the batched
        action space, from one Rust call."""
        out = np.zeros(self.num_envs, dtype=np.float64)
        self._batch.expert_actions(name, out)
        levels = self._single._levels
        if levels is None:
            return out.astype(np.float32).reshape(self.num_envs, 1)
        nearest: np.ndarray = np.abs(out[:, None] - levels[None, :]).argmin(axis=1).astype(np.int64)
        return nearest

    def observation_names(self) -> list[str]:
        names: list[str] = self._batch.observation_names()
        return names

    def final_metrics(self, i: int) -> dict[str, Any] | None:
        """Metrics of the episode environment ``i`` finished on the last step, or ``None``."""
        metrics: dict[str, Any] | None = self._batch.final_metrics(i)
        return metrics

    def river_of(self, i: int) -> _core.River:
        """The river of environment ``i``'s current episode."""
        river: _core.River = self._batch.river(i)
        return river

    def episode_metrics(self, i: int) -> dict[str, Any]:
        """Metrics of environment ``i``'s running episode."""
        metrics: dict[str, Any] = self._batch.metrics(i)
        return metrics

    # -- helpers -----------------------------------------------------------------------------------

    def _out(self, a: np.ndarray) -> np.ndarray:
        return a.copy() if self.copy else a

    def _action_values(self, actions: Any) -> np.ndarray:
        arr = np.asarray(actions)
        levels = self._single._levels
        n = self.num_envs
        if levels is not None:
            if arr.shape not in ((n,), (n, 1)) or not np.issubdtype(arr.dtype, np.integer):
                raise ValueError(
                    f"invalid actions: expected {n} integers in [0, {len(levels) - 1}], got {arr!r}"
                )
            idx = arr.reshape(n)
            if (idx < 0).any() or (idx >= len(levels)).any():
                raise ValueError(f"invalid actions {idx}: expected integers in [0, {len(levels) - 1}]")
            return np.asarray(levels[idx], dtype=np.float64)
        if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
            raise TypeError(f"invalid actions dtype {arr.dtype}: expected real numbers of shape ({n}, 1)")
        if arr.shape not in ((n, 1), (n,)):
            raise ValueError(f"invalid actions shape {arr.shape}: expected ({n}, 1)")
        # The single env sees float32 actions; so does every env of the batch.
        values = arr.reshape(n).astype(np.float32).astype(np.float64)
        if not np.isfinite(values).all():
            bad = int(np.flatnonzero(~np.isfinite(values))[0])
            raise ValueError(f"invalid actions[{bad}] = {values[bad]}: must be a finite number in [-1, 1]")
        return values

    def _infos(self) -> dict[str, Any]:
        infos: dict[str, Any] = {}
        if self.reward_terms:
            every = np.ones(self.num_envs, dtype=np.bool_)
            terms: dict[str, Any] = {}
            for k, name in enumerate(_TERMS):
                terms[name] = self._terms[:, k].copy()
                terms[f"_{name}"] = every.copy()
            infos = {"reward_terms": terms, "_reward_terms": every}
        ended = np.flatnonzero(self._terminated | self._truncated)
        same_step = self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
        for i in ended:
            metrics = self.final_metrics(int(i))
            env_info: dict[str, Any] = {
                "reward_terms": {name: float(self._terms[i, k]) for k, name in enumerate(_TERMS)},
                "episode_metrics": metrics,
                "is_success": metrics is not None and metrics["end_reason"] == "end-of-reach",
            }
            if same_step:
                infos = self._add_info(
                    infos, {"final_obs": self._final_obs[i].copy(), "final_info": env_info}, int(i)
                )
            else:
                infos = self._add_info(
                    infos, {"episode_metrics": metrics, "is_success": env_info["is_success"]}, int(i)
                )
        return infos


def make_discrete_vector(num_envs: int = 1, **kwargs: Any) -> RiverVectorEnv:
    """The vector form of ``asv_gym/RiverDiscrete-v0``."""
    kwargs.setdefault("discrete_actions", 5)
    return RiverVectorEnv(num_envs, **kwargs)
