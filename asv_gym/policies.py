"""Heading policies for evaluation: the APF experts, baselines, SB3 models and any callable.

A policy maps a batch of observations ``(N, D)`` from a :class:`asv_gym.vector.RiverVectorEnv`
to a batch of actions ``(N, 1)``; it may also look at the vector env (the experts read the true
state through it).

- the planners of :data:`asv_gym.env.EXPERTS` (``colreg-apf``, ``colreg-apf-r2``, ``vo``,
  ``sbmpc``, ``gecui-apf``, ``khatib-apf``, ``balance``), batched in Rust;
- ``random`` — uniform actions from a generator seeded anew for each family (from the seed and
  the family's name, so a family's episodes do not depend on which families ran before it);
- ``sb3:PATH`` — a stable-baselines3 model file (PPO, SAC, TD3, A2C or DDPG), loaded without
  unpickling; a ``normalization.json`` beside it is applied to the observations;
- ``rllib:PATH`` — an RLlib checkpoint (``baselines/train_rllib.py``; needs the ``ray`` extra);
- any Python callable ``f(obs) -> actions``.
"""

from __future__ import annotations

import os
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from asv_gym.env import EXPERTS
from asv_gym.vector import RiverVectorEnv

PolicyFn = Callable[[np.ndarray, RiverVectorEnv], np.ndarray]


def _stateless(family: str) -> None:
    pass


@dataclass
class Policy:
    name: str
    act: PolicyFn
    #: Called before each family is run, with its name: a policy with state restarts it there.
    start: Callable[[str], None] = field(default=_stateless)
    #: The observation size the policy was made for (a trained model's), ``None`` for any.
    observation_size: int | None = None


def expert(name: str) -> Policy:
    return Policy(name, lambda obs, venv: venv.expert_actions(name))


class _Uniform:
    """Uniform actions; the generator restarts for each family from ``(seed, crc32(family))``."""

    def __init__(self, seed: int) -> None:
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def start(self, family: str) -> None:
        self.rng = np.random.default_rng([self.seed, zlib.crc32(family.encode())])

    def __call__(self, obs: np.ndarray, venv: RiverVectorEnv) -> np.ndarray:
        return self.rng.uniform(-1.0, 1.0, (len(obs), 1)).astype(np.float32)


def random_policy(seed: int = 0) -> Policy:
    uniform = _Uniform(seed)
    return Policy("random", uniform, uniform.start)


def sb3_policy(path: str) -> Policy:
    """Loads an SB3 model saved by ``baselines/train_ppo.py`` (or any SB3 ``.zip``) without
    unpickling anything (:func:`asv_gym.bench.models.load_model`); a ``normalization.json`` beside it
    normalises the observations as the training ``VecNormalize`` did.

    Sets torch to one intra-op thread (``torch.set_num_threads(1)``, process-wide): a forward pass
    over one batch of observations gains nothing from more, the threads' spinning starves the
    simulator (a benchmark ran three times slower beside another), and the actions then do not
    depend on the machine's thread count."""
    import torch

    from asv_gym.bench import models

    torch.set_num_threads(1)
    model = models.load_model(path)
    stats = os.path.join(os.path.dirname(path), models.NORMALIZATION_FILE)
    size = model.observation_space.shape[0]
    normalize = models.load_normalization(stats, size) if os.path.exists(stats) else None

    def act(obs: np.ndarray, venv: RiverVectorEnv) -> np.ndarray:
        x = normalize(obs) if normalize is not None else obs
        actions, _ = model.predict(x, deterministic=True)
        return np.asarray(actions, dtype=np.float32).reshape(len(obs), -1)

    return Policy(f"sb3:{path}", act, observation_size=size)


def rllib_policy(path: str) -> Policy:
    """An RLlib checkpoint's deterministic policy (:func:`asv_gym.rllib.load_policy`)."""
    from asv_gym import rllib

    if not os.path.isdir(path):
        raise FileNotFoundError(f"invalid policy 'rllib:{path}': no such checkpoint folder")
    try:
        fn = rllib.load_policy(path)
    except ImportError as e:
        raise ValueError(
            f"policy 'rllib:{path}' needs the ray extra (pip install 'asv-gym[ray]'): {e}"
        ) from e
    return Policy(f"rllib:{path}", lambda obs, venv: fn(obs))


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
    if spec.startswith("rllib:"):
        return rllib_policy(spec[6:])
    raise ValueError(
        f"unknown policy {spec!r}: expected one of {', '.join(EXPERTS)}, random, sb3:PATH, rllib:PATH"
    )
