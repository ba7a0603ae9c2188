"""asv-gym: a fast Rust simulator of an autonomous surface vessel on a river.

The simulation core lives in Rust (``asv_gym._core``); this package is the Python face of it:

- :class:`River` — river geometry, the arc-length frame and the current;
- :class:`World` — one episode of a scenario, stepped one control period at a time;
- :func:`load_scenario` — a scenario from a built-in name, a TOML file or a dict;
- :class:`RiverEnv` — the Gymnasium environment, registered as ``asv_gym/River-v0`` (continuous
  heading command) and ``asv_gym/RiverDiscrete-v0`` (five turn levels);
- :mod:`asv_gym.paper` — the source paper's reproduction (``asv-gym paper``).
"""

import os

try:
    from asv_gym._core import River, World, __version__, builtin_scenarios, planner_methods
except ModuleNotFoundError as e:
    if e.name != "asv_gym._core":
        raise
    raise ImportError(
        f"asv_gym's compiled core (asv_gym._core) is not in {os.path.dirname(os.path.abspath(__file__))}: "
        "that is the source folder of a checkout, which Python imports instead of an installed asv_gym "
        "when it runs in the repository root. Build it in place with `pip install -e .`, or run from "
        "another folder to use the installed package."
    ) from e

import gymnasium

import _asv_gym_ids
from asv_gym.env import RiverEnv
from asv_gym.scenario import load_scenario, make_world

# The ids are written in `_asv_gym_ids`, which the installed `asv_gym_ids.pth` also runs in every
# process that imports Gymnasium, so that fresh worker processes (spawn, forkserver) know them.
_asv_gym_ids.register(gymnasium)

__all__ = [
    "River",
    "RiverEnv",
    "World",
    "__version__",
    "builtin_scenarios",
    "load_scenario",
    "make_world",
    "planner_methods",
]
