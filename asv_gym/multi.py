"""Several agents on one river: a PettingZoo ``ParallelEnv`` (the ``multi`` extra).

Each agent is a vessel with the single-agent environment's observation, action and reward from
its own point of view: the ASV (``ship_0``) and every target ship whose conduct is ``"agent"``
(``ship_<i + 1>`` for target ship ``i``), bound downstream or upstream, or a ferry crossing to
its landing (which reads its way along its route: docs/multi-agent.md). Every encounter between
two agents is judged from both sides by the same rule functions, so a head-on pair yields two
Rule 14 verdicts and each side's ``fault`` in its ``episode_metrics``. An agent's part ends as the
single-agent episode does (collision, grounding, either end of the reach and a ferry's landing
terminate; the time and step limits truncate); it then leaves ``agents`` and stays in the river
as a stopped hull (or, past an end of the reach, is gone), while the others go on. The
simulation is the Rust core's (``asv_gym._core.MultiTask``); this class checks the actions and
converts types.

With ``scenario="random"`` every target ship drawn, on a lane or a ferry, is an agent unless
``agents`` (the chance that it is) says otherwise. A vessel
named in ``planners`` is steered by that built-in planner from its own side and is not a
PettingZoo agent, though it is still judged as one (``planner_metrics``); so is a target ship the
scenario makes an agent with a planner as its ``avoidance`` (``conduct = "agent"``, ``avoidance =
"vo"``), which the core steers.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from asv_gym import _core
from asv_gym.env import EXPERTS, _action_values, _check_render_settings, _check_seed, _task_arguments
from asv_gym.multi_vector import DEFAULT_AGENT_SHARE


def agent_name(vessel: int) -> str:
    """The agent name of vessel ``vessel`` (0 the ASV, ``i + 1`` target ship ``i``)."""
    return f"ship_{vessel}"


class MultiRiverEnv(ParallelEnv):  # type: ignore[misc]  # PettingZoo ships no types
    """Every agent vessel a policy: the ASV and the target ships whose conduct is ``"agent"``.

    Arguments are those of :class:`asv_gym.env.RiverEnv` (``scenario``, the task settings, the
    random family's parameters, ``render_mode``, ``render_size``, ``render_view_m``), and
    ``planners``: agent names mapped to a planner of :data:`asv_gym.env.EXPERTS` that steers
    that vessel instead of a policy.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012
        "name": "asv_gym_multi_river_v0",
        "render_modes": ["rgb_array"],
        "render_fps": 1,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Mapping[str, Any] = "random",
        *,
        planners: Mapping[str, str] | None = None,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (640, 480),
        render_view_m: float = 200.0,
        **settings: Any,
    ) -> None:
        self.render_size = _check_render_settings(
            render_mode, render_size, render_view_m, self.metadata["render_modes"]
        )
        if isinstance(scenario, str) and scenario == "random":
            settings.setdefault("agents", DEFAULT_AGENT_SHARE)
        config, source, random_params = _task_arguments(scenario, settings)
        self._task = _core.MultiTask(config, source, random=random_params, seed=0)
        self.possible_agents = [agent_name(k) for k in range(self._task.max_agents)]
        self._planners = dict(planners or {})
        for name, method in self._planners.items():
            if name not in self.possible_agents:
                raise ValueError(f"invalid `planners` key {name!r}: expected one of {self.possible_agents}")
            if method not in EXPERTS:
                raise ValueError(
                    f"invalid `planners[{name!r}]` = {method!r}: expected one of {list(EXPERTS)}"
                )
        self.render_mode = render_mode
        self.render_view_m = float(render_view_m)
        self.metadata = {**self.metadata, "render_fps": 1.0 / self._task.control_dt}
        self._obs_size = self._task.observation_size
        self._seeded = False
        self._rng = np.random.default_rng()
        self._names: list[str] = []
        self._steered_by: dict[str, str] = {}
        self.agents: list[str] = []

    @functools.cache  # noqa: B019 - one space per agent, the same object each call
    def observation_space(self, agent: str) -> spaces.Box:
        bound = np.float32(_core.OBS_BOUND)
        return spaces.Box(-bound, bound, shape=(self._obs_size,), dtype=np.float32)

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    # -- the PettingZoo API ------------------------------------------------------------------------

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        # ``options`` is accepted and unused: PettingZoo's API test passes some to every env.
        # As RiverEnv: without a seed the next episode continues the task's own generator; an
        # environment never seeded draws its first seed.
        if seed is None and not self._seeded:
            seed = int(self._rng.integers(0, 2**63))
        elif seed is not None:
            seed = _check_seed(seed)
        self._seeded = True
        self._task.reset(seed)
        self._names = [agent_name(k) for k in self._task.agents]
        # This episode's vessels that no policy steers: those the scenario pilots (the core
        # steers them) and those `planners` names.
        self._steered_by = {n: p for n, p in zip(self._names, self._task.pilots, strict=True) if p}
        self._steered_by.update({n: p for n, p in self._planners.items() if n not in self._steered_by})
        self.agents = [n for n in self._names if n not in self._steered_by]
        obs = self._observations()
        return {a: obs[a] for a in self.agents}, {a: {} for a in self.agents}

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        if not self.agents:
            raise ValueError("step() after every agent's part ended: call reset() first")
        unknown = sorted(set(actions) - set(self.agents))
        if unknown:
            raise ValueError(f"invalid actions for {unknown}: the agents running are {self.agents}")
        values = self._planner_actions()
        for i, name in enumerate(self._names):
            if name in self.agents:
                if name not in actions:
                    raise ValueError(f"missing action for agent {name!r}: every running agent needs one")
                try:
                    values[i] = _action_values(actions[name], None, None)[0]
                except (ValueError, TypeError) as e:
                    raise type(e)(f"agent {name!r}: {e}") from None
        rewards, terminated, truncated, terms = self._task.step(values)
        obs = self._observations()
        out: tuple[dict[str, Any], ...] = ({}, {}, {}, {}, {})
        for i, name in enumerate(self._names):
            if name not in self.agents:
                continue
            info: dict[str, Any] = {"reward_terms": terms[i]}
            if terminated[i] or truncated[i]:
                metrics = self._task.metrics(i)
                info["episode_metrics"] = metrics
                info["is_success"] = metrics["is_success"]
            values_i = (obs[name], float(rewards[i]), terminated[i], truncated[i], info)
            for d, v in zip(out, values_i, strict=True):
                d[name] = v
        self.agents = [a for a in self.agents if not (out[2][a] or out[3][a])]
        if not self.agents:
            # The policies' parts are over: the planners' vessels sail on to their own ends, so
            # that planner_metrics() is final.
            while not all(self._task.agents_done):
                self._task.step(self._planner_actions())
        return out  # type: ignore[return-value]

    def _planner_actions(self) -> np.ndarray:
        """The action of each vessel ``planners`` steers now (0 for the others, and for those whose
        part ended)."""
        values = np.zeros(len(self._names))
        done = self._task.agents_done
        for i, (name, pilot) in enumerate(zip(self._names, self._task.pilots, strict=True)):
            # The scenario's pilots are steered by the core, whatever is given.
            if name in self._planners and pilot is None and not done[i]:
                values[i] = self._task.expert_action(i, self._planners[name])
        return values

    def render(self) -> np.ndarray | None:
        """A frame centred on the ASV (``ship_0``): every vessel, coloured by its duty towards it."""
        if self.render_mode is None:
            return None
        frame: np.ndarray = self._task.render(0, *self.render_size, self.render_view_m)
        return frame

    def close(self) -> None:
        pass

    # -- extras ------------------------------------------------------------------------------------

    def render_agent(self, agent: str) -> np.ndarray:
        """A frame centred on ``agent`` (any of this episode's agents, planners' vessels
        included), labelled with its encounters."""
        frame: np.ndarray = self._task.render(self._index(agent), *self.render_size, self.render_view_m)
        return frame

    def expert_action(self, agent: str, name: str = "colreg-apf") -> np.ndarray:
        """The action planner ``name`` would take now for ``agent``, from its own side."""
        return np.array([self._task.expert_action(self._index(agent), name)], dtype=np.float32)

    def metrics(self, agent: str) -> dict[str, Any]:
        """``agent``'s episode metrics so far: its encounters from its side, their verdicts and
        the fault of a collision as it sees it."""
        metrics: dict[str, Any] = self._task.metrics(self._index(agent))
        return metrics

    def planner_metrics(self) -> dict[str, dict[str, Any]]:
        """The metrics of every vessel a planner steers, by agent name: final once ``agents`` is
        empty (the planners' vessels sail on to their own ends after the policies' parts)."""
        return {n: self.metrics(n) for n in self._names if n in self._steered_by}

    def observation_names(self) -> list[str]:
        """The name of every observation slot, in order (the single-agent environment's)."""
        names: list[str] = self._task.observation_names()
        return names

    @property
    def vessel_states(self) -> np.ndarray:
        """Every vessel's ``[x, y, psi, u, v, r]``, the ASV first, then the target ships."""
        states: np.ndarray = self._task.vessel_states
        return states

    def _index(self, agent: str) -> int:
        if agent not in self._names:
            raise ValueError(f"invalid agent {agent!r}: this episode's agents are {self._names}")
        return self._names.index(agent)

    def _observations(self) -> dict[str, np.ndarray]:
        rows = self._task.observe()
        return {name: rows[i] for i, name in enumerate(self._names)}


def parallel_env(**kwargs: Any) -> MultiRiverEnv:
    """A :class:`MultiRiverEnv` (PettingZoo's naming)."""
    return MultiRiverEnv(**kwargs)
