"""Trained model files, read and written without running pickled code: stable-baselines3
``.zip`` models (:func:`load_model`) and the observation statistics saved beside them as
``normalization.json`` (:func:`write_normalization`, :func:`read_normalization`)."""

from __future__ import annotations

import importlib
import json
import math
import os
import re
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from asv_gym import _core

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
