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
Infos are those a ``SyncVectorEnv`` returns, key for key (tested): dicts of arrays with ``_key``
masks, per Gymnasium's conventions. ``reward_terms`` holds the terms of every environment that
stepped (masked out, and zero, for one the step reset under ``NEXT_STEP`` and for one whose
episode ended under ``SAME_STEP``, whose terms are in ``final_info``); for environments whose
episode ended, ``episode_metrics`` and ``is_success``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any, NoReturn

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from asv_gym import _core
from asv_gym.env import (
    DISCRETE_LEVELS,
    REWARD_TERMS,
    _action_values,
    _check_render_settings,
    _check_seed,
    _independent_copy,
    _refuse_pickle,
    _task_arguments,
    action_levels,
    action_space,
    observation_space,
)


class RiverVectorEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    """``num_envs`` river environments in one Rust batch.

    Args:
        num_envs: number of environments.
        scenario, render_mode, discrete_actions, render_size, render_view_m, **settings: as for
            :class:`asv_gym.RiverEnv`; ``render()`` returns a frame per environment.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default) or ``SAME_STEP``, or the name or
            value of either (``"NEXT_STEP"`` or ``"NextStep"``).
        copy: return fresh arrays from ``reset``/``step`` (default); ``False`` returns the
            environment's own buffers, which the next call overwrites.
        reward_terms: report ``infos["reward_terms"]`` for the environments that stepped
            (default; see the module docs); ``False`` leaves it out.

    Episodes are truncated by ``max_steps`` alone; ``max_episode_steps`` is refused, so that
    there is one truncation mechanism.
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
        if max_episode_steps is not None:
            raise ValueError(
                f"invalid `max_episode_steps` = {max_episode_steps!r}: RiverVectorEnv truncates episodes "
                "by its own `max_steps` setting; pass max_steps= instead"
            )
        modes = {AutoresetMode(value) for value in _core.schema()["autoreset_modes"]}
        names = {m.name: m for m in modes} | {m.value: m for m in modes}
        mode: AutoresetMode | None = None
        if isinstance(autoreset_mode, AutoresetMode):
            mode = autoreset_mode if autoreset_mode in modes else None
        elif isinstance(autoreset_mode, str):
            mode = names.get(autoreset_mode)
        if mode is None:
            raise ValueError(
                f"invalid `autoreset_mode` = {autoreset_mode!r}: expected AutoresetMode.NEXT_STEP or "
                f"SAME_STEP, or one of their names or values {sorted(names)}"
            )
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or not 1 <= num_envs <= _core.MAX_ENVS:
            raise ValueError(
                f"invalid `num_envs` = {num_envs!r}: expected an integer from 1 to {_core.MAX_ENVS}"
            )
        self.render_size = _check_render_settings(render_mode, render_size, render_view_m, ["rgb_array"])
        self.render_view_m = float(render_view_m)
        self._levels = action_levels(discrete_actions)
        config, source, random_params = _task_arguments(scenario, settings)
        self._batch = _core.Batch(
            config,
            source,
            num_envs,
            random=random_params,
            seed=0,
            autoreset=mode.value,
        )
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.copy = copy
        self.reward_terms = reward_terms
        size = self._batch.observation_size
        self.single_observation_space = observation_space(size)
        self.single_action_space = action_space(self._levels)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.metadata = {
            "render_modes": ["rgb_array"],
            "render_fps": 1.0 / self._batch.control_dt,
            "autoreset_mode": mode,
        }
        self._obs = np.zeros((num_envs, size), dtype=np.float32)
        self._final_obs = np.zeros((num_envs, size), dtype=np.float32)
        self._rewards = np.zeros(num_envs, dtype=np.float64)
        self._terminated = np.zeros(num_envs, dtype=np.bool_)
        self._truncated = np.zeros(num_envs, dtype=np.bool_)
        self._terms = np.zeros((num_envs, len(REWARD_TERMS)), dtype=np.float64)
        self._actions = np.zeros(num_envs, dtype=np.float64)
        # NEXT_STEP: the environments the next step resets (their episode ended on the last).
        self._resetting = np.zeros(num_envs, dtype=np.bool_)
        self._seeded = False

    # -- the Gymnasium API -------------------------------------------------------------------------

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"invalid `options`: only `reset_mask` is understood, got {sorted(options)}")
        if seed is None or isinstance(seed, int | np.integer):
            if seed is None and not self._seeded:
                seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> np.uint64(1))
            first = None if seed is None else _check_seed(seed)
            if first is not None:
                _check_seed(first + self.num_envs - 1, "seed + num_envs - 1")
            seeds: list[int | None] = [None if first is None else first + i for i in range(self.num_envs)]
        else:
            if isinstance(seed, str | bytes) or not hasattr(seed, "__len__"):
                raise TypeError(f"invalid `seed` = {seed!r}: expected an int, a list of ints, or None")
            seeds = [None if s is None else _check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
            if len(seeds) != self.num_envs:
                raise ValueError(f"invalid `seed`: expected {self.num_envs} seeds, got {len(seeds)}")
        self._seeded = True
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_:
                raise ValueError(f"invalid `reset_mask`: expected a bool array of shape ({self.num_envs},)")
            if not mask.any():
                raise ValueError("invalid `reset_mask`: no environment is marked for a reset")
            mask = np.ascontiguousarray(mask)
        self._batch.reset(seeds, self._obs, mask)
        if mask is None:
            self._resetting = np.zeros(self.num_envs, dtype=np.bool_)
        else:
            self._resetting[mask] = False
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
        ended = self._terminated | self._truncated
        infos = self._infos(ended)
        self._resetting = ended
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
        return tuple(self.frame(i) for i in range(self.num_envs))

    # -- extras ------------------------------------------------------------------------------------

    def expert_actions(self, name: str = "colreg-apf") -> np.ndarray:
        """The action planner ``name`` would take now in every environment, in the batched
        action space, from one Rust call. Asked before every step, as an expert steering or
        labelling does, the decisions are computed by the step before, in its own pass over the
        environments (the same numbers, bit for bit, without a second walk through their memory)
        once two steps in a row were asked for."""
        out = np.zeros(self.num_envs, dtype=np.float64)
        self._batch.expert_actions(name, out)
        levels = self._levels
        if levels is None:
            return out.astype(np.float32).reshape(self.num_envs, 1)
        nearest: np.ndarray = np.abs(out[:, None] - levels[None, :]).argmin(axis=1).astype(np.int64)
        return nearest

    def observation_names(self) -> list[str]:
        names: list[str] = self._batch.observation_names()
        return names

    def river_of(self, i: int) -> _core.River:
        """The river of environment ``i``'s current episode."""
        river: _core.River = self._batch.river(self._index(i))
        return river

    def scene(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Environment ``i``'s river and static obstacles now: the left and right banks, each
        ``(n, 2)`` in metres upstream to downstream, and the obstacles ``(k, 3)`` as x, y, radius."""
        left, right, obstacles = self._batch.scene(self._index(i))
        return left, right, obstacles

    def frame(self, i: int) -> np.ndarray:
        """Environment ``i``'s frame now, ``(height, width, 3)`` uint8, as :meth:`render` draws
        each (``render_size``, ``render_view_m``), whatever the render mode: one environment's
        frame without drawing the others'."""
        width, height = self.render_size
        frame: np.ndarray = self._batch.render(self._index(i), width, height, self.render_view_m)
        return frame

    def trail(self, i: int) -> np.ndarray:
        """Environment ``i``'s recent ASV track, one point per control step (up to the schema's
        ``trail_length``), ``(n, 2)``; right after an episode ends under next-step autoreset, that
        episode's track."""
        trail: np.ndarray = self._batch.trail(self._index(i))
        return trail

    # -- helpers -----------------------------------------------------------------------------------

    def _index(self, i: Any) -> int:
        """``i`` checked to be an environment's index: an integer from 0 to ``num_envs − 1``."""
        if isinstance(i, bool) or not isinstance(i, int | np.integer):
            raise TypeError(f"invalid environment index {i!r}: expected an integer")
        if not 0 <= i < self.num_envs:
            raise ValueError(f"invalid environment index {i}: expected 0 to {self.num_envs - 1}")
        return int(i)

    def _final_metrics(self, i: int) -> dict[str, Any] | None:
        """Metrics of the episode environment ``i`` finished on the last step, or ``None``: what
        ``infos["episode_metrics"]`` holds for it, as one dictionary (for the package's adapters)."""
        metrics: dict[str, Any] | None = self._batch.final_metrics(i)
        return metrics

    def _out(self, a: np.ndarray) -> np.ndarray:
        return a.copy() if self.copy else a

    def _action_values(self, actions: Any) -> np.ndarray:
        return _action_values(actions, self._levels, self.num_envs)

    def __deepcopy__(self, memo: dict[int, Any]) -> RiverVectorEnv:
        """An independent vector env in the same state (the Rust batch is cloned)."""
        return _independent_copy(self, memo)

    def __copy__(self) -> RiverVectorEnv:
        return _independent_copy(self, {})

    def __reduce__(self) -> NoReturn:
        _refuse_pickle(type(self).__name__)

    def _infos(self, ended: np.ndarray) -> dict[str, Any]:
        """This step's infos exactly as a ``SyncVectorEnv`` of ``River-v0`` merges them: the same
        keys in the same order, dtypes and masks (``ended``: the environments whose episode
        ended). ``reward_terms`` is built from the batch's columns in a few NumPy calls; only the
        environments whose episode ended go through the per-environment merge."""
        if self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP:
            # An ending environment reports its step in final_info; its own info is the reset's.
            stepped = ~ended
            entries = [
                (int(i), {"final_obs": self._final_obs[i].copy(), "final_info": self._env_info(i)})
                for i in np.flatnonzero(ended)
            ]
        else:
            # An environment reset by this step reports nothing; an ending one adds its metrics.
            stepped = ~self._resetting
            entries = [(int(i), self._env_info(i, terms=False)) for i in np.flatnonzero(ended)]
        merged = merge_infos(self.num_envs, entries) if entries else {}
        every = bool(stepped.all())
        if not self.reward_terms or not (every or stepped.any()):
            return merged
        # One array of the terms by name and one of their masks, each name a row of its own.
        values = self._terms.T.copy()
        if not every:
            np.copyto(values, 0.0, where=~stepped)
        masks = np.repeat(stepped[None, :], len(REWARD_TERMS) + 1, axis=0)
        terms: dict[str, Any] = {}
        for k, name in enumerate(REWARD_TERMS):
            terms[name], terms[f"_{name}"] = values[k], masks[k]
        infos = {"reward_terms": terms, "_reward_terms": masks[-1]}
        if entries and entries[0][0] < int(np.argmax(stepped)):
            # The first environment to report ended: its keys come first.
            return merged | infos
        return infos | merged

    def _env_info(self, i: np.integer[Any] | int, terms: bool = True) -> dict[str, Any]:
        """The info ``River-v0`` returns for environment ``i``'s step that ended its episode
        (without its ``reward_terms`` when ``terms`` is false)."""
        metrics = self._final_metrics(int(i))
        info: dict[str, Any] = {}
        if terms:
            info["reward_terms"] = {name: float(self._terms[i, k]) for k, name in enumerate(REWARD_TERMS)}
        info["episode_metrics"] = metrics
        info["is_success"] = metrics is not None and metrics["is_success"]
        return info


def merge_infos(num_envs: int, entries: list[tuple[int, dict[str, Any]]]) -> dict[str, Any]:
    """What successive calls of Gymnasium's ``VectorEnv._add_info(infos, info, i)`` make of
    ``entries`` (environment index, its info), in order, for infos such as ``River-v0``'s whose
    every key holds values of one kind across the environments (all dicts, or all values of one
    shape): each key an array over the environments with a ``_key`` mask, a dict merged key by
    key, ``final_obs`` an object array; a value's array takes the dtype of the first
    environment's value. Key by key rather than environment by environment, so that each array
    and mask is made once."""
    # Per key, the environments that report it and their values, in lists of their own (a pair
    # per value would be an object for the garbage collector to track).
    columns: dict[str, tuple[list[int], list[Any]]] = {}
    for i, info in entries:
        for key, value in info.items():
            column = columns.get(key)
            if column is None:
                column = columns[key] = ([], [])
            column[0].append(i)
            column[1].append(value)
    infos: dict[str, Any] = {}
    masks: dict[tuple[int, ...], np.ndarray] = {}
    for key, (where, values) in columns.items():
        first = values[0]
        array: Any
        if key != "final_obs" and isinstance(first, dict):
            array = merge_infos(num_envs, list(zip(where, values, strict=True)))
        else:
            if key == "final_obs":
                array = np.empty(num_envs, dtype=object)  # all None, as np.full(..., None) makes it
            elif type(first) in (int, float, bool) or issubclass(type(first), np.number):
                array = np.zeros(num_envs, dtype=type(first))
            elif isinstance(first, np.ndarray):
                array = np.zeros((num_envs, *first.shape), dtype=first.dtype)
            else:
                array = np.empty(num_envs, dtype=object)
            if len(where) == 1:
                array[where[0]] = first
            else:
                for i, value in zip(where, values, strict=True):
                    array[i] = value
        # Keys that the same environments report share one mask, copied for each.
        which = tuple(where)
        mask = masks.get(which)
        if mask is None:
            mask = masks[which] = np.zeros(num_envs, dtype=np.bool_)
            for i in where:
                mask[i] = True
        infos[key], infos[f"_{key}"] = array, mask.copy()
    return infos


def make_discrete_vector(num_envs: int = 1, **kwargs: Any) -> RiverVectorEnv:
    """The vector form of ``asv_gym/RiverDiscrete-v0``."""
    kwargs.setdefault("discrete_actions", DISCRETE_LEVELS)
    return RiverVectorEnv(num_envs, **kwargs)
