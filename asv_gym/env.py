"""The Gymnasium environment ``asv_gym/River-v0``: steer an ASV down a river.

The simulation, observation, reward and endings are computed in Rust (``asv_gym._core.Task``);
this class checks the actions, converts types and draws frames. The observation layout and the
reward terms are documented in the README and returned by :meth:`RiverEnv.observation_names`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from asv_gym import _core
from asv_gym.scenario import load_scenario

#: Planners available as experts.
EXPERTS = ("colreg-apf", "gecui-apf", "khatib-apf", "balance")


#: Settings of the task, with their defaults: every one is a keyword argument of
#: :class:`RiverEnv` and :class:`asv_gym.vector.RiverVectorEnv`.
TASK_DEFAULTS: dict[str, Any] = {
    "max_turn_deg": 10.0,
    "rays": 9,
    "ray_fov_deg": 180.0,
    "ray_range": 100.0,
    "nearest": 4,
    "sensor_range": 150.0,
    "max_steps": 1000,
}
#: Reward weights, keyword arguments named ``<term>_weight``.
REWARD_DEFAULTS: dict[str, float] = {
    "progress": 1.0,
    "centre": 0.1,
    "smooth": 0.1,
    "collision": 100.0,
    "near_miss": 1.0,
    "colreg": 20.0,
}


def task_arguments(
    scenario: str | os.PathLike[str] | Mapping[str, Any], settings: Mapping[str, Any]
) -> tuple[dict[str, Any], str | dict[str, Any], dict[str, Any] | None]:
    """Splits keyword arguments into the task's settings, its scenario source and the random
    family's parameters (everything else, allowed only with ``scenario="random"``)."""
    rest = dict(settings)
    config: dict[str, Any] = {k: rest.pop(k, v) for k, v in TASK_DEFAULTS.items()}
    config["reward"] = {k: rest.pop(f"{k}_weight", v) for k, v in REWARD_DEFAULTS.items()}
    if isinstance(scenario, str) and scenario == "random":
        return config, "random", rest or None
    if rest:
        raise ValueError(f"unknown keyword arguments for scenario {scenario!r}: {', '.join(sorted(rest))}")
    return config, load_scenario(scenario), None


class RiverEnv(gym.Env[np.ndarray, Any]):
    """An ASV on a river among static obstacles and target ships.

    Args:
        scenario: ``"random"`` (a seeded procedural family), a built-in scenario name
            (``"paper-overtaking"``, ``"paper-head-on"``, ``"paper-free"``), the path of a TOML
            scenario file, or a scenario dict.
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        discrete_actions: ``None`` for the continuous ``Box(-1, 1, (1,))`` action, or a number of
            turn levels spread evenly over [-1, 1] for a ``Discrete`` action.
        render_size: ``(width, height)`` of frames, pixels; ``render_view_m``: metres across.
        **settings: the task's settings (:data:`TASK_DEFAULTS`: ``max_turn_deg`` — heading change
            of an action of ±1, degrees; ``rays``, ``ray_fov_deg``, ``ray_range`` — the
            rangefinder fan; ``nearest``, ``sensor_range`` — the observed obstacles;
            ``max_steps`` — control steps before truncation), the reward weights
            (:data:`REWARD_DEFAULTS`, as ``progress_weight=``, ``centre_weight=``, ...), and with
            ``scenario="random"`` the random family's parameters (``static_obstacles=[0, 3]``,
            ``targets=[0, 2]``, ``max_current=0.5``, ``starboard_clearance=25.0``,
            ``river={...}``, ...). Unknown names raise ``ValueError`` naming them.

    Out-of-range continuous actions are clipped to [-1, 1]; NaN or infinite actions raise
    ``ValueError``; a wrong shape raises ``ValueError`` and a non-numeric dtype ``TypeError``,
    each saying what was expected.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 1}  # noqa: RUF012

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Mapping[str, Any] = "random",
        *,
        render_mode: str | None = None,
        discrete_actions: int | None = None,
        render_size: tuple[int, int] = (640, 480),
        render_view_m: float = 200.0,
        **settings: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"invalid `render_mode` = {render_mode!r}: expected one of {self.metadata['render_modes']}"
            )
        config, source, random_params = task_arguments(scenario, settings)
        self._task = _core.Task(config, source, random=random_params, seed=0)
        self._seeded = False
        self.scenario = scenario if isinstance(scenario, str) else "custom"
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.render_view_m = float(render_view_m)
        self.metadata = {**self.metadata, "render_fps": 1.0 / self._task.control_dt}
        size = self._task.observation_size
        self.observation_space = spaces.Box(-_core.OBS_BOUND, _core.OBS_BOUND, (size,), np.float32)
        self._levels: np.ndarray | None = None
        if discrete_actions is None:
            self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        else:
            if (
                isinstance(discrete_actions, bool)
                or not isinstance(discrete_actions, int)
                or discrete_actions < 2
            ):
                raise ValueError(
                    f"invalid `discrete_actions` = {discrete_actions!r}: expected an integer of at least 2"
                )
            self._levels = np.linspace(-1.0, 1.0, discrete_actions)
            self.action_space = spaces.Discrete(discrete_actions)
        self._figure: Any = None

    # -- the Gymnasium API -------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if options:
            raise ValueError(f"invalid `options`: RiverEnv takes none, got {sorted(options)}")
        # Without a seed the next episode continues the task's own generator (seeded by the last
        # seed given), so a seeded run stays reproducible across resets and equals the vector
        # env's. An environment never seeded takes its first seed from Gymnasium's np_random.
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        obs = self._task.reset(seed)
        if self.render_mode == "human":
            self.render()
        return obs, {}

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        value = self._action_value(action)
        obs, reward, terminated, truncated, terms = self._task.step(value)
        info: dict[str, Any] = {"reward_terms": terms}
        if terminated or truncated:
            metrics = self._task.metrics()
            info["episode_metrics"] = metrics
            info["is_success"] = metrics["end_reason"] == "end-of-reach"
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("RiverEnv.render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        frame: np.ndarray = self._task.render(*self.render_size, self.render_view_m)
        if self.render_mode == "rgb_array":
            return frame
        self._show(frame)
        return None

    def close(self) -> None:
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure[0])
            self._figure = None

    # -- extras ------------------------------------------------------------------------------------

    def observation_names(self) -> list[str]:
        """The name of every observation slot, in order."""
        names: list[str] = self._task.observation_names()
        return names

    def expert_action(self, name: str = "colreg-apf") -> Any:
        """The action planner ``name`` (one of :data:`EXPERTS`) would take now, in this env's
        action space."""
        value = self._task.expert_action(name)
        if self._levels is None:
            return np.array([value], dtype=np.float32)
        return int(np.argmin(np.abs(self._levels - value)))

    def episode_metrics(self) -> dict[str, Any]:
        """Metrics of the episode so far (complete once it has ended)."""
        metrics: dict[str, Any] = self._task.metrics()
        return metrics

    @property
    def river(self) -> _core.River:
        """The river of the current episode."""
        river: _core.River = self._task.river
        return river

    @property
    def obstacles(self) -> np.ndarray:
        """Static obstacles of the current episode, ``[x, y, radius]`` rows."""
        obstacles: np.ndarray = self._task.obstacles
        return obstacles

    @property
    def asv_state(self) -> np.ndarray:
        """``[x, y, psi, u, v, r]`` of the ASV."""
        state: np.ndarray = self._task.asv_state
        return state

    # -- helpers -----------------------------------------------------------------------------------

    def _action_value(self, action: Any) -> float:
        if self._levels is not None:
            arr = np.asarray(action)
            if arr.shape not in ((), (1,)) or not np.issubdtype(arr.dtype, np.integer):
                raise ValueError(
                    f"invalid action {action!r}: expected an integer in [0, {len(self._levels) - 1}]"
                )
            index = int(arr.reshape(()))
            if not 0 <= index < len(self._levels):
                raise ValueError(
                    f"invalid action {index}: expected an integer in [0, {len(self._levels) - 1}]"
                )
            return float(self._levels[index])
        arr = np.asarray(action)
        if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
            raise TypeError(f"invalid action dtype {arr.dtype}: expected a real number array of shape (1,)")
        if arr.shape != (1,):
            raise ValueError(f"invalid action shape {arr.shape}: expected (1,)")
        value = float(arr[0])
        if not np.isfinite(value):
            raise ValueError(f"invalid action {value}: must be a finite number in [-1, 1]")
        return value

    def _show(self, frame: np.ndarray) -> None:
        import matplotlib.pyplot as plt

        if self._figure is None:
            plt.ion()
            fig, ax = plt.subplots()
            ax.set_axis_off()
            self._figure = (fig, ax.imshow(frame))
        else:
            self._figure[1].set_data(frame)
        self._figure[0].canvas.draw_idle()
        plt.pause(1.0 / (self.metadata["render_fps"] * 20))


def make_discrete(**kwargs: Any) -> RiverEnv:
    """The discrete-action variant: five turn levels unless ``discrete_actions`` says otherwise."""
    kwargs.setdefault("discrete_actions", 5)
    return RiverEnv(**kwargs)
