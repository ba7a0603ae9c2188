"""asv-gym: a fast Rust simulator of an autonomous surface vessel on a river.

The simulation core lives in Rust (``asv_gym._core``); this package is the Python face of it:

- :class:`River` — river geometry, the arc-length frame and the current;
- :class:`World` — one episode of a scenario, stepped one control period at a time;
- :func:`load_scenario` — a scenario from a built-in name, a TOML file or a dict;
- :mod:`asv_gym.paper` — the source paper's reproduction (``asv-gym paper``).
"""

from asv_gym._core import River, World, __version__, builtin_scenarios, planner_methods
from asv_gym.scenario import load_scenario, make_world

__all__ = [
    "River",
    "World",
    "__version__",
    "builtin_scenarios",
    "load_scenario",
    "make_world",
    "planner_methods",
]
