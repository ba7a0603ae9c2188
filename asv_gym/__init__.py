"""asv-gym: a fast Rust simulator of an autonomous surface vessel on a river.

The simulation core lives in Rust (``asv_gym._core``); this package is the Python face of it:

- :class:`River` — river geometry, the arc-length frame and the current;
- :class:`World` — one episode of a scenario, stepped one control period at a time;
- :func:`load_scenario` — a scenario from a built-in name, a TOML file or a dict;
- :class:`RiverEnv` — the Gymnasium environment, registered as ``asv_gym/River-v0`` (continuous
  heading command) and ``asv_gym/RiverDiscrete-v0`` (five turn levels);
- :mod:`asv_gym.paper` — the source paper's reproduction (``asv-gym paper``).
"""

from gymnasium.envs.registration import register

from asv_gym._core import River, World, __version__, builtin_scenarios, planner_methods
from asv_gym.env import RiverEnv
from asv_gym.scenario import load_scenario, make_world

#: Control steps before a registered environment is truncated (the env's own ``max_steps``).
MAX_EPISODE_STEPS = 1000

register(
    id="asv_gym/River-v0",
    entry_point="asv_gym.env:RiverEnv",
    vector_entry_point="asv_gym.vector:RiverVectorEnv",
    max_episode_steps=MAX_EPISODE_STEPS,
)
register(
    id="asv_gym/RiverDiscrete-v0",
    entry_point="asv_gym.env:make_discrete",
    vector_entry_point="asv_gym.vector:make_discrete_vector",
    max_episode_steps=MAX_EPISODE_STEPS,
)

__all__ = [
    "MAX_EPISODE_STEPS",
    "River",
    "RiverEnv",
    "World",
    "__version__",
    "builtin_scenarios",
    "load_scenario",
    "make_world",
    "planner_methods",
]
