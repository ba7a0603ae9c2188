"""stable-baselines3 on the environment: its checker, and a short PPO run."""

from __future__ import annotations

import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from asv_gym import RiverEnv

sb3 = pytest.importorskip("stable_baselines3")


@pytest.mark.parametrize("kwargs", [{}, {"discrete_actions": 5}])
def test_sb3_checker_passes_without_warnings(kwargs: dict[str, Any]) -> None:
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(RiverEnv(**kwargs))


class EpisodeReturns(gym.Wrapper[np.ndarray, Any, np.ndarray, Any]):
    """Keeps the environment's own episode returns, to compare with SB3's Monitor."""

    def __init__(self, env: gym.Env[np.ndarray, Any]) -> None:
        super().__init__(env)
        self.returns: list[float] = []

    def step(self, action: Any) -> tuple[np.ndarray, Any, bool, bool, dict[str, Any]]:
        obs, reward, term, trunc, info = self.env.step(action)
        if term or trunc:
            self.returns.append(info["episode_metrics"]["return"])
        return obs, reward, term, trunc, info


def test_ppo_learns_for_a_few_thousand_steps() -> None:
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    env = EpisodeReturns(RiverEnv(max_steps=150))
    model = PPO("MlpPolicy", env, n_steps=512, batch_size=128, n_epochs=2, seed=0, device="cpu", verbose=0)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=2048)
    assert model.num_timesteps >= 2048
    assert any(not torch.equal(a, b) for a, b in zip(before, model.policy.parameters(), strict=True))
    # SB3's Monitor saw the same episodes, with the same returns, as the environment reports.
    monitored = [info["r"] for info in model.ep_info_buffer]
    assert monitored and len(env.returns) >= len(monitored)
    np.testing.assert_allclose(monitored, env.returns[: len(monitored)], rtol=1e-5, atol=1e-5)
    action, _ = model.predict(env.reset(seed=1)[0], deterministic=True)
    assert env.action_space.contains(action)
