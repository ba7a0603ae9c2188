"""The Gymnasium environment: API checks, determinism, expert agreement, bad actions, rendering."""

from __future__ import annotations

import math
import os
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import asv_gym
from asv_gym import RiverEnv, paper
from asv_gym.env import EXPERTS


@pytest.mark.parametrize("env_id", ["asv_gym/River-v0", "asv_gym/RiverDiscrete-v0"])
def test_gymnasium_checker_passes_without_warnings(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    # One truncation mechanism: the task's own `max_steps`, no TimeLimit wrapper on top.
    assert env.spec is not None and env.spec.max_episode_steps is None


def test_observation_layout_is_named() -> None:
    env = RiverEnv(rays=5, nearest=3)
    names = env.observation_names()
    assert len(names) == env.observation_space.shape[0] == 15 + 5 + 6 * 3
    assert names[:3] == ["surge", "sway", "yaw_rate"] and names[13:16] == [
        "stand_on",
        "stand_on_drift",
        "ray_0",
    ]
    assert names[-1] == "obstacle_2_present"
    assert RiverEnv(rays=0, nearest=0).observation_space.shape == (15,)


def rollout(env: RiverEnv, seed: int, actions: list[float]) -> tuple[list[np.ndarray], list[float]]:
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for a in actions:
        obs, r, term, trunc, _ = env.step(np.array([a], dtype=np.float32))
        observations.append(obs)
        rewards.append(float(r))
        if term or trunc:
            break
    return observations, rewards


def test_reset_with_a_seed_is_reproducible() -> None:
    env = RiverEnv(static_obstacles=[2, 3], targets=[1, 2])
    actions = list(np.sin(np.arange(60) * 0.3))
    a = rollout(env, 123, actions)
    b = rollout(env, 123, actions)
    c = rollout(RiverEnv(static_obstacles=[2, 3], targets=[1, 2]), 123, actions)
    for x, y, z in zip(a[0], b[0], c[0], strict=True):
        np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(x, z)
    assert a[1] == b[1] == c[1]
    other = rollout(env, 124, actions)
    assert not np.array_equal(a[0][0], other[0][0])


@pytest.mark.parametrize("scenario", paper.SCENARIOS)
def test_colreg_expert_through_the_env_matches_the_paper_run(scenario: str) -> None:
    env = RiverEnv(scenario)
    env.reset(seed=0)
    done = False
    info: dict[str, object] = {}
    while not done:
        _, _, term, trunc, info = env.step(env.expert_action("colreg-apf"))
        done = term or trunc
    metrics = info["episode_metrics"]
    assert isinstance(metrics, dict)
    run = paper.run_one(scenario, "colreg-apf")
    assert metrics["end_reason"] == run.end_reason == "target-collision"
    got = [(e["encounter"], e["evaded_to"]) for e in metrics["encounters"]]
    want = [(e["encounter"], e["evaded_to"]) for e in run.encounters]
    assert got == want
    # The env's actions are float32, so its headings differ from the planner's in the 8th digit.
    for e, w in zip(metrics["encounters"], run.world.encounters(), strict=True):
        assert e["min_distance_m"] == pytest.approx(w["min_distance_m"], abs=1e-4)


def test_expert_actions_lie_in_the_action_space() -> None:
    kws: list[dict[str, Any]] = [{}, {"discrete_actions": 7}]
    for kw in kws:
        env = RiverEnv(**kw)
        env.reset(seed=3)
        for name in EXPERTS:
            assert env.action_space.contains(env.expert_action(name))
        with pytest.raises(ValueError, match="colreg"):
            env.expert_action("colreg")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_actions_raise(bad: float) -> None:
    env = RiverEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([bad], dtype=np.float32))


def test_wrong_shape_or_dtype_says_what_was_expected() -> None:
    env = RiverEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected \(1,\)"):
        env.step(np.zeros(2, dtype=np.float32))
    with pytest.raises(ValueError, match=r"expected \(1,\)"):
        env.step(0.5)
    with pytest.raises(TypeError, match="real number"):
        env.step(np.array(["left"]))
    discrete = RiverEnv(discrete_actions=5)
    discrete.reset(seed=0)
    with pytest.raises(ValueError, match=r"integer in \[0, 4\]"):
        discrete.step(5)
    with pytest.raises(ValueError, match=r"integer in \[0, 4\]"):
        discrete.step(np.array([0.5]))
    # The bad steps changed nothing: the episode goes on from where it was.
    state = env.asv_state.copy()
    with pytest.raises(ValueError):
        env.step(np.array([math.nan], dtype=np.float32))
    np.testing.assert_array_equal(env.asv_state, state)


def test_out_of_range_actions_are_clipped() -> None:
    a, b = RiverEnv(), RiverEnv()
    a.reset(seed=5)
    b.reset(seed=5)
    for _ in range(5):
        oa, ra, *_ = a.step(np.array([7.5], dtype=np.float32))
        ob, rb, *_ = b.step(np.array([1.0], dtype=np.float32))
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb


def test_unknown_keyword_arguments_are_named() -> None:
    with pytest.raises(ValueError, match="wigglyness"):
        RiverEnv(wigglyness=3)
    with pytest.raises(ValueError, match="static_obstacles"):
        RiverEnv("paper-head-on", static_obstacles=[1, 2])
    with pytest.raises(ValueError, match="max_turn_deg"):
        RiverEnv(max_turn_deg=-1.0)
    with pytest.raises(ValueError, match="render_mode"):
        RiverEnv(render_mode="ascii")


def test_random_placements_leave_a_starboard_passage() -> None:
    clearance = 25.0
    env = RiverEnv(static_obstacles=[3, 3], targets=[0, 0], starboard_clearance=clearance)
    placed = 0
    for seed in range(20):
        env.reset(seed=seed)
        river = env.river
        for x, y, r in env.obstacles:
            _, offset, _, _, half_right = river.frame(x, y)
            assert offset - r + half_right >= clearance - 0.05
            placed += 1
    assert placed >= 40


def test_rgb_array_frame_shows_the_asv() -> None:
    env = RiverEnv("paper-overtaking", render_mode="rgb_array", render_size=(320, 240))
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    centre = frame[110:130, 150:170].reshape(-1, 3).astype(int)
    # The ASV is drawn blue at the centre of the view, on the lighter blue water.
    assert ((centre[:, 2] > 180) & (centre[:, 0] < 60)).any()
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10
    assert env.metadata["render_fps"] == pytest.approx(1.0)


def test_record_video_writes_a_file(tmp_path: os.PathLike[str]) -> None:
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    folder = os.path.join(os.fspath(tmp_path), "video")
    env = RecordVideo(
        gym.make("asv_gym/River-v0", render_mode="rgb_array", render_size=(160, 120), max_steps=20),
        folder,
        episode_trigger=lambda _: True,
    )
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        done = term or trunc
    env.close()
    videos = [f for f in os.listdir(folder) if f.endswith(".mp4")]
    assert videos and os.path.getsize(os.path.join(folder, videos[0])) > 0


def test_episode_end_carries_metrics() -> None:
    env = RiverEnv("paper-overtaking")
    env.reset(seed=0)
    # Straight on at full port helm runs aground: a terminal collision with its penalty.
    info: dict[str, object] = {}
    for k in range(500):
        _, reward, term, trunc, info = env.step(np.array([1.0 if k < 9 else 0.0], dtype=np.float32))
        if term or trunc:
            break
    assert term and not trunc
    terms = info["reward_terms"]
    assert isinstance(terms, dict) and terms["collision"] == -asv_gym.env.REWARD_DEFAULTS["collision"]
    metrics = info["episode_metrics"]
    assert isinstance(metrics, dict) and metrics["grounding"] and not metrics["collision"]
    assert info["is_success"] is False
    assert float(reward) == pytest.approx(sum(terms.values()))
