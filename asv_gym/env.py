"""The Gymnasium environment ``asv_gym/River-v0``: steer an ASV down a river.

The simulation, observation, reward and endings are computed in Rust (``asv_gym._core.Task``);
this class checks the actions, converts types and draws frames. Its docstring's observation and
reward tables are written from the core's schema (``_core.schema()``) when the module loads.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping
from typing import Any, NoReturn, SupportsFloat, TypeVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from asv_gym import _core
from asv_gym.scenario import load_scenario

# Every name and default below is read from the Rust core, which owns them.

#: Planners available as experts.
EXPERTS: tuple[str, ...] = tuple(_core.planner_methods())
#: Names of the reward terms, in the order of the vector env's per-term buffer.
REWARD_TERMS: tuple[str, ...] = tuple(_core.REWARD_TERMS)

_DEFAULTS: dict[str, Any] = _core.task_defaults()
#: Settings of the task, with their defaults: every one is a keyword argument of
#: :class:`RiverEnv` and :class:`asv_gym.vector.RiverVectorEnv`.
TASK_DEFAULTS: dict[str, Any] = {k: v for k, v in _DEFAULTS.items() if k != "reward"}
#: Reward weights, keyword arguments named ``<term>_weight``.
REWARD_DEFAULTS: dict[str, float] = dict(_DEFAULTS["reward"])
#: Most turn levels of a discrete action space.
MAX_DISCRETE_ACTIONS = 1001
#: Turn levels of ``asv_gym/RiverDiscrete-v0`` unless ``discrete_actions`` says otherwise.
DISCRETE_LEVELS = 5


def action_levels(discrete_actions: Any) -> np.ndarray | None:
    """The turn levels of ``discrete_actions`` evenly spread over [-1, 1], or ``None`` for the
    continuous action; raises ``ValueError`` naming the argument."""
    if discrete_actions is None:
        return None
    if (
        isinstance(discrete_actions, bool)
        or not isinstance(discrete_actions, int | np.integer)
        or not 2 <= discrete_actions <= MAX_DISCRETE_ACTIONS
    ):
        raise ValueError(
            f"invalid `discrete_actions` = {discrete_actions!r}: "
            f"expected an integer from 2 to {MAX_DISCRETE_ACTIONS}"
        )
    return np.linspace(-1.0, 1.0, int(discrete_actions))


def _action_values(actions: Any, levels: np.ndarray | None, num_envs: int | None) -> np.ndarray:
    """Checks actions and returns them as float64 values in [-1, 1], one per environment.

    ``num_envs=None`` is the single env (shape ``(1,)``, or a scalar index for discrete actions);
    otherwise shape ``(n, 1)`` or ``(n,)``. Continuous actions are clipped to [-1, 1] and then
    rounded to float32, the action space's dtype, so a single env and a vector env given the same
    actions compute the same trajectory. NaN or infinite actions raise ``ValueError``, a wrong
    shape ``ValueError``, a non-numeric dtype ``TypeError``.
    """
    arr = np.asarray(actions)
    n = 1 if num_envs is None else num_envs
    if levels is not None:
        shapes: tuple[tuple[int, ...], ...] = ((), (1,)) if num_envs is None else ((n,), (n, 1))
        if arr.shape not in shapes or not np.issubdtype(arr.dtype, np.integer):
            what = "an integer" if num_envs is None else f"{n} integers"
            raise ValueError(f"invalid action {actions!r}: expected {what} in [0, {len(levels) - 1}]")
        idx = arr.reshape(n)
        if (idx < 0).any() or (idx >= len(levels)).any():
            what = "an integer" if num_envs is None else "integers"
            raise ValueError(f"invalid action {idx}: expected {what} in [0, {len(levels) - 1}]")
        return np.asarray(levels[idx], dtype=np.float64)
    want = "(1,)" if num_envs is None else f"({n}, 1)"
    if arr.dtype == np.bool_ or not (
        np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
    ):
        raise TypeError(f"invalid action dtype {arr.dtype}: expected real numbers of shape {want}")
    if arr.shape not in (((1,),) if num_envs is None else ((n, 1), (n,))):
        raise ValueError(f"invalid action shape {arr.shape}: expected {want}")
    values = arr.reshape(n).astype(np.float64)
    if not np.isfinite(values).all():
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        where = "action" if num_envs is None else f"actions[{bad}]"
        raise ValueError(f"invalid {where} = {values[bad]}: must be a finite number in [-1, 1]")
    return np.clip(values, -1.0, 1.0).astype(np.float32).astype(np.float64)


def _check_seed(seed: Any, field: str = "seed") -> int:
    """``seed`` as an int in [0, 2**64), or ``ValueError``/``TypeError`` naming ``field``."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise TypeError(f"invalid `{field}` = {seed!r}: expected a non-negative integer or None")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"invalid `{field}` = {seed}: expected an integer in [0, 2**64)")
    return int(seed)


def _check_render_settings(
    render_mode: Any, render_size: Any, render_view_m: Any, modes: list[str]
) -> tuple[int, int]:
    """Checks the render arguments of an environment drawing in ``modes``; returns
    ``(width, height)``."""
    if render_mode is not None and (not isinstance(render_mode, str) or render_mode not in modes):
        raise ValueError(f"invalid `render_mode` = {render_mode!r}: expected None or one of {modes}")
    if isinstance(render_size, str | bytes) or not hasattr(render_size, "__len__") or len(render_size) != 2:
        raise TypeError(f"invalid `render_size` = {render_size!r}: expected (width, height) in pixels")
    width, height = render_size
    _core.check_render(width, height, render_view_m)
    return int(width), int(height)


def _task_arguments(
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
    """An autonomous surface vessel (ASV) on a river among static obstacles and target ships.

        ## Description

        Each control period (1 s, two 0.5 s physics steps) the policy turns the ASV's commanded
        heading; the simulation, the observation, the reward, the COLREGs rule verdicts and the
        endings are computed in the Rust core (``asv_gym._core.Task``), which this class wraps.

        ## Action Space

        ``Box(-1, 1, (1,), float32)``: the commanded heading is ψ + a · ``max_turn_deg`` (10° by
        default). Out-of-range actions are clipped; NaN or infinite actions raise ``ValueError``; a
        wrong shape raises ``ValueError`` and a non-numeric dtype ``TypeError``. With
        ``discrete_actions=n``, ``Discrete(n)`` turn levels spread evenly over [-1, 1].

        ## Observation Space

        One float32 vector, every slot clipped to ±%(bound)s (:meth:`observation_names` names them):

    %(observation)s

        ## Rewards

        Per step, the sum of these terms (each weighted by its keyword; ``info["reward_terms"]``
        gives them one by one):

    %(rewards)s

        ## Starting State

        ``scenario="random"`` draws each episode from a seeded family: a river from a pool of the
        training split, obstacles and target ships placed so that every placement builds; a fixed
        scenario starts the same way every time. ``reset(seed=...)`` reseeds.

        ## Episode End

        Collision, grounding and the end of the reach terminate; ``max_steps`` (the registration
        adds no ``TimeLimit``) and a scenario's own end truncate. The final ``info["episode_metrics"]``
        holds %(metrics)s; ``end_reason`` is one of %(end_reasons)s.

        ## Arguments

        - ``scenario``: ``"random"`` (a seeded procedural family), a built-in scenario name
          (``"paper-overtaking"``, ``"paper-head-on"``, ``"paper-free"``), the path of a TOML
          scenario file, or a scenario dict.
        - ``render_mode``: ``None``, ``"rgb_array"`` or ``"human"``; ``render_size``: ``(width,
          height)`` of frames, pixels; ``render_view_m``: metres across.
        - ``discrete_actions``: ``None`` for the continuous action, or a number of turn levels.
        - ``**settings``: the task's settings (:data:`TASK_DEFAULTS`), the reward weights
          (:data:`REWARD_DEFAULTS`, as ``progress_weight=``, ...), and with ``scenario="random"``
          the random family's parameters (``static_obstacles=[0, 3]``, ``targets=[0, 2]``,
          ``river={...}``, ...). Unknown names raise ``ValueError`` naming them.

        ``copy.copy`` and ``copy.deepcopy`` of a ``RiverEnv`` give independent environments; an
        environment from ``gymnasium.make`` sits inside Gymnasium's wrappers, which ``copy.copy``
        copies shallowly (the copy steps the same ``RiverEnv``), so copy those with
        ``copy.deepcopy``. Pickling raises ``TypeError`` (make the environment in each process
        instead).

        ## Vector Environment

        ``gymnasium.make_vec("asv_gym/River-v0", num_envs=N)`` gives
        :class:`asv_gym.vector.RiverVectorEnv`, every environment stepped in one Rust call, equal to a
        ``SyncVectorEnv`` of this class bit for bit; :class:`asv_gym.sb3.RiverVecEnv` is the same batch
        for stable-baselines3.

        ## Version History

        - v0: the current version (rule verdicts version %(verdicts)s).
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
        self.render_size = _check_render_settings(
            render_mode, render_size, render_view_m, self.metadata["render_modes"]
        )
        self._levels = action_levels(discrete_actions)
        config, source, random_params = _task_arguments(scenario, settings)
        self._task = _core.Task(config, source, random=random_params, seed=0)
        self._seeded = False
        self.scenario = scenario if isinstance(scenario, str) else "custom"
        self.render_mode = render_mode
        self.render_view_m = float(render_view_m)
        self.metadata = {**self.metadata, "render_fps": 1.0 / self._task.control_dt}
        self.observation_space = observation_space(self._task.observation_size)
        self.action_space = action_space(self._levels)
        self._figure: Any = None

    # -- the Gymnasium API -------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=None if seed is None else _check_seed(seed))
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
            info["is_success"] = metrics["is_success"]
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
        return float(_action_values(action, self._levels, None)[0])

    # -- copies ------------------------------------------------------------------------------------

    def __deepcopy__(self, memo: dict[int, Any]) -> RiverEnv:
        """An independent environment in the same state: stepping the copy leaves this one as it
        is (the Rust task is cloned, not shared)."""
        return _independent_copy(self, memo)

    def __copy__(self) -> RiverEnv:
        """As :meth:`__deepcopy__`: a shallow copy sharing the Rust task would step both."""
        return _independent_copy(self, {})

    def __reduce__(self) -> NoReturn:
        _refuse_pickle(type(self).__name__)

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


_T = TypeVar("_T")


def _independent_copy(env: _T, memo: dict[int, Any]) -> _T:
    """A deep copy of ``env`` whose Rust object (``_task`` or ``_batch``) is cloned with its
    ``copy()`` method rather than shared; a matplotlib window is not copied."""
    new = object.__new__(type(env))
    memo[id(env)] = new
    for key, value in env.__dict__.items():
        if key in ("_task", "_batch"):
            new.__dict__[key] = value.copy()
        elif key == "_figure":
            new.__dict__[key] = None
        else:
            new.__dict__[key] = copy.deepcopy(value, memo)
    return new


def _refuse_pickle(name: str) -> NoReturn:
    raise TypeError(
        f"{name} cannot be pickled: build it in each process instead, e.g. with "
        "gymnasium.make('asv_gym/River-v0') or a factory function, as SB3's SubprocVecEnv does"
    )


def observation_space(size: int) -> spaces.Box:
    """The observation space of an observation vector of ``size`` slots."""
    return spaces.Box(-_core.OBS_BOUND, _core.OBS_BOUND, (size,), np.float32)


def action_space(levels: np.ndarray | None) -> spaces.Space[Any]:
    """The continuous heading command, or a ``Discrete`` choice among ``levels``."""
    if levels is None:
        return spaces.Box(-1.0, 1.0, (1,), np.float32)
    return spaces.Discrete(len(levels))


def make_discrete(**kwargs: Any) -> RiverEnv:
    """The discrete-action variant: :data:`DISCRETE_LEVELS` turn levels unless
    ``discrete_actions`` says otherwise."""
    kwargs.setdefault("discrete_actions", DISCRETE_LEVELS)
    return RiverEnv(**kwargs)


def _document(cls: type[RiverEnv]) -> None:
    """Fills the class docstring's tables and lists from the core's schema (one fact, one place)."""
    from asv_gym import schema

    s = _core.schema()

    def indented(text: str) -> str:
        return "\n".join("    " + line for line in text.splitlines())

    cls.__doc__ = (cls.__doc__ or "") % {
        "bound": f"{s['observation']['bound']:g}",
        "observation": indented(schema.observation_table(s)),
        "rewards": indented(schema.reward_table(s)),
        "metrics": ", ".join(f"``{k}``" for k in s["episode_metrics"]),
        "end_reasons": ", ".join(f"``{r}``" for r in s["end_reasons"]),
        "verdicts": _core.VERDICTS_VERSION,
    }


_document(RiverEnv)
