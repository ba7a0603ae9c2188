"""A stable-baselines3 ``VecEnv`` stepping the native Rust batch directly.

SB3 resets finished environments at once and hands back the final observation in
``infos[i]["terminal_observation"]``, with ``infos[i]["TimeLimit.truncated"]`` telling a
truncation from a termination; that is Gymnasium's same-step autoreset, so :class:`RiverVecEnv`
wraps a :class:`asv_gym.vector.RiverVectorEnv` in that mode. Works under ``VecNormalize`` and
``VecMonitor``; ``infos[i]["episode_metrics"]`` carries the environment's own episode metrics.
:class:`MixedVecEnv` puts batches of different scenario families side by side as one ``VecEnv``
(:func:`training_mixture` is the learned baselines' training mixture).
"""

from __future__ import annotations

import importlib
import json
import math
import os
import re
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from asv_gym import _core
from asv_gym.suites import TIGHT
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
                metrics = self.venv.final_metrics(int(i))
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

    def expert_actions(self, name: str = "colreg-apf") -> np.ndarray:
        """Batched expert actions of every part."""
        return np.concatenate([part.expert_actions(name) for part in self.parts])


def training_mixture(envs: int, tight_envs: int) -> MixedVecEnv:
    """The learned baselines' training environments: ``envs`` on the training split, ``tight_envs``
    of them on blocked shoals (the ``tight`` placement of :data:`asv_gym.suites.TIGHT`, where only a
    port passage exists, so that a policy meets the Rule 2(b) case it is tested on), the rest on
    the environment's default random family."""
    if not 0 <= tight_envs < envs:
        raise ValueError(f"tight_envs must be in [0, envs): got {tight_envs} of {envs}")
    parts = [RiverVecEnv(envs - tight_envs)]
    if tight_envs:
        parts.append(RiverVecEnv(tight_envs, **TIGHT))
    return MixedVecEnv(parts)


# -- loading and saving trained models without running pickled code -------------------------------

#: Name of the observation-normalisation statistics saved beside a model.
NORMALIZATION_FILE = "normalization.json"


@dataclass(frozen=True)
class Normalization:
    """Observation statistics as ``normalization.json`` stores them."""

    mean: np.ndarray
    var: np.ndarray
    count: float
    clip_obs: float
    epsilon: float


def write_normalization(path: str, stats: Normalization) -> None:
    """Writes observation statistics as JSON (not a pickle, so that loading them runs no code)."""
    doc = {
        "format": "asv-gym observation normalization v1",
        "mean": np.asarray(stats.mean, dtype=np.float64).tolist(),
        "var": np.asarray(stats.var, dtype=np.float64).tolist(),
        "count": float(stats.count),
        "clip_obs": float(stats.clip_obs),
        "epsilon": float(stats.epsilon),
    }
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f)


def read_normalization(path: str, size: int | None = None) -> Normalization:
    """The statistics :func:`write_normalization` wrote, for observations of ``size`` slots when
    given; ``ValueError`` naming the file and what is wrong if they are malformed (not JSON,
    fields missing or of the wrong type, a mean or variance not finite, a negative variance,
    ``clip_obs`` not positive, ``epsilon`` or ``count`` negative, or the wrong length)."""

    def invalid(why: str) -> ValueError:
        return ValueError(f"invalid normalization file {path!r}: {why}")

    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
        raise invalid(f"not JSON ({type(e).__name__}: {e})") from None
    except OSError as e:
        raise invalid(f"cannot be read ({e.strerror or e})") from None
    if not isinstance(doc, dict):
        raise invalid(f"expected a JSON object, got {type(doc).__name__}")

    def field(name: str, convert: Callable[[Any], Any], default: Any = None) -> Any:
        if name not in doc:
            if default is None:
                raise invalid(f"missing field `{name}`")
            return default
        try:
            return convert(doc[name])
        except (TypeError, ValueError, OverflowError) as e:
            raise invalid(f"`{name}` = {repr(doc[name])[:60]} is not valid ({e})") from None

    def number(v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise TypeError(f"expected a number, got {type(v).__name__}")
        return float(v)

    def numbers(v: Any) -> np.ndarray:
        a = np.asarray(v)
        if a.dtype.kind not in "iuf":
            raise TypeError(f"expected a list of numbers, got elements of type {a.dtype}")
        return a.astype(np.float64)

    stats = Normalization(
        mean=field("mean", numbers),
        var=field("var", numbers),
        count=field("count", number, 0.0),
        clip_obs=field("clip_obs", number),
        epsilon=field("epsilon", number),
    )
    if stats.mean.ndim != 1 or stats.mean.shape != stats.var.shape:
        raise invalid("`mean` and `var` must be equal-length lists")
    if not (np.isfinite(stats.mean).all() and np.isfinite(stats.var).all() and (stats.var >= 0).all()):
        raise invalid("`mean` and `var` must be finite, and `var` not negative")
    if not (math.isfinite(stats.clip_obs) and stats.clip_obs > 0):
        raise invalid(f"`clip_obs` must be a positive number, got {stats.clip_obs}")
    for name in ("epsilon", "count"):
        value = getattr(stats, name)
        if not (math.isfinite(value) and value >= 0):
            raise invalid(f"`{name}` must be a number not below 0, got {value}")
    if size is not None and len(stats.mean) != size:
        raise invalid(f"statistics of {len(stats.mean)} observation slots, the model takes {size}")
    return stats


def save_normalization(vecnormalize: Any, path: str) -> None:
    """Writes the observation statistics of an SB3 ``VecNormalize`` (:func:`write_normalization`)."""
    rms = vecnormalize.obs_rms
    write_normalization(
        path, Normalization(rms.mean, rms.var, rms.count, vecnormalize.clip_obs, vecnormalize.epsilon)
    )


def load_normalization(path: str, size: int | None = None) -> Callable[[np.ndarray], np.ndarray]:
    """The observation normalisation saved by :func:`save_normalization` (for ``size`` slots when
    given, see :func:`read_normalization`), as a function; it computes what
    ``VecNormalize.normalize_obs`` computes."""
    stats = read_normalization(path, size)
    mean, std, clip = stats.mean, np.sqrt(stats.var + stats.epsilon), stats.clip_obs

    def normalize(obs: np.ndarray) -> np.ndarray:
        out: np.ndarray = np.clip((obs - mean) / std, -clip, clip).astype(np.float32)
        return out

    return normalize


def _space(field: str, entry: Mapping[str, Any]) -> gym.Space[Any]:
    kind = str(entry.get(":type:", ""))
    if "Discrete" in kind:
        return gym.spaces.Discrete(int(entry["n"]))
    if "Box" in kind:
        raw = entry["_shape"]
        shape = tuple(int(n) for n in (json.loads(raw) if isinstance(raw, str) else raw))
        low, high = (-_core.OBS_BOUND, _core.OBS_BOUND) if field == "observation_space" else (-1.0, 1.0)
        return gym.spaces.Box(low, high, shape, np.float32)
    raise ValueError(f"unsupported {field} {kind} in the model file")


def _policy_class(entry: Mapping[str, Any]) -> type:
    module = str(entry.get("__module__", ""))
    match = re.match(r"<function (\w+)\.__init__", str(entry.get("__init__", "")))
    if not module.startswith("stable_baselines3.") or match is None:
        raise ValueError(f"model file names a policy class outside stable-baselines3 ({module})")
    cls: type = getattr(importlib.import_module(module), match.group(1))
    return cls


def load_model(path: str) -> Any:
    """Loads an SB3 model ``.zip`` (PPO, SAC, TD3, A2C or DDPG) without unpickling anything.

    SB3 stores some attributes (the policy class, the spaces, schedules, buffers) as cloudpickle
    blobs, and unpickling runs code; every one of them is supplied here from plain data instead,
    so loading a model from a shared folder runs no code from it. The weights are tensors, which
    SB3 reads with ``torch.load(weights_only=True)``.
    """
    import stable_baselines3 as sb3

    if not os.path.isfile(path):
        raise FileNotFoundError(f"no SB3 model at {path!r}")
    try:
        with zipfile.ZipFile(path) as z:
            data = json.loads(z.read("data"))
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError) as e:
        raise ValueError(f"invalid SB3 model file {path!r}: {e}") from None
    custom: dict[str, Any] = {}
    for key, value in data.items():
        if not (isinstance(value, dict) and ":serialized:" in value):
            continue
        if key in ("observation_space", "action_space"):
            custom[key] = _space(key, value)
        elif key == "policy_class":
            custom[key] = _policy_class(value)
        elif key in ("lr_schedule", "clip_range", "clip_range_vf"):
            custom[key] = 0.0  # training schedules: unused when predicting
        else:
            custom[key] = None
    errors = []
    for algo in ("PPO", "SAC", "TD3", "A2C", "DDPG"):
        try:
            return getattr(sb3, algo).load(path, device="cpu", custom_objects=custom)
        except Exception as e:  # the zip names its own class; the others fail to load it
            errors.append(f"{algo}: {e}")
    raise ValueError(f"could not load {path!r} as a stable-baselines3 model ({'; '.join(errors)})")
