"""stable-baselines3 on the environment: its checker, and a short PPO run."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from asv_gym import RiverEnv
from asv_gym.vector import RiverVectorEnv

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


def test_ppo_on_the_native_vec_env_under_vecnormalize_and_vecmonitor() -> None:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from asv_gym.sb3 import RiverVecEnv

    torch.set_num_threads(1)
    venv = RiverVecEnv(8, max_steps=120)
    venv.seed(0)
    monitored = VecMonitor(venv)
    env = VecNormalize(monitored)
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=256, n_epochs=1, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=4096)
    assert model.num_timesteps >= 4096
    assert len(model.ep_info_buffer) > 0
    assert env.obs_rms.count > 4096


def test_vecmonitor_statistics_match_the_env_metrics() -> None:
    from stable_baselines3.common.vec_env import VecMonitor

    from asv_gym.sb3 import RiverVecEnv

    env = VecMonitor(RiverVecEnv(4, max_steps=50))
    env.seed(5)
    obs = env.reset()
    assert obs.shape == (4, env.observation_space.shape[0])
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(200):
        obs, rewards, dones, infos = env.step(rng.uniform(-1, 1, (4, 1)).astype(np.float32))
        assert rewards.dtype == np.float32
        for i in np.flatnonzero(dones):
            info = infos[i]
            metrics = info["episode_metrics"]
            assert info["episode"]["l"] == metrics["steps"]
            assert info["episode"]["r"] == pytest.approx(metrics["return"], abs=1e-4)
            assert info["TimeLimit.truncated"] == (
                metrics["end_reason"] not in ("grounding", "collision", "end-of-reach")
            )
            assert info["terminal_observation"].shape == obs[i].shape
            checked += 1
    assert checked >= 8


def test_vec_env_attributes_and_methods() -> None:
    from asv_gym.sb3 import RiverVecEnv

    env = RiverVecEnv(3)
    assert env.get_attr("render_mode") == [None, None, None]
    env.reset()
    actions = env.env_method("expert_action", "colreg-apf")
    assert len(actions) == 3 and all(env.action_space.contains(a) for a in actions)
    assert env.env_is_wrapped(gym.Wrapper) == [False] * 3
    with pytest.raises(AttributeError, match="fly"):
        env.env_method("fly")


MODELS = Path(__file__).resolve().parents[1] / "baselines" / "models"


@pytest.mark.parametrize(
    "name", sorted(str(p.parent.relative_to(MODELS)) for p in MODELS.glob("*/seed_*/model.zip"))
)
def test_committed_models_load_without_unpickling_and_act_as_sb3_loads_them(name: str) -> None:
    """The safe loader supplies every cloudpickled attribute from plain data; the policy it gives
    acts exactly as SB3's own (unpickling) load of the same file."""
    from stable_baselines3 import PPO

    from asv_gym.bench.models import load_model
    from asv_gym.policies import make_policy

    path = str(MODELS / name / "model.zip")
    safe = load_model(path)
    plain = PPO.load(path, device="cpu")
    obs = np.random.default_rng(0).uniform(-2, 2, (64, *safe.observation_space.shape)).astype(np.float32)
    np.testing.assert_array_equal(
        safe.predict(obs, deterministic=True)[0], plain.predict(obs, deterministic=True)[0]
    )
    venv = RiverVectorEnv(4)
    o, _ = venv.reset(seed=0)
    actions = make_policy(f"sb3:{path}").act(o, venv)
    assert actions.shape == (4, 1) and np.isfinite(actions).all()


def test_a_mixed_vec_env_is_its_parts_side_by_side() -> None:
    from asv_gym.sb3 import MixedVecEnv, RiverVecEnv
    from asv_gym.suites import TIGHT

    def parts() -> list[RiverVecEnv]:
        return [RiverVecEnv(3, rays=3), RiverVecEnv(2, rays=3, **TIGHT)]

    mixed, (a, b) = MixedVecEnv(parts()), parts()
    mixed.seed(10)
    a.seed(10)
    b.seed(13)
    obs = mixed.reset()
    np.testing.assert_array_equal(obs, np.concatenate([a.reset(), b.reset()]))
    rng = np.random.default_rng(0)
    for _ in range(300):
        actions = rng.uniform(-1, 1, (5, 1)).astype(np.float32)
        o, r, d, infos = mixed.step(actions)
        oa, ra, da, ia = a.step(actions[:3])
        ob, rb, db, ib = b.step(actions[3:])
        np.testing.assert_array_equal(o, np.concatenate([oa, ob]))
        np.testing.assert_array_equal(r, np.concatenate([ra, rb]))
        np.testing.assert_array_equal(d, np.concatenate([da, db]))
        assert [i.get("episode_metrics") for i in infos] == [i.get("episode_metrics") for i in ia + ib]
    np.testing.assert_array_equal(
        mixed.expert_actions("colreg-apf-r2"),
        np.concatenate([a.expert_actions("colreg-apf-r2"), b.expert_actions("colreg-apf-r2")]),
    )
    # Indices reach the part that holds them; environment 4 is the second tight one.
    np.testing.assert_array_equal(
        mixed.env_method("expert_action", "vo", indices=[4]), b.env_method("expert_action", "vo", indices=[1])
    )
    assert len(mixed.get_attr("observation_space")) == 5
    with pytest.raises(ValueError, match=r"parts\[1\] has spaces"):
        MixedVecEnv([RiverVecEnv(1, rays=3), RiverVecEnv(1, rays=5)])
