"""The world through the Python API: determinism, rivers, loaders, trajectories."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from asv_gym import River, World, builtin_scenarios, load_scenario, make_world, planner_methods


def run_recorded(source: str | dict[str, object], planner: str = "colreg-apf") -> World:
    world = make_world(source, sim__record=True) if isinstance(source, str) else World(source)
    world.run(planner)
    return world


def test_same_scenario_same_trajectory_bit_for_bit() -> None:
    a, b = run_recorded("paper-head-on"), run_recorded("paper-head-on")
    ta, tb = a.trajectory(), b.trajectory()
    assert ta is not None and tb is not None
    for key in ("time", "asv", "asv_frame", "targets"):
        np.testing.assert_array_equal(ta[key], tb[key])


def test_same_seed_same_generated_river() -> None:
    a = River.generate(seed=5, length=800.0)
    b = River.generate(seed=5, length=800.0)
    c = River.generate(seed=6, length=800.0)
    np.testing.assert_array_equal(a.left_bank, b.left_bank)
    assert not np.array_equal(a.left_bank, c.left_bank)


def test_stepping_by_hand_equals_run() -> None:
    spec = load_scenario("paper-overtaking")
    spec["sim"]["record"] = True
    auto = World(spec)
    auto.run("gecui-apf")
    manual = World(spec)
    while not manual.done:
        manual.step(manual.expert("gecui-apf")["heading_command"])
    assert manual.end_reason == auto.end_reason
    np.testing.assert_array_equal(manual.asv_state, auto.asv_state)


def test_generated_river_scenario_with_current() -> None:
    spec: dict[str, object] = {
        "river": {"kind": "generated", "seed": 3, "length": 1200.0, "width_min": 70.0, "width_max": 120.0},
        "current": {"max_speed": 0.5},
        "asv": {"station": 20.0},
        "obstacles": [{"station": 500.0, "offset": -2.0, "radius": 4.0}],
        "sim": {"max_time": 120.0, "record": True},
    }
    world = World(spec)
    river = world.river
    s, offset, heading, _, _ = river.frame(*river.point_at(600.0, 0.0))
    assert s == pytest.approx(600.0) and abs(offset) < 1e-6
    cx, cy = river.current_at(*river.point_at(600.0, 0.0), max_speed=0.5)
    assert math.hypot(cx, cy) == pytest.approx(0.5)
    assert math.atan2(cy, cx) == pytest.approx(heading)
    assert world.run("colreg-apf") == "time-limit"
    # With a following current the ASV covers more than 120 s at 2.5 m/s.
    traj = world.trajectory()
    assert traj is not None
    assert traj["asv_frame"][-1, 0] - 20.0 > 2.5 * 120.0


def test_kerian_river_facts() -> None:
    river = River.kerian()
    widths = [river.width_at(s) for s in river.stations]
    assert min(widths) == pytest.approx(56.0, abs=0.5)
    assert max(widths) == pytest.approx(166.0, abs=0.5)
    assert river.is_water(0.0, 10.0) and not river.is_water(0.0, 100.0)
    dl, dr = river.bank_distances(0.0, 10.0)
    assert dl + dr == pytest.approx(river.width_at(0.0), rel=1e-6)


def test_bank_files_round_trip(tmp_path: os.PathLike[str]) -> None:
    river = River.generate(seed=11, length=600.0)
    left, right = river.left_bank, river.right_bank
    folder = os.fspath(tmp_path)
    csv_path = os.path.join(folder, "banks.csv")
    with open(csv_path, "w", encoding="utf-8") as f:
        f.write("bank,x,y\n")
        f.writelines(f"left,{float(x)!r},{float(y)!r}\n" for x, y in left)
        f.writelines(f"right,{float(x)!r},{float(y)!r}\n" for x, y in right)
    gj_path = os.path.join(folder, "banks.geojson")
    features = [
        {
            "type": "Feature",
            "properties": {"bank": b},
            "geometry": {"type": "LineString", "coordinates": c.tolist()},
        }
        for b, c in (("left", left), ("right", right))
    ]
    with open(gj_path, "w", encoding="utf-8") as f:
        json.dump({"type": "FeatureCollection", "features": features}, f)
    from_csv, from_gj = River.from_csv(csv_path), River.from_geojson(gj_path, crs="planar")
    direct = River.from_banks(left, right)
    np.testing.assert_array_equal(from_csv.centreline, from_gj.centreline)
    np.testing.assert_array_equal(from_csv.centreline, direct.centreline)
    # The loaded river's frame agrees with the generated one it came from.
    for s in (100.0, 300.0, 500.0):
        x, y = river.point_at(s, 10.0)
        assert from_csv.frame(x, y)[1] == pytest.approx(10.0, abs=0.5)
    world = World({"river": {"kind": "csv", "path": csv_path}, "sim": {"max_time": 30.0}})
    assert world.run("balance") == "time-limit"


def test_names_are_listed() -> None:
    assert set(builtin_scenarios()) == {"paper-overtaking", "paper-head-on", "paper-free"}
    assert set(planner_methods()) == {
        "balance",
        "khatib-apf",
        "gecui-apf",
        "colreg-apf",
        "colreg-apf-r2",
        "vo",
        "sbmpc",
    }


@pytest.mark.parametrize("model", ["nomoto2", "otter"])
def test_every_vessel_model_runs_the_paper_scenario(model: str) -> None:
    spec = load_scenario("paper-overtaking")
    spec["asv"]["model"] = model
    world = World(spec)
    assert world.run("colreg-apf") == "target-collision"
    assert all(e["evaded_to"] == "starboard" for e in world.encounters())


def test_a_scenario_sets_the_vessel_model_s_parameters_by_name() -> None:
    # An Otter whose full thrust makes 1.5 m/s cannot keep the 2.5 m/s setpoint.
    spec = load_scenario("paper-overtaking")
    spec["asv"]["model"] = "otter"
    spec["asv"]["dynamics"] = {"top_speed": 1.5}
    world = World(spec)
    for _ in range(60):
        world.step(world.expert("colreg-apf")["heading_command"])
    assert world.asv_state[3] == pytest.approx(1.5, abs=0.05)
    spec["asv"]["dynamics"] = {"time_constant": 2.0}
    with pytest.raises(ValueError, match=r"asv\.dynamics\.time_constant.*nomoto"):
        World(spec)


def test_the_random_family_draws_the_vessel_model_s_parameters_from_named_ranges() -> None:
    from asv_gym import RiverEnv

    env = RiverEnv(
        asv_model="otter", asv_dynamics={"top_speed": [1.2, 1.6]}, static_obstacles=[0, 0], targets=[0, 0]
    )
    speeds = set()
    for seed in range(4):
        env.reset(seed=seed)
        for _ in range(40):
            env.step(np.zeros(1, dtype=np.float32))
        speeds.add(round(float(env.asv_state[3]), 3))
    assert all(1.15 < u < 1.65 for u in speeds) and len(speeds) == 4, speeds
    with pytest.raises(ValueError, match=r"asv_dynamics\.mass.*otter"):
        RiverEnv(asv_dynamics={"mass": [40.0, 70.0]})
