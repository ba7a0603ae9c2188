"""The learned baselines' training environments (``train_ppo.py``, ``bc_dagger.py``)."""

from __future__ import annotations

from typing import Any

from asv_gym.sb3 import MixedVecEnv, RiverVecEnv
from asv_gym.suites import TIGHT

#: Denser traffic for a share of the training environments: 2–4 target ships, where the
#: default family has 0–2 (the ``dense`` families of the benchmark draw 3–5, on rivers no
#: training sees).
DENSER: dict[str, Any] = {"static_obstacles": [0, 2], "targets": [2, 4]}
#: Domain randomisation of the river's shape for a share of the training environments: down to
#: 60 m wide and bends down to 120 m radius, where the default pool is 70–150 m wide with bends
#: of 150 m radius and more (the benchmark's ``narrow`` and ``long-bendy`` rivers are narrower
#: or bendier still, and on the test split).
RIVERS: dict[str, Any] = {"river": {"width_min": 60.0, "width_max": 150.0, "max_curvature": 1.0 / 120.0}}
#: Domain randomisation of the ASV's Nomoto model, drawn each episode about its defaults (gain
#: K 1, time constant T 1 s, docs/vessels.md): K ±30 %, T from 0.6 to 2 s.
DYNAMICS: dict[str, Any] = {"asv_dynamics": {"gain": [0.7, 1.3], "time_constant": [0.6, 2.0]}}


def training_mixture(
    envs: int,
    tight_envs: int,
    dense_envs: int = 0,
    river_envs: int = 0,
    randomise_dynamics: bool = False,
    **settings: Any,
) -> MixedVecEnv:
    """The learned baselines' training environments, all on the training split: ``tight_envs`` of
    the ``envs`` on blocked shoals (the ``tight`` placement of :data:`asv_gym.suites.TIGHT`, where
    only a port passage exists, so that a policy meets the Rule 2(b) case it is tested on),
    ``dense_envs`` in denser traffic (:data:`DENSER`), ``river_envs`` on narrower, bendier
    rivers (:data:`RIVERS`), the rest on the environment's default random family (the parts in
    that order: default, dense, rivers, tight; an empty one left out); with
    ``randomise_dynamics``, every part draws the ASV's dynamics (:data:`DYNAMICS`); ``settings``
    (``nearest``, say) go to every part."""
    shares = {"tight_envs": tight_envs, "dense_envs": dense_envs, "river_envs": river_envs}
    if min(shares.values()) < 0 or sum(shares.values()) >= envs:
        raise ValueError(f"tight_envs + dense_envs + river_envs must be in [0, envs): got {shares} of {envs}")
    extra = {**(DYNAMICS if randomise_dynamics else {}), **settings}
    parts = [RiverVecEnv(envs - sum(shares.values()), **extra)]
    if dense_envs:
        parts.append(RiverVecEnv(dense_envs, **DENSER, **extra))
    if river_envs:
        parts.append(RiverVecEnv(river_envs, **RIVERS, **extra))
    if tight_envs:
        parts.append(RiverVecEnv(tight_envs, **TIGHT, **extra))
    return MixedVecEnv(parts)
