"""The native vector env against SyncVectorEnv, thread counts, batch sizes and bad input."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import asv_gym
from asv_gym.vector import RiverVectorEnv

SETTINGS: dict[str, Any] = {"max_steps": 60, "static_obstacles": [1, 3], "targets": [1, 2]}


def row(infos: dict[str, Any], i: int | np.integer[Any]) -> dict[str, Any]:
    """Environment ``i``'s entry of a Gymnasium dict-of-arrays info."""
    return {k: v[i] for k, v in infos.items() if not k.startswith("_")}


def random_actions(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(-1.2, 1.2, (n, 1)).astype(np.float32)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_equals_sync_vector_env_bit_for_bit(mode: AutoresetMode) -> None:
    n = 4
    native = gym.make_vec("asv_gym/River-v0", num_envs=n, autoreset_mode=mode, **SETTINGS)
    assert isinstance(native, RiverVectorEnv)
    assert native.metadata["autoreset_mode"] == mode
    sync = SyncVectorEnv(
        [lambda: gym.make("asv_gym/River-v0", **SETTINGS) for _ in range(n)], autoreset_mode=mode
    )
    a, _ = native.reset(seed=11)
    b, _ = sync.reset(seed=11)
    np.testing.assert_array_equal(a, b)
    rng = np.random.default_rng(0)
    episodes = 0
    for _ in range(200):
        actions = random_actions(rng, n)
        ra, rb = native.step(actions), sync.step(actions)
        for x, y in zip(ra[:4], rb[:4], strict=True):
            np.testing.assert_array_equal(x, y)
        assert ra[1].dtype == rb[1].dtype and ra[2].dtype == np.bool_
        done = ra[2] | ra[3]
        episodes += int(done.sum())
        if mode == AutoresetMode.SAME_STEP and done.any():
            for i in np.flatnonzero(done):
                np.testing.assert_array_equal(ra[4]["final_obs"][i], rb[4]["final_obs"][i])
                assert ra[4]["_final_obs"][i] and rb[4]["_final_obs"][i]
                assert row(ra[4]["final_info"]["episode_metrics"], i) == row(
                    rb[4]["final_info"]["episode_metrics"], i
                )
        elif done.any():
            for i in np.flatnonzero(done):
                assert row(ra[4]["episode_metrics"], i) == row(rb[4]["episode_metrics"], i)
    assert episodes >= 8, "the run must cross several resets"


def test_discrete_vector_env_equals_sync() -> None:
    n = 3
    native = gym.make_vec("asv_gym/RiverDiscrete-v0", num_envs=n, max_steps=40)
    sync = SyncVectorEnv([lambda: gym.make("asv_gym/RiverDiscrete-v0", max_steps=40) for _ in range(n)])
    np.testing.assert_array_equal(native.reset(seed=2)[0], sync.reset(seed=2)[0])
    rng = np.random.default_rng(1)
    for _ in range(100):
        actions = rng.integers(0, 5, n)
        for x, y in zip(native.step(actions)[:4], sync.step(actions)[:4], strict=True):
            np.testing.assert_array_equal(x, y)


def test_an_env_computes_the_same_in_any_batch_size() -> None:
    big = RiverVectorEnv(5, **SETTINGS)
    small = RiverVectorEnv(1, **SETTINGS)
    obs_big, _ = big.reset(seed=40)
    obs_small, _ = small.reset(seed=[43])
    np.testing.assert_array_equal(obs_big[3], obs_small[0])
    rng = np.random.default_rng(5)
    for _ in range(120):
        actions = random_actions(rng, 5)
        ob, rb, tb, ub, _ = big.step(actions)
        os_, rs, ts, us, _ = small.step(actions[3:4])
        np.testing.assert_array_equal(ob[3], os_[0])
        assert (rb[3], tb[3], ub[3]) == (rs[0], ts[0], us[0])


def trajectory_digest(threads: int, expert: str | None = None) -> str:
    """A digest of a batch's trajectory under random actions, or under ``expert``'s."""
    act = f"env.expert_actions({expert!r})" if expert else "rng.uniform(-1, 1, (16, 1)).astype(np.float32)"
    code = (
        "import hashlib, numpy as np\n"
        "from asv_gym.vector import RiverVectorEnv\n"
        "env = RiverVectorEnv(16, max_steps=50)\n"
        "h = hashlib.sha256(env.reset(seed=3)[0].tobytes())\n"
        "rng = np.random.default_rng(0)\n"
        "for _ in range(120):\n"
        f"    obs, r, te, tr, _ = env.step({act})\n"
        "    h.update(obs.tobytes()); h.update(r.tobytes()); h.update(te.tobytes()); h.update(tr.tobytes())\n"
        "print(h.hexdigest())\n"
    )
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip()


@pytest.mark.parametrize("expert", [None, "colreg-apf-r2", "vo", "sbmpc"])
def test_results_do_not_depend_on_the_thread_count(expert: str | None) -> None:
    one, two = trajectory_digest(1, expert), trajectory_digest(2, expert)
    assert len(one) == 64 and one == two
    assert one != hashlib.sha256(b"").hexdigest()


def test_reset_mask_resets_only_the_masked_envs() -> None:
    env = RiverVectorEnv(3, **SETTINGS)
    env.reset(seed=0)
    for _ in range(5):
        obs, *_ = env.step(np.zeros((3, 1), np.float32))
    fresh, _ = RiverVectorEnv(3, **SETTINGS).reset(seed=0)
    mask = np.array([True, False, True])
    again, _ = env.reset(seed=0, options={"reset_mask": mask})
    np.testing.assert_array_equal(again[mask], fresh[mask])
    np.testing.assert_array_equal(again[~mask], obs[~mask])
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": [1, 0, 1]})
    with pytest.raises(ValueError, match="options"):
        env.reset(options={"colour": 1})


@pytest.mark.parametrize("expert", asv_gym.env.EXPERTS)
def test_batched_experts_equal_single_experts(expert: str) -> None:
    n = 4
    native = RiverVectorEnv(n, **SETTINGS)
    native.reset(seed=7)
    singles = [asv_gym.RiverEnv(**SETTINGS) for _ in range(n)]
    for i, env in enumerate(singles):
        env.reset(seed=7 + i)
    for _ in range(30):
        batched = native.expert_actions(expert)
        assert batched.shape == (n, 1) and native.action_space.contains(batched)
        for i, env in enumerate(singles):
            np.testing.assert_array_equal(batched[i], env.expert_action(expert))
        native.step(batched)
        for i, env in enumerate(singles):
            _, _, te, tr, _ = env.step(batched[i])
            if te or tr:
                env.reset()


def test_bad_actions_raise() -> None:
    env = RiverVectorEnv(2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions\[1\]"):
        env.step(np.array([[0.0], [np.nan]], dtype=np.float32))
    with pytest.raises(ValueError, match=r"expected \(2, 1\)"):
        env.step(np.zeros((3, 1), np.float32))
    with pytest.raises(TypeError, match="real numbers"):
        env.step(np.array([["a"], ["b"]]))
    with pytest.raises(ValueError, match="num_envs"):
        RiverVectorEnv(0)
