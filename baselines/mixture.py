"""The learned baselines' training environments (``train_ppo.py``, ``bc_dagger.py``)."""

from __future__ import annotations

from asv_gym.sb3 import MixedVecEnv, RiverVecEnv
from asv_gym.suites import TIGHT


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
