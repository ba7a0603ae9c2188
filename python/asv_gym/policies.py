"""Heading policies for evaluation: the APF experts, baselines, SB3 models and any callable.

A policy maps a batch of observations ``(N, D)`` from a :class:`asv_gym.vector.RiverVectorEnv`
to a batch of actions ``(N, 1)``; it may also look at the vector env (the experts read the true
state through it).

- the planners of :data:`asv_gym.env.EXPERTS` (``colreg-apf``, ``colreg-apf-r2``, ``gecui-apf``,
  ``khatib-apf``, ``balance``), batched in Rust;
- ``random`` — uniform actions from a seeded generator;
- ``sb3:PATH`` — a stable-baselines3 model file (PPO, SAC, TD3, A2C or DDPG), loaded without
  unpickling; a ``normalization.json`` beside it is applied to the observations;
- any Python callable ``f(obs) -> actions``.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from asv_gym.env import EXPERTS
from asv_gym.vector import RiverVectorEnv

PolicyFn = Callable[[np.ndarray, RiverVectorEnv], np.ndarray]


@dataclass
class Policy:
    name: str
    act: PolicyFn


def expert(name: str) -> Policy:
    return Policy(name, lambda obs, venv: venv.expert_actions(name))


def random_policy(seed: int = 0) -> Policy:
    rng = np.random.default_rng(seed)
    return Policy("random", lambda obs, venv: rng.uniform(-1.0, 1.0, (len(obs), 1)).astype(np.float32))


def sb3_policy(path: str) -> Policy:
    """Loads an SB3 model saved by ``baselines/train_ppo.py`` (or any SB3 ``.zip``) without
    unpickling anything (:func:`asv_gym.sb3.load_model`); a ``normalization.json`` beside it
    normalises the observations as the training ``VecNormalize`` did."""
    from asv_gym import sb3

    model = sb3.load_model(path)
    stats = os.path.join(os.path.dirname(path), sb3.NORMALIZATION_FILE)
    normalize = sb3.load_normalization(stats) if os.path.exists(stats) else None

    def act(obs: np.ndarray, venv: RiverVectorEnv) -> np.ndarray:
        x = normalize(obs) if normalize is not None else obs
        actions, _ = model.predict(x, deterministic=True)
        return np.asarray(actions, dtype=np.float32).reshape(len(obs), -1)

    return Policy(f"sb3:{path}", act)


def make_policy(spec: str | Callable[[np.ndarray], np.ndarray], seed: int = 0) -> Policy:
    """A policy from its name (see the module docs) or a callable ``f(obs) -> actions``."""
    if callable(spec):
        fn = spec
        return Policy(
            getattr(fn, "__name__", "callable"), lambda obs, venv: np.asarray(fn(obs), dtype=np.float32)
        )
    if spec in EXPERTS:
        return expert(spec)
    if spec == "random":
        return random_policy(seed)
    if spec.startswith("sb3:"):
        return sb3_policy(spec[4:])
    raise ValueError(f"unknown policy {spec!r}: expected one of {', '.join(EXPERTS)}, random, sb3:PATH")
