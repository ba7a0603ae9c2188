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
from asv_gym.vector import RiverVectorEnv, merge_infos

SETTINGS: dict[str, Any] = {"max_steps": 60, "static_obstacles": [1, 3], "targets": [1, 2]}


def row(infos: dict[str, Any], i: int | np.integer[Any]) -> dict[str, Any]:
    """Environment ``i``'s entry of a Gymnasium dict-of-arrays info."""
    return {k: v[i] for k, v in infos.items() if not k.startswith("_")}


def random_actions(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(-1.2, 1.2, (n, 1)).astype(np.float32)


def assert_same_infos(a: Any, b: Any, path: str = "infos") -> None:
    """``a`` and ``b`` are the same infos: the same keys in the same order, arrays of the same
    dtype and shape with the same entries (NaN equal to NaN), values of the same type."""
    if isinstance(b, dict):
        assert isinstance(a, dict) and list(a) == list(b), f"{path}: keys {list(a)} against {list(b)}"
        for key in b:
            assert_same_infos(a[key], b[key], f"{path}[{key!r}]")
    elif isinstance(b, np.ndarray):
        assert isinstance(a, np.ndarray) and (a.dtype, a.shape) == (b.dtype, b.shape), (
            f"{path}: {a!r} against {b!r}"
        )
        if b.dtype == object:
            for k, (x, y) in enumerate(zip(a, b, strict=True)):
                assert_same_infos(x, y, f"{path}[{k}]")
        else:
            np.testing.assert_array_equal(a, b, err_msg=path)
    elif isinstance(b, list):
        assert isinstance(a, list) and len(a) == len(b), f"{path}: {a!r} against {b!r}"
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same_infos(x, y, f"{path}[{k}]")
    else:
        both_nan = isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b)
        assert type(a) is type(b) and (a == b or both_nan), f"{path}: {a!r} against {b!r}"


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_equals_sync_vector_env_bit_for_bit(mode: AutoresetMode) -> None:
    """Observations, rewards, flags and every info, through episode ends and a partial reset."""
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
    done = np.zeros(n, dtype=np.bool_)
    partial = False
    first_ends = 0
    for step in range(200):
        if step >= 100 and done.any() and not partial:
            # Reset the environments due a reset on the next step, and one more.
            mask = done | (np.arange(n) == int(np.argmin(done)))
            partial = True
            (a, ia), (b, ib) = (
                native.reset(options={"reset_mask": mask}),
                sync.reset(options={"reset_mask": mask}),
            )
            np.testing.assert_array_equal(a, b)
            assert_same_infos(ia, ib)
        actions = random_actions(rng, n)
        ra, rb = native.step(actions), sync.step(actions)
        for x, y in zip(ra[:4], rb[:4], strict=True):
            np.testing.assert_array_equal(x, y)
        assert ra[1].dtype == rb[1].dtype and ra[2].dtype == np.bool_
        assert_same_infos(ra[4], rb[4])
        done = ra[2] | ra[3]
        episodes += int(done.sum())
        first_ends += int(done[0] and not done.all())
    assert episodes >= 8, "the run must cross several resets"
    assert partial, "the run must reset environments whose episode just ended"
    assert first_ends >= 1, "the run must end the first environment's episode while others go on"


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_infos_equal_sync_when_every_episode_ends_on_one_step(mode: AutoresetMode) -> None:
    """Every environment truncated on the same step: no environment reports ``reward_terms``
    then (``SAME_STEP``) or on the step after (``NEXT_STEP``), and the infos' keys come in the
    order of the first environment's; and a full reset straight after such a step."""
    n, steps = 3, 4
    native = RiverVectorEnv(n, autoreset_mode=mode, max_steps=steps)
    sync = SyncVectorEnv(
        [lambda: gym.make("asv_gym/River-v0", max_steps=steps) for _ in range(n)], autoreset_mode=mode
    )
    native.reset(seed=5)
    sync.reset(seed=5)
    seen = set()
    together = 0
    for _ in range(3 * steps):
        ra, rb = native.step(np.zeros((n, 1), np.float32)), sync.step(np.zeros((n, 1), np.float32))
        np.testing.assert_array_equal(ra[0], rb[0])
        assert_same_infos(ra[4], rb[4])
        seen.add(tuple(ra[4]))
        together += int((ra[2] | ra[3]).all())
        if (ra[2] | ra[3]).all() and together == 2:
            # A full reset straight after: nothing is left due a reset.
            np.testing.assert_array_equal(native.reset(seed=9)[0], sync.reset(seed=9)[0])
    assert seen == (
        {
            ("reward_terms", "_reward_terms"),
            (),
            (
                "reward_terms",
                "_reward_terms",
                "episode_metrics",
                "_episode_metrics",
                "is_success",
                "_is_success",
            ),
        }
        if mode == AutoresetMode.NEXT_STEP
        else {("reward_terms", "_reward_terms"), ("final_obs", "_final_obs", "final_info", "_final_info")}
    )


def test_merged_infos_are_what_gymnasium_merges() -> None:
    """``merge_infos`` against ``VectorEnv._add_info`` called environment by environment, on infos
    whose first value sets an array's dtype for the others (a None before a float, a float before
    a None, a NumPy scalar, a bool), strings, lists, arrays, nested dicts, ``final_obs``, and
    keys that only some environments report."""
    n = 6
    entries: list[tuple[int, dict[str, Any]]] = [
        (1, {"a": None, "b": 1.5, "c": "x", "d": {"e": 1, "f": [1, {"g": 2}]}, "final_obs": np.ones(2)}),
        (
            2,
            {
                "a": 2.0,
                "b": None,
                "c": "y",
                "d": {"e": 2, "f": []},
                "h": np.float32(3.5),
                "final_obs": np.zeros(2),
            },
        ),
        (
            4,
            {
                "b": 2.5,
                "d": {"e": 3},
                "h": np.float32(4.5),
                "i": True,
                "j": np.arange(3.0),
                "k": np.bool_(True),
            },
        ),
        (5, {"i": False, "j": np.ones(3), "a": 1.0, "k": np.bool_(False), "final_obs": np.full(2, 3.0)}),
    ]
    reference = SyncVectorEnv([lambda: gym.make("asv_gym/River-v0", max_steps=2)] * 1)
    reference.num_envs = n
    expected: dict[str, Any] = {}
    for i, info in entries:
        expected = reference._add_info(expected, info, i)
    assert_same_infos(merge_infos(n, entries), expected)
    assert merge_infos(n, []) == {}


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
        "from asv_gym.vector import RiverVectorEnv, merge_infos\n"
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
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": np.zeros(3, dtype=np.bool_)})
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


@pytest.mark.parametrize("name", ["NEXT_STEP", "NextStep", "SAME_STEP", "SameStep"])
def test_autoreset_mode_is_taken_by_name_or_value(name: str) -> None:
    expected = AutoresetMode.NEXT_STEP if name.lower().startswith("next") else AutoresetMode.SAME_STEP
    assert RiverVectorEnv(1, autoreset_mode=name).metadata["autoreset_mode"] == expected


@pytest.mark.parametrize("mode", [AutoresetMode.DISABLED, "Disabled", "next-step", ["NextStep"], None, 1])
def test_bad_autoreset_modes_raise_naming_the_field(mode: Any) -> None:
    with pytest.raises(ValueError, match="autoreset_mode"):
        RiverVectorEnv(1, autoreset_mode=mode)


@pytest.mark.parametrize(
    ("index", "error"), [(-1, ValueError), (2, ValueError), (1.5, TypeError), (True, TypeError)]
)
def test_per_environment_accessors_refuse_a_bad_index(index: Any, error: type[Exception]) -> None:
    venv = RiverVectorEnv(2)
    venv.reset(seed=0)
    for accessor in (venv.frame, venv.trail, venv.scene, venv.river_of):
        with pytest.raises(error, match="environment index"):
            accessor(index)
    assert venv.frame(np.int64(1)).shape == (480, 640, 3)
