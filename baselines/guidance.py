"""Guidance for PPO on the blocked shoals: a behaviour-cloning step towards a planner on the
states PPO itself visits there (``train_ppo.py --shoal-guidance``).

Whether a PPO run ever finds the port passage round a blocked shoal (the ``tight`` family's
Rule 2(b) case) is the draw of its seed: of five seeds trained on the same mixture, some pass
every shoal and others almost none (baselines/README.md). A planner that keeps Rule 2(b) there
(``colreg-apf-r2`` by default, which passes every ``tight`` shoal) labels each state of the mixture's
blocked-shoal environments that has an obstacle in sensor range (or nearer: ``reach``); after
each PPO update the policy's mean action takes a few least-squares steps towards those labels.
Elsewhere (the default, denser-traffic and river parts, and the shoal environments' open water,
where the planner keeps to the centreline and Rule 9 asks for the starboard limit) nothing is
imitated.
The labels are the teacher's actions at the learner's own states, as DAgger's are (Ross, Gordon
and Bagnell, "A Reduction of Imitation Learning and Structured Prediction to No-Regret Online
Learning", AISTATS 2011); adding an imitation term to a policy-gradient method on a few
demonstrated states follows Rajeswaran et al., "Learning Complex Dexterous Manipulation with
Deep Reinforcement Learning and Demonstrations", RSS 2018.

Measured in baselines/README.md ("Guidance on the blocked shoals"): every guided seed passes the
shoals, and the imitated response carries over to the ships that fill the same observation
slots, so the guided policies collide and ground more on the generalisation families; the
committed recipe leaves it off.
"""

from __future__ import annotations

from typing import Any, cast

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.vec_env import VecNormalize

from asv_gym.sb3 import MixedVecEnv

#: The planner imitated on the shoals.
TEACHER = "colreg-apf-r2"
#: States per least-squares step.
BATCH = 128


class ShoalGuidance(BaseCallback):
    """Labels the last part of ``mixture`` (the blocked shoals, as ``training_mixture`` orders
    its parts) with ``teacher``'s actions wherever an obstacle slot of the observation is
    present, and after each PPO update fits the policy's mean action to them for ``epochs``
    passes (Adam at ``lr``, its own optimiser, over the policy half of the network only), until
    PPO has taken ``until`` environment steps (None: to the end), after which PPO learns alone
    (the imitation term of Rajeswaran et al. decays to nothing, too).

    With ``reach`` below 1, only an obstacle whose centre lies within that share of the sensor
    range counts. Call it as PPO's callback; ``normalize`` is the ``VecNormalize`` PPO trains
    through, whose normalised observations are what the rollout buffer and so the policy see.
    ``fitted`` counts the labelled states fitted so far and ``losses`` holds each update's mean
    squared error.
    """

    def __init__(
        self,
        mixture: MixedVecEnv,
        normalize: VecNormalize,
        epochs: int,
        lr: float,
        until: int | None = None,
        reach: float = 1.0,
        teacher: str = TEACHER,
    ) -> None:
        super().__init__()
        if epochs < 1:
            raise ValueError(f"ShoalGuidance needs epochs >= 1, got {epochs}")
        if until is not None and until < 0:
            raise ValueError(f"ShoalGuidance needs until >= 0 steps, got {until}")
        if not 0.0 < reach <= 1.0:
            raise ValueError(f"ShoalGuidance needs reach in (0, 1] sensor ranges, got {reach}")
        self.normalize, self.epochs, self.lr = normalize, epochs, lr
        self.until, self.reach, self.teacher = until, reach, teacher
        self.part = part = mixture.parts[-1]
        if not isinstance(part.action_space, gym.spaces.Box):
            raise ValueError(f"ShoalGuidance imitates continuous actions, not {part.action_space}")
        names = part.venv.observation_names()
        slot = [n[: -len("present")] for n in names if n.startswith("obstacle_") and n.endswith("present")]
        self.present = [names.index(f"{k}present") for k in slot]
        self.x = [names.index(f"{k}x") for k in slot]
        self.y = [names.index(f"{k}y") for k in slot]
        self.shoals = slice(mixture.num_envs - part.num_envs, mixture.num_envs)
        self.states: list[np.ndarray] = []
        self.labels: list[np.ndarray] = []
        self.fitted = 0
        self.losses: list[float] = []
        self.optimizer: torch.optim.Adam | None = None

    def _label(self) -> None:
        """Keeps the shoal environments' current states that have an obstacle in range, with the
        teacher's actions for them: the normalised observation PPO acts on, the raw one to gate.
        From step ``until`` on, none."""
        if self.until is not None and self.num_timesteps >= self.until:
            return
        raw = self.normalize.get_original_obs()[self.shoals]
        slots = raw[:, self.present] > 0.5
        if self.reach < 1.0:  # a slot holds what the sensor sees, its centre perhaps further off
            slots &= np.hypot(raw[:, self.x], raw[:, self.y]) < self.reach  # in sensor ranges
        seen = slots.any(axis=1)
        if not seen.any():
            return
        teacher = self.part.expert_actions(self.teacher)
        self.states.append(self.normalize.normalize_obs(raw)[seen])
        self.labels.append(teacher[seen])

    def _on_training_start(self) -> None:
        actor = cast(ActorCriticPolicy, self.model.policy)
        params = [*actor.mlp_extractor.policy_net.parameters(), *actor.action_net.parameters()]
        self.optimizer = torch.optim.Adam(params, lr=self.lr)
        self._label()  # the first states, from the reset

    def _on_rollout_start(self) -> None:
        # The previous rollout's states, after the PPO update that used them; before the first
        # rollout there is none (the reset's states wait for the first rollout's).
        if self.n_calls:
            self._fit()

    def _on_step(self) -> bool:
        self._label()
        return True

    def _on_training_end(self) -> None:
        if self.n_calls:
            self._fit()

    def _fit(self) -> None:
        if not self.states:
            return
        assert self.optimizer is not None
        x = torch.as_tensor(np.concatenate(self.states), dtype=torch.float32)
        y = torch.as_tensor(np.concatenate(self.labels), dtype=torch.float32)
        self.states, self.labels = [], []
        policy = cast(ActorCriticPolicy, self.model.policy)
        policy.set_training_mode(True)
        total, count = 0.0, 0
        for _ in range(self.epochs):
            for idx in torch.randperm(len(x)).split(BATCH):
                dist: Any = policy.get_distribution(x[idx]).distribution
                mean = dist.mean
                loss = torch.nn.functional.mse_loss(mean, y[idx])
                self.optimizer.zero_grad()
                loss.backward()
                self.optimizer.step()
                total, count = total + loss.item() * len(idx), count + len(idx)
        policy.set_training_mode(False)
        self.fitted += len(x)
        self.losses.append(total / count)
        self.logger.record("guidance/loss", self.losses[-1])
        self.logger.record("guidance/states", len(x))
