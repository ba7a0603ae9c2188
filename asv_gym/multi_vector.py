"""N multi-agent worlds as one flat batch of agent slots, stepped in one Rust call.

Slot ``w·K + j`` (``K`` = :attr:`MultiVectorEnv.agent_slots`, the most agents an episode can
hold) is agent ``j`` of world ``w``, as :class:`asv_gym.multi.MultiRiverEnv` numbers them. A slot
whose agent's part has ended, or that holds no agent, reads a zero observation and reward until
its world's episode ends and the world resets at once (Gymnasium's same-step autoreset; the
zeros are SuperSuit's "black death" padding); ``alive`` says which slots hold a running agent.
World ``w`` computes exactly what it computes alone, whatever the thread count (tested).
:class:`asv_gym.sb3.MultiAgentVecEnv` is this batch as a stable-baselines3 ``VecEnv``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from asv_gym import _core
from asv_gym.env import _action_values, _check_seed, _task_arguments

#: Chance that a target ship drawn (on a lane or a ferry) is an agent, in the random family, unless
#: ``agents`` is given.
DEFAULT_AGENT_SHARE = 1.0


class MultiVectorEnv:
    """``num_worlds`` multi-agent worlds; ``scenario`` and ``**settings`` as for
    :class:`asv_gym.multi.MultiRiverEnv`; world ``w`` is constructed with seed ``seed + w``."""

    def __init__(
        self,
        num_worlds: int = 8,
        scenario: str | os.PathLike[str] | Mapping[str, Any] = "random",
        *,
        seed: int = 0,
        **settings: Any,
    ) -> None:
        if isinstance(scenario, str) and scenario == "random":
            settings.setdefault("agents", DEFAULT_AGENT_SHARE)
        config, source, random_params = _task_arguments(scenario, settings)
        self.batch = _core.MultiBatch(config, source, num_worlds, random=random_params, seed=seed)
        self.num_worlds = num_worlds
        self.agent_slots: int = self.batch.agent_slots
        self.num_slots = num_worlds * self.agent_slots
        n, d = self.num_slots, self.batch.observation_size
        self.observation_size = d
        self.obs = np.zeros((n, d), np.float32)
        self.final_obs = np.zeros((n, d), np.float32)
        self.rewards = np.zeros(n)
        self.terminated = np.zeros(n, bool)
        self.truncated = np.zeros(n, bool)
        self.alive = np.zeros(n, bool)
        self.terms = np.zeros((n, len(_core.REWARD_TERMS)))

    def reset(self, seeds: Sequence[int | None] | None = None) -> np.ndarray:
        """Resets every world (world ``w`` reseeded with ``seeds[w]`` where given); returns
        every slot's observation (a copy)."""
        listed = list(seeds) if seeds is not None else [None] * self.num_worlds
        if len(listed) != self.num_worlds:
            raise ValueError(
                f"invalid `seeds`: {len(listed)} given, expected one per world ({self.num_worlds})"
            )
        checked = [None if s is None else _check_seed(s, f"seeds[{w}]") for w, s in enumerate(listed)]
        self.batch.reset(checked, self.obs, self.alive)
        return self.obs.copy()

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """One control period, slot ``i`` under ``actions[i]`` (shape ``(num_slots, 1)`` or
        ``(num_slots,)``, in [-1, 1]; ignored where no agent runs): ``(obs, rewards, terminated,
        truncated)``, copies; ``alive``, ``final_obs`` and ``terms`` are left in attributes. The
        actions of slots not ``alive`` before the step are not read (a NaN there is fine)."""
        arr = np.asarray(actions)
        if arr.shape in ((self.num_slots, 1), (self.num_slots,)) and np.issubdtype(arr.dtype, np.floating):
            # The slots without an agent a policy steers are not read: whatever they hold.
            arr = np.where(self.alive, arr.reshape(self.num_slots), 0.0).astype(arr.dtype)
        values = _action_values(arr, None, self.num_slots)
        self.batch.step(
            values,
            self.obs,
            self.rewards,
            self.terminated,
            self.truncated,
            self.alive,
            self.final_obs,
            self.terms,
        )
        return self.obs.copy(), self.rewards.copy(), self.terminated.copy(), self.truncated.copy()

    def final_metrics(self, i: int) -> dict[str, Any] | None:
        """The metrics of the part that ended in slot ``i`` on the last step, or ``None``."""
        return self.batch.final_metrics(i)

    def expert_actions(self, name: str = "colreg-apf") -> np.ndarray:
        """Every slot's planner action from its agent's side (one Rust call), shape
        ``(num_slots, 1)``; 0 where no agent runs."""
        out = np.zeros(self.num_slots)
        self.batch.expert_actions(name, out)
        return out.astype(np.float32).reshape(-1, 1)
