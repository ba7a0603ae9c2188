"""Each input that once panicked, aborted the interpreter, ran unbounded or raised the wrong
exception now gives a valid episode or a ``ValueError``/``TypeError`` naming the field.

``pytest.raises((ValueError, TypeError))`` lets a ``PanicException`` (a ``BaseException``)
escape and fail the test; the subprocess tests catch aborts, which would kill pytest itself.
"""

from __future__ import annotations

import copy
import json
import math
import os
import pickle
import subprocess
import sys
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import asv_gym
from asv_gym import River, RiverEnv, World, _core
from asv_gym.vector import RiverVectorEnv


def raises_naming(needle: str, fn: Any, *args: Any, **kwargs: Any) -> BaseException:
    with pytest.raises((ValueError, TypeError)) as info:
        fn(*args, **kwargs)
    assert needle in str(info.value), str(info.value)
    return info.value


def run_steps(env: gym.Env[Any, Any], seed: int, steps: int) -> None:
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        assert np.isfinite(obs).all()
        obs, reward, term, trunc, _ = env.step(env.action_space.sample())
        assert math.isfinite(float(reward))
        if term or trunc:
            obs, _ = env.reset()


# -- the random family's placements -------------------------------------------------------------


@pytest.mark.parametrize(
    "settings",
    [
        {"asv_station": 10.0},
        {"asv_station": 0.0},
        {"asv_station": 100.0, "river": {"length": 500.0}},
        {"asv_station": 100.0, "river": {"length": 500.0}, "targets": [2, 2]},
    ],
)
def test_placements_without_room_are_skipped_not_panics(settings: dict[str, Any]) -> None:
    env = gym.make("asv_gym/River-v0", **settings)
    for seed in range(40):
        env.reset(seed=seed)
        env.step(env.action_space.sample())


NARROW = {"starboard_clearance": 0.0, "targets": [1, 1], "river": {"width_min": 10.0, "width_max": 10.0}}
WIDE_OBSTACLES = {"obstacle_radius": [100, 1000], "river": {"width_min": 200.0, "width_max": 600.0}}


@pytest.mark.parametrize("settings", [NARROW, WIDE_OBSTACLES])
def test_a_setting_accepted_at_construction_never_fails_a_reset(settings: dict[str, Any]) -> None:
    # Once 74 and 29 of these 300 seeds drew a ship on a bank or an obstacle over the ASV.
    env = gym.make("asv_gym/River-v0", **settings)
    for seed in range(300):
        env.reset(seed=seed)


def banks(width: float, length: float) -> dict[str, Any]:
    line = [[0.0, 0.0], [length / 2, 0.0], [length, 0.0]]
    return {
        "kind": "banks",
        "left": [[x, width / 2] for x, _ in line],
        "right": [[x, -width / 2] for x, _ in line],
    }


@pytest.mark.parametrize("river", [banks(3.0, 2000.0), banks(60.0, 50.0)])
def test_a_fixed_river_the_asv_cannot_start_on_is_refused_at_construction(river: dict[str, Any]) -> None:
    raises_naming("asv_station", RiverEnv, fixed_river=river)
    raises_naming("fixed_river", RiverVectorEnv, 2, fixed_river=river)


def test_valid_settings_autoreset_for_ever_in_both_modes() -> None:
    from hypothesis import HealthCheck, example, given, settings
    from hypothesis import strategies as st

    counts = st.tuples(st.integers(0, 4), st.integers(0, 4)).map(sorted)
    clearance = st.sampled_from([0.0, 10.0, 25.0])
    family: Any = st.fixed_dictionaries(
        {
            "static_obstacles": counts,
            "targets": counts,
            "starboard_clearance": clearance,
            "obstacle_radius": st.sampled_from([[2.0, 6.0], [50.0, 300.0], [1.0, 1000.0]]),
            "asv_station": st.sampled_from([0.0, 100.0, 300.0]),
            "river": st.builds(
                lambda w, spread, length: {"width_min": w, "width_max": w + spread, "length": length},
                st.sampled_from([10.0, 50.0, 80.0]),
                st.sampled_from([0.0, 70.0]),
                st.sampled_from([800.0, 1500.0]),
            ),
        }
    ).filter(lambda d: d["river"]["width_min"] >= 2 * d["starboard_clearance"])

    @settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(family, st.sampled_from(["NEXT_STEP", "SAME_STEP"]), st.integers(0, 2**32))
    @example(NARROW | {"targets": [1, 4]}, "SAME_STEP", 0)
    def run(params: dict[str, Any], mode: str, seed: int) -> None:
        # Episodes of 8 steps, so 200 steps autoreset each env 25 times.
        venv = RiverVectorEnv(4, max_steps=8, autoreset_mode=mode, **params)
        venv.reset(seed=seed)
        for _ in range(200):
            venv.step(venv.action_space.sample())

    run()


@pytest.mark.parametrize(
    ("settings", "needle"),
    [
        ({"asv_station": True}, "asv_station"),
        ({"max_steps": True}, "max_steps"),
        ({"max_steps": 1.5}, "max_steps"),
        ({"max_steps": math.inf}, "max_steps"),
        ({"max_steps": -1}, "max_steps"),
        ({"rays": 2**70}, "rays"),
        ({"smooth_weight": 1e308}, "reward.smooth"),
        ({"progress_weight": 1e308}, "reward.progress"),
        ({"asv_speed": 1e308}, "asv_speed"),
        ({"river_pool": 4096}, "river_pool"),
        ({"river": {"width_knot_spacing": 1e-9}}, "river.width_knot_spacing"),
        ({"river": {"width_min": 1e200, "width_max": 1e200}}, "river.width_min"),
        ({"render_size": (-1, -1)}, "render_size"),
        ({"render_size": 5}, "render_size"),
        ({"render_view_m": math.nan}, "render_view_m"),
        ({"render_mode": 5}, "render_mode"),
        ({"discrete_actions": 2**40}, "discrete_actions"),
        ({"discrete_actions": True}, "discrete_actions"),
    ],
)
def test_bad_settings_name_the_field_in_both_envs(settings: dict[str, Any], needle: str) -> None:
    raises_naming(needle, RiverEnv, **settings)
    raises_naming(needle, RiverVectorEnv, 2, **settings)


def test_generator_arguments_that_aborted_the_interpreter_are_refused() -> None:
    # Each in a subprocess: an abort (SIGABRT on an 8 TB allocation) would kill pytest itself.
    code = """
import sys
from asv_gym import River
for kwargs in ({"width_knot_spacing": 1e-9}, {"width_knot_spacing": 1e-300},
               {"width_min": 1e200, "width_max": 1e200}):
    try:
        River.generate(**kwargs)
    except ValueError as e:
        assert next(iter(kwargs)) in str(e), e
    else:
        sys.exit(f"no error for {kwargs}")
print("ok")
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr[-2000:]


@pytest.mark.parametrize("scenario", [[], "", 5, None, b"paper-free"])
def test_scenario_of_the_wrong_kind_is_a_type_or_value_error(scenario: Any) -> None:
    for build in (World, RiverEnv, asv_gym.load_scenario):
        with pytest.raises((ValueError, TypeError)):
            build(scenario)


def test_an_empty_scenario_dict_is_every_default() -> None:
    env = RiverEnv({})
    run_steps(env, 0, 5)
    assert World({}).scenario == asv_gym.load_scenario({})


# -- bank files and rivers from bank lines -------------------------------------------------------


def polygon_geojson(left: np.ndarray, right: np.ndarray, left_count: object) -> str:
    ring = [*left.tolist(), *right[::-1].tolist(), left[0].tolist()]
    return json.dumps(
        {
            "type": "Feature",
            "crs": {"type": "name", "properties": {"name": "planar metres"}},
            "properties": {"left_count": left_count},
            "geometry": {"type": "Polygon", "coordinates": [ring]},
        }
    )


def test_geojson_polygon_with_a_huge_left_count_names_it(tmp_path: os.PathLike[str]) -> None:
    river = River.generate(seed=3)
    path = os.path.join(os.fspath(tmp_path), "r.geojson")
    with open(path, "w", encoding="utf-8") as f:
        f.write(polygon_geojson(river.left_bank[::10], river.right_bank[::10], 1e20))
    raises_naming("left_count", River.from_geojson, path)


def test_non_utf8_and_endless_bank_files_are_value_errors(tmp_path: os.PathLike[str]) -> None:
    path = os.path.join(os.fspath(tmp_path), "latin1.csv")
    with open(path, "wb") as f:
        f.write("bank,x,y\nleft,0,0 \xe9\n".encode("latin-1"))
    raises_naming("UTF-8", River.from_csv, path)
    raises_naming("bytes", River.from_geojson, "/dev/zero")


def water_share(frame: np.ndarray) -> float:
    water = (frame[..., 0] == 150) & (frame[..., 1] == 196) & (frame[..., 2] == 230)
    return float(water.mean())


@pytest.mark.parametrize("step", [1, 7])
def test_a_river_from_bank_lines_renders_its_water(tmp_path: os.PathLike[str], step: int) -> None:
    """The same banks, as a generated river and as a GeoJSON polygon with a different vertex
    count, draw the same frame up to the resampled centreline's small differences."""
    params = {"seed": 5, "length": 1500.0, "width_min": 70.0, "width_max": 150.0}
    river = River.generate(**params)
    left, right = river.left_bank[::step], river.right_bank[::step]
    path = os.path.join(os.fspath(tmp_path), "r.geojson")
    with open(path, "w", encoding="utf-8") as f:
        f.write(polygon_geojson(left, right, len(left)))
    shares = []
    for spec in ({"kind": "generated", **params}, {"kind": "geojson", "path": path}):
        env = RiverEnv({"river": spec, "asv": {"station": 600.0}}, render_mode="rgb_array")
        env.reset(seed=0)
        frame = env.render()
        assert frame is not None
        shares.append(water_share(frame))
    assert shares[0] > 0.2
    assert shares[1] == pytest.approx(shares[0], abs=0.03)


# -- the vector env: seeds and actions ------------------------------------------------------------


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, "0", True])
def test_bad_seeds_are_refused_by_both_envs(seed: Any) -> None:
    raises_naming("seed", RiverEnv().reset, seed=seed)
    raises_naming("seed", RiverVectorEnv(2).reset, seed=seed)


def test_large_finite_actions_are_clipped_alike_in_both_envs() -> None:
    single, vector = RiverEnv("paper-head-on"), RiverVectorEnv(1, "paper-head-on")
    single.reset(seed=0)
    vector.reset(seed=0)
    for value in (1e39, -1e300, 0.3, 5.0):
        a = np.array([value], dtype=np.float64)
        obs, reward, *_ = single.step(a)
        vobs, vreward, *_ = vector.step(a.reshape(1, 1))
        np.testing.assert_array_equal(obs, vobs[0])
        assert reward == vreward[0]


# -- truncation -----------------------------------------------------------------------------------


def test_make_with_max_steps_2000_runs_2000_steps_and_ends_with_metrics() -> None:
    env = gym.make(
        "asv_gym/River-v0",
        max_steps=2000,
        asv_speed=0.2,
        static_obstacles=[0, 0],
        targets=[0, 0],
        max_current=0.0,
    )
    env.reset(seed=1)
    unwrapped: Any = env.unwrapped
    steps, trunc = 0, False
    while not trunc and steps < 2001:
        _, _, term, trunc, info = env.step(unwrapped.expert_action("balance"))
        steps += 1
        assert not term
    assert steps == 2000 and trunc
    assert info["episode_metrics"]["end_reason"] == "step-limit"
    assert info["episode_metrics"]["steps"] == 2000 and info["is_success"] is False


def test_the_vector_env_refuses_a_second_step_limit() -> None:
    raises_naming("max_episode_steps", RiverVectorEnv, 2, max_episode_steps=10)
    venv = gym.make_vec("asv_gym/River-v0", num_envs=2, vectorization_mode="vector_entry_point", max_steps=3)
    venv.reset(seed=0)
    for _ in range(3):
        _, _, term, trunc, infos = venv.step(np.zeros((2, 1), dtype=np.float32))
    assert (trunc | term).all()
    assert infos["episode_metrics"]["end_reason"][0] in ("step-limit", "grounding", "collision")


# -- copies, pickles and processes ---------------------------------------------------------------


@pytest.mark.parametrize("make", [RiverEnv, lambda: RiverVectorEnv(2)])
@pytest.mark.parametrize("copier", [copy.copy, copy.deepcopy])
def test_copies_are_independent(make: Any, copier: Any) -> None:
    env = make()
    env.reset(seed=3)
    twin = copier(env)
    action = np.full(env.action_space.shape, 0.5, dtype=np.float32)
    ours = [env.step(action)[0] for _ in range(3)]
    # The copy starts where the original was, and the original's steps did not advance it.
    theirs = [twin.step(action)[0] for _ in range(3)]
    for a, b in zip(ours, theirs, strict=True):
        np.testing.assert_array_equal(a, b)


def test_copy_steps_leave_the_original_alone() -> None:
    env = RiverEnv("paper-overtaking")
    env.reset(seed=0)
    before = env.asv_state.copy()
    twin = copy.copy(env)
    for _ in range(5):
        twin.step(np.array([1.0], dtype=np.float32))
    np.testing.assert_array_equal(env.asv_state, before)
    assert not np.array_equal(twin.asv_state, before)


def test_a_made_env_deep_copies_independently() -> None:
    env = gym.make("asv_gym/River-v0", scenario="paper-overtaking")
    env.reset(seed=0)
    inner: Any = env.unwrapped
    before = inner.asv_state.copy()
    twin = copy.deepcopy(env)
    for _ in range(5):
        twin.step(np.array([1.0], dtype=np.float32))
    np.testing.assert_array_equal(inner.asv_state, before)


def test_the_sb3_adapter_refuses_no_actions_and_indices_out_of_range() -> None:
    from asv_gym.sb3 import RiverVecEnv

    venv = RiverVecEnv(2)
    venv.reset()
    raises_naming("actions None", venv.step, None)
    for bad in (7, -3, [0, 2]):
        with pytest.raises(IndexError, match="indices"):
            venv.get_attr("observation_space", indices=bad)
    with pytest.raises(TypeError, match="indices"):
        venv.env_method("observation_names", indices=[True])
    assert venv.get_attr("render_mode", indices=-1) == [None]


@pytest.mark.parametrize(
    ("spec", "shown"),
    [
        (
            {"targets": [{"station": 450.0, "offset": 500.0, "speed": 1.0}]},
            "`targets[0].offset` = 450, 500 (the point",
        ),
        ({"obstacles": [{"offset": 800.0, "radius": 2.0}]}, "`obstacles[0].offset` = "),
        (
            {"targets": [{"station": 450.0, "speed": 1.0, "landing_offset": 300.0}]},
            "landing_offset` = 300 (the",
        ),
    ],
)
def test_placement_errors_show_the_values_of_the_fields_they_name(spec: dict[str, Any], shown: str) -> None:
    raises_naming(shown, World, spec)


def test_pickling_says_what_to_do_instead() -> None:
    for env in (RiverEnv(), RiverVectorEnv(2)):
        with pytest.raises(TypeError, match="build it in each process"):
            pickle.dumps(env)


# -- one source of truth --------------------------------------------------------------------------


def test_names_and_defaults_are_read_from_the_core() -> None:
    defaults = _core.task_defaults()
    assert asv_gym.env.REWARD_TERMS == tuple(_core.REWARD_TERMS) == tuple(defaults["reward"])
    assert asv_gym.env.TASK_DEFAULTS == {k: v for k, v in defaults.items() if k != "reward"}
    assert asv_gym.env.EXPERTS == tuple(_core.planner_methods())
    env = RiverEnv("paper-free")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
    assert tuple(info["reward_terms"]) == asv_gym.env.REWARD_TERMS
    venv = RiverVectorEnv(1, "paper-free")
    venv.reset(seed=0)
    _, _, _, _, vinfo = venv.step(np.zeros((1, 1), dtype=np.float32))
    for name, value in info["reward_terms"].items():
        assert vinfo["reward_terms"][name][0] == value


def test_no_table_of_core_names_is_written_in_python() -> None:
    """No dict or tuple literal in the package lists three or more of the core's setting, reward
    or end-reason names: such a table would be a second copy of the core's schema."""
    import ast
    import pathlib

    names = set(_core.REWARD_TERMS) | set(_core.task_defaults()) | set(_core.END_REASONS)
    package = pathlib.Path(asv_gym.__file__).parent
    for path in package.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            items = node.keys if isinstance(node, ast.Dict) else getattr(node, "elts", None)
            if not isinstance(node, ast.Dict | ast.Tuple | ast.List | ast.Set) or items is None:
                continue
            spelled = {k.value for k in items if isinstance(k, ast.Constant) and k.value in names}
            assert len(spelled) < 3, f"{path.name}:{node.lineno} repeats core names {sorted(spelled)}"


def test_metrics_and_world_encounters_share_their_keys() -> None:
    world = World("paper-head-on")
    world.run("colreg-apf")
    env = RiverEnv("paper-head-on")
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, info = env.step(env.expert_action("colreg-apf"))
        done = term or trunc
    from_world = world.encounters()
    from_env = info["episode_metrics"]["encounters"]
    assert [set(e) for e in from_world] == [set(e) for e in from_env]
    assert [e["evaded_to"] for e in from_world] == [e["evaded_to"] for e in from_env]


# -- the command line -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["benchmark", "--episodes", "-1"], "--episodes"),
        (["benchmark", "--max-steps", "0"], "--max-steps"),
        (["benchmark", "--seed", "-3"], "--seed"),
        (["benchmark", "--suite", "nope"], "--suite"),
        (["benchmark", "--policy", "sb3:/nonexistent/model.zip"], "--policy"),
        (["benchmark", "--policy", "nope"], "--policy"),
        (["benchmark", "--out", "/proc/asv-gym-cannot-write-here"], "--out"),
        (["paper", "--out", "/proc/asv-gym-cannot-write-here"], "--out"),
    ],
)
def test_cli_errors_are_one_line_and_exit_2(
    argv: list[str], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from asv_gym.cli import main

    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err and needle in err[-1] and "Traceback" not in "\n".join(err)


def test_cli_checks_out_before_running_the_suite(tmp_path: os.PathLike[str]) -> None:
    """An unwritable --out fails at once: the run it would have lost never starts."""
    blocker = os.path.join(os.fspath(tmp_path), "file")
    with open(blocker, "w", encoding="utf-8") as f:
        f.write("not a folder")
    out = subprocess.run(
        [sys.executable, "-m", "asv_gym", "benchmark", "--suite", "standard", "--out", blocker],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 2 and "--out" in out.stderr
    assert "done" not in out.stderr  # no policy x family line of the progress bar ran


def test_benchmark_help_prints_single_percent_signs() -> None:
    from asv_gym.cli import build_parser

    text = build_parser()._subparsers._group_actions[0].choices["benchmark"].format_help()
    assert "95 % intervals" in text and "%%" not in text


def test_numpy_scalars_and_paths_are_plain_values(tmp_path: os.PathLike[str]) -> None:
    import pathlib

    env = RiverEnv(rays=np.int64(3), ray_range=np.float32(80.0), max_steps=np.uint16(50))
    assert env.observation_space.shape == (15 + 3 + 6 * 4,)
    raises_naming("asv_station", RiverEnv, asv_station=np.bool_(True))
    river = River.generate(seed=2)
    path = pathlib.Path(os.fspath(tmp_path)) / "r.geojson"
    path.write_text(polygon_geojson(river.left_bank[::5], river.right_bank[::5], len(river.left_bank[::5])))
    world = World({"river": {"kind": "geojson", "path": path}})
    assert world.river.length > 900.0


#: Malformed ``normalization.json`` contents, each with a word the error must contain.
BAD_NORMALIZATION = [
    (b"\xff\xfe not text", "not JSON"),
    (b"{not json", "not JSON"),
    (b"[" * 100_000, "not JSON"),
    (b"[1, 2]", "JSON object"),
    (b'{"mean": [0.0], "var": [1.0], "epsilon": 1e-8}', "clip_obs"),
    (b'{"mean": [0.0, 1.0], "var": [1.0], "clip_obs": 10, "epsilon": 1e-8}', "equal-length"),
    (b'{"mean": [[0.0]], "var": [[1.0]], "clip_obs": 10, "epsilon": 1e-8}', "equal-length"),
    (b'{"mean": ["a"], "var": [1.0], "clip_obs": 10, "epsilon": 1e-8}', "`mean`"),
    (b'{"mean": [NaN], "var": [1.0], "clip_obs": 10, "epsilon": 1e-8}', "finite"),
    (b'{"mean": [0.0], "var": [-1.0], "clip_obs": 10, "epsilon": 1e-8}', "not negative"),
    (b'{"mean": [0.0], "var": [1.0], "clip_obs": 0, "epsilon": 1e-8}', "clip_obs"),
    (b'{"mean": [0.0], "var": [1.0], "clip_obs": "inf", "epsilon": 1e-8}', "clip_obs"),
    (b'{"mean": [0.0], "var": [1.0], "clip_obs": 10, "epsilon": -1}', "epsilon"),
    (b'{"mean": [0.0], "var": [1.0], "clip_obs": 10, "epsilon": 0, "count": null}', "count"),
    (b'{"mean": [1e999], "var": [1.0], "clip_obs": 10, "epsilon": 0}', "finite"),
    (b'{"mean": ["1.5"], "var": [1.0], "clip_obs": 10, "epsilon": 0}', "`mean`"),
    (b'{"mean": [true], "var": [1.0], "clip_obs": 10, "epsilon": 0}', "`mean`"),
    (b'{"mean": [0.0], "var": [1.0], "clip_obs": "10", "epsilon": 0}', "`clip_obs`"),
    (b'{"mean": [0.0], "var": [1.0], "clip_obs": true, "epsilon": 0}', "`clip_obs`"),
]


@pytest.mark.parametrize(("content", "why"), BAD_NORMALIZATION)
def test_malformed_normalization_files_name_the_file(
    tmp_path: os.PathLike[str], content: bytes, why: str
) -> None:
    from asv_gym.bench import models

    path = os.path.join(os.fspath(tmp_path), models.NORMALIZATION_FILE)
    with open(path, "wb") as f:
        f.write(content)
    error = raises_naming(why, models.read_normalization, path)
    assert path in str(error)


def test_normalization_of_the_wrong_length_is_refused_when_the_model_loads(
    tmp_path: os.PathLike[str],
) -> None:
    import shutil

    from asv_gym.bench import models
    from asv_gym.policies import make_policy

    model = os.path.join(os.path.dirname(__file__), "..", "baselines", "models", "dagger", "seed_0")
    folder = os.fspath(tmp_path)
    shutil.copy(os.path.join(model, "model.zip"), folder)
    stats = models.read_normalization(os.path.join(model, models.NORMALIZATION_FILE))
    short = models.Normalization(stats.mean[:-1], stats.var[:-1], stats.count, stats.clip_obs, stats.epsilon)
    models.write_normalization(os.path.join(folder, models.NORMALIZATION_FILE), short)
    raises_naming("observation slots", make_policy, "sb3:" + os.path.join(folder, "model.zip"))


def test_any_json_in_a_normalization_file_loads_or_names_the_file(tmp_path: os.PathLike[str]) -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from asv_gym.bench import models

    path = os.path.join(os.fspath(tmp_path), models.NORMALIZATION_FILE)
    scalar = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5)
    value = st.recursive(scalar, lambda inner: st.lists(inner, max_size=4), max_leaves=8)

    @st.composite
    def doc(draw: Any) -> dict[str, Any]:
        # Nearly valid statistics (a variance, clip or epsilon may be out of range), then maybe
        # one field replaced by any JSON value or left out.
        n = draw(st.integers(1, 4))
        d: dict[str, Any] = {
            "mean": draw(st.lists(st.floats(-1e3, 1e3), min_size=n, max_size=n)),
            "var": draw(st.lists(st.floats(-1.0, 10.0), min_size=n, max_size=n)),
            "clip_obs": draw(st.floats(-1.0, 20.0)),
            "epsilon": draw(st.floats(-1e-3, 1e-3)),
            "count": draw(st.floats(-1.0, 1e6)),
        }
        key = draw(st.sampled_from([None, *d]))
        if key is not None:
            if draw(st.booleans()):
                del d[key]
            else:
                d[key] = draw(value)
        return d

    @settings(max_examples=300, deadline=None)
    @given(doc())
    def check(d: dict[str, Any]) -> None:
        with open(path, "w", encoding="utf-8") as f:
            json.dump(d, f)
        try:
            stats = models.read_normalization(path)
        except ValueError as e:
            assert path in str(e)
            return
        assert np.isfinite(stats.mean).all() and (stats.var >= 0).all() and stats.clip_obs > 0
        assert stats.epsilon >= 0 and stats.count >= 0

    check()
