"""A stable-baselines3 ``VecEnv`` stepping the native Rust batch directly.

SB3 resets finished environments at once and hands back the final observation in
``infos[i]["terminal_observation"]``, with ``infos[i]["TimeLimit.truncated"]`` telling a
truncation from a termination; that is Gymnasium's same-step autoreset, so :class:`RiverVecEnv`
wraps a :class:`asv_gym.vector.RiverVectorEnv` in that mode. Works under ``VecNormalize`` and
``VecMonitor``; ``infos[i]["episode_metrics"]`` carries the environment's own episode metrics.
:class:`MixedVecEnv` puts batches of different scenario families side by side as one ``VecEnv``
(``baselines/mixture.py`` makes the learned baselines' training mixture with it). Trained model
files are read and written by :mod:`asv_gym.bench.models`.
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
        if actions is None:
            raise TypeError(f"invalid actions None: expected an array of {self.num_envs} actions")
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
                metrics = self.venv._final_metrics(int(i))
                infos[i] = {
                    "terminal_observation": final_obs[i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                    "episode_metrics": metrics,
                    "is_success": metrics is not None and metrics["is_success"],
                }
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        # Every environment of the batch shares the vector env's settings.
        shared = {"observation_space": "single_observation_space", "action_space": "single_action_space"}
        value = getattr(self.venv, shared.get(attr_name, attr_name))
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
        if method_name == "observation_names":
            return [self.venv.observation_names() for _ in self._indices(indices)]
        raise AttributeError(
            f"RiverVecEnv has no per-environment method {method_name!r} "
            "(available: expert_action, observation_names; episode metrics come in infos)"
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
        return _index_list(indices, self.num_envs)


def _index_list(indices: VecEnvIndices, num_envs: int) -> list[int]:
    """SB3's ``indices`` argument (None for all, one index, or several) as a list of indices in
    ``[0, num_envs)``, a negative one counting from the end as Python's do; ``IndexError`` or
    ``TypeError`` naming the argument otherwise."""
    if indices is None:
        return list(range(num_envs))
    listed = [indices] if isinstance(indices, int | np.integer) else list(indices)
    out = []
    for i in listed:
        if isinstance(i, bool) or not isinstance(i, int | np.integer):
            raise TypeError(f"invalid `indices` = {indices!r}: expected environment indices (integers)")
        if not -num_envs <= i < num_envs:
            raise IndexError(f"invalid `indices` = {indices!r}: {num_envs} environments, 0 to {num_envs - 1}")
        out.append(int(i) % num_envs)
    return out


class MixedVecEnv(VecEnv):
    """Several :class:`RiverVecEnv` batches, each of its own scenario family, as one ``VecEnv``:
    how a training run mixes families (a share of blocked shoals among the default episodes, say).

    Environment ``i`` of the whole is environment ``i - offset`` of its part, in the order the
    parts are given; ``seed(s)`` seeds environment ``i`` with ``s + i``, as SB3's vector envs do.

    Args:
        parts: the batches; their observation and action spaces must be equal.
    """

    def __init__(self, parts: Sequence[RiverVecEnv]) -> None:
        if not parts:
            raise ValueError("MixedVecEnv needs at least one part")
        first = parts[0]
        for k, part in enumerate(parts):
            if (part.observation_space, part.action_space) != (first.observation_space, first.action_space):
                raise ValueError(
                    f"MixedVecEnv parts[{k}] has spaces {part.observation_space}, {part.action_space}; "
                    f"parts[0] has {first.observation_space}, {first.action_space}"
                )
        self.parts = list(parts)
        self._offsets = np.cumsum([0] + [p.num_envs for p in parts]).tolist()
        super().__init__(self._offsets[-1], first.observation_space, first.action_space)

    def _slices(self) -> list[tuple[RiverVecEnv, slice]]:
        return [
            (p, slice(lo, hi))
            for p, lo, hi in zip(self.parts, self._offsets, self._offsets[1:], strict=False)
        ]

    def reset(self) -> VecEnvObs:
        obs = []
        for part, sl in self._slices():
            seeds = self._seeds[sl]
            if seeds and seeds[0] is not None:
                part.seed(seeds[0])  # contiguous, as VecEnv.seed sets them
            if self._options:
                part.set_options(self._options[sl])
            obs.append(np.asarray(part.reset()))
        self._reset_seeds()
        self._reset_options()
        return np.concatenate(obs)

    def step_async(self, actions: np.ndarray) -> None:
        for part, sl in self._slices():
            part.step_async(actions[sl])

    def step_wait(self) -> VecEnvStepReturn:
        results = [part.step_wait() for part in self.parts]
        obs, rewards, dones, infos = zip(*results, strict=True)
        return (
            np.concatenate(obs),
            np.concatenate(rewards),
            np.concatenate(dones),
            [info for part_infos in infos for info in part_infos],
        )

    def close(self) -> None:
        for part in self.parts:
            part.close()

    def _split(self, indices: VecEnvIndices) -> list[tuple[RiverVecEnv, list[int]]]:
        """The parts holding ``indices``, with the indices within each."""
        wanted = _index_list(indices, self.num_envs)
        out = []
        for part, sl in self._slices():
            mine = [i - sl.start for i in wanted if sl.start <= i < sl.stop]
            if mine:
                out.append((part, mine))
        return out

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [v for part, idx in self._split(indices) for v in part.get_attr(attr_name, idx)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(
            f"MixedVecEnv environments are configured at construction; cannot set {attr_name!r}"
        )

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        return [
            v
            for part, idx in self._split(indices)
            for v in part.env_method(method_name, *method_args, indices=idx, **method_kwargs)
        ]

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper[Any, Any, Any, Any]], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for part, idx in self._split(indices) for _ in idx]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [frame for part in self.parts for frame in part.get_images()]

    def expert_actions(self, name: str | Sequence[str] = "colreg-apf") -> np.ndarray:
        """Batched expert actions of every part: of planner ``name``, or of ``name[k]`` in part
        ``k`` (one name per part)."""
        names = [name] * len(self.parts) if isinstance(name, str) else list(name)
        if len(names) != len(self.parts):
            raise ValueError(f"expert_actions got {len(names)} planner names for {len(self.parts)} parts")
        return np.concatenate([part.expert_actions(n) for part, n in zip(self.parts, names, strict=True)])


class MultiAgentVecEnv(VecEnv):
    """Every agent slot of ``num_worlds`` multi-agent worlds as one SB3 environment: one policy
    shared by all agents (parameter sharing), the worlds stepped in one Rust call
    (:class:`asv_gym.multi_vector.MultiVectorEnv`, whose docs say what a slot holds).

    ``infos[i]["alive"]`` says whether slot ``i`` held a running agent after the step; an
    ending gives ``terminal_observation``, ``TimeLimit.truncated`` and ``episode_metrics`` as
    :class:`RiverVecEnv` does. ``seed(s)`` seeds world ``w`` with ``s + w·K`` (modulo 2⁶⁴), its
    first slot's seed.

    The padding slots are samples too: their zero observations and rewards enter PPO's batches,
    VecNormalize's statistics (half the slot-steps of ``baselines/train_selfplay.py``'s family,
    most of them ferries that have landed while the ships on lanes sail on) and, joined to the
    next episode without a ``done`` between, VecMonitor's episode lengths (not its returns). Mask
    them with ``alive`` where that matters.

    Args:
        num_worlds, scenario, seed, **kwargs: as for :class:`asv_gym.multi_vector.MultiVectorEnv`.
    """

    def __init__(
        self,
        num_worlds: int = 8,
        scenario: str | os.PathLike[str] | Mapping[str, Any] = "random",
        *,
        seed: int = 0,
        **kwargs: Any,
    ) -> None:
        from asv_gym.env import observation_space
        from asv_gym.multi_vector import MultiVectorEnv

        self.venv = MultiVectorEnv(num_worlds, scenario, seed=seed, **kwargs)
        self.agent_slots = self.venv.agent_slots
        self._actions: Any = None
        self.render_mode = None  # frames come from asv_gym.multi.MultiRiverEnv
        box = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        super().__init__(self.venv.num_slots, observation_space(self.venv.observation_size), box)

    def reset(self) -> VecEnvObs:
        k = self.agent_slots
        seeds = [self._seeds[w * k] for w in range(self.venv.num_worlds)]
        obs = self.venv.reset([None if s is None else int(s) % 2**64 for s in seeds])
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        if actions is None:
            raise TypeError(f"invalid actions None: expected an array of {self.num_envs} actions")
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() called before step_async()")
        obs, rewards, terminated, truncated = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{"alive": bool(a)} for a in self.venv.alive]
        for i in np.flatnonzero(dones):
            metrics = self.venv.final_metrics(int(i))
            infos[i].update(
                terminal_observation=self.venv.final_obs[i].copy(),
                episode_metrics=metrics,
                is_success=metrics is not None and metrics["is_success"],
            )
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self, attr_name)
        return [value for _ in _index_list(indices, self.num_envs)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(
            f"MultiAgentVecEnv environments are configured at construction; cannot set {attr_name!r}"
        )

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        if method_name == "expert_action":
            actions = self.venv.expert_actions(*method_args, **method_kwargs)
            return [actions[i] for i in _index_list(indices, self.num_envs)]
        raise AttributeError(
            f"MultiAgentVecEnv has no per-environment method {method_name!r} (available: expert_action)"
        )

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper[Any, Any, Any, Any]], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in _index_list(indices, self.num_envs)]

    def expert_actions(self, name: str = "colreg-apf") -> np.ndarray:
        """Every slot's planner action (one Rust call), shape ``(num_envs, 1)``."""
        return self.venv.expert_actions(name)
