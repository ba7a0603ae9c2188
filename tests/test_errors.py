"""Bad input raises a clear exception naming the field and the value; no Rust panic escapes."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import asv_gym
from asv_gym import River, World, _core, make_world


def scenario(**sections: object) -> dict[str, object]:
    base: dict[str, object] = {"river": {"kind": "kerian"}}
    base.update(sections)
    return base


BAD_SCENARIOS = [
    ({"colour": "red"}, "colour"),
    (scenario(asv={"speeed": 2.0}), "speeed"),
    (scenario(asv={"speed": math.nan}), "asv.speed"),
    (scenario(asv={"speed": -1.0}), "asv.speed"),
    (scenario(asv={"speed": "fast"}), "asv.speed"),
    (scenario(river={"kind": "generated", "width_min": -5.0}), "river.width_min"),
    (scenario(river={"kind": "generated", "width_min": 90.0, "width_max": 40.0}), "river.width_max"),
    (scenario(river={"kind": "lake"}), "lake"),
    (scenario(sim={"dt": 0.3}), "sim.control_dt"),
    (scenario(asv={"position": [0.0, 400.0]}), "asv.position"),
    # Placed by station and offset, the error names those (found by the property test).
    (scenario(asv={"position": None, "station": 50.0, "offset": 1000.0}), "asv.offset"),
    (scenario(targets=[{"station": 500.0, "offset": -1000.0, "speed": 1.0}]), "targets[0].offset"),
    (scenario(obstacles=[{"position": [440.0, -216.5], "radius": -5.0}]), "obstacles[0].radius"),
    (scenario(targets=[{"station": 99999.0, "speed": 1.0}]), "targets[0].station"),
    (scenario(targets=[{"station": 500.0, "speed": math.inf}]), "targets[0].speed"),
    (scenario(targets=[{"station": 500.0, "speed": 1.0, "direction": "sideways"}]), "sideways"),
    (scenario(current={"max_speed": math.nan}), "current.max_speed"),
    (
        scenario(
            river={
                "kind": "banks",
                "left": [[0, 10], [50, 10], [100, -10]],
                "right": [[0, -10], [50, -10], [100, 10]],
            }
        ),
        "cross",
    ),
]


@pytest.mark.parametrize(("spec", "needle"), BAD_SCENARIOS)
def test_bad_scenarios_raise_value_error_naming_the_field(spec: dict[str, object], needle: str) -> None:
    # A value of the wrong type (a string for a speed) is a TypeError, any other bad value a ValueError.
    with pytest.raises((ValueError, TypeError)) as info:
        World(spec)
    assert needle in str(info.value)


def test_unknown_builtin_and_missing_file() -> None:
    with pytest.raises(ValueError, match="paper-overtaking"):
        World("no-such-scenario")
    with pytest.raises(FileNotFoundError):
        asv_gym.load_scenario("/nonexistent/scenario.toml")
    with pytest.raises(OSError, match=r"/nonexistent/banks\.geojson"):
        River.from_geojson("/nonexistent/banks.geojson")


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[asv\nspeed = 1", "line 1"),
        ("[asv]\nspeed = nan", "asv.speed"),
        ("[sim]\nmax_tme = 3.0", "max_tme"),
    ],
)
def test_bad_toml(tmp_path: os.PathLike[str], text: str, needle: str) -> None:
    path = os.path.join(os.fspath(tmp_path), "s.toml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    with pytest.raises(ValueError) as info:
        make_world(path)
    assert needle in str(info.value)


@pytest.mark.parametrize(
    ("name", "text", "needle"),
    [
        ("bad.geojson", "{not json", "GeoJSON"),
        ("point.geojson", '{"type": "Point", "coordinates": [1, 2]}', "geometry.type"),
        ("bad.csv", "bank,x,y\nleft,0,zero\n", "row 2 y"),
        ("cols.csv", "side,x,y\nleft,0,0\n", "bank"),
    ],
)
def test_bad_bank_files(tmp_path: os.PathLike[str], name: str, text: str, needle: str) -> None:
    path = os.path.join(os.fspath(tmp_path), name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    load = River.from_geojson if name.endswith(".geojson") else River.from_csv
    with pytest.raises(ValueError) as info:
        load(path)
    assert needle in str(info.value)


def test_bad_generator_arguments() -> None:
    with pytest.raises(ValueError, match="wiggle"):
        River.generate(wiggle=3)
    with pytest.raises(ValueError, match="width_min"):
        River.generate(width_min=-1.0)
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        River.from_banks(np.zeros((5, 3)), np.zeros((5, 2)))


def test_bad_steps_lose_nothing() -> None:
    world = World("paper-overtaking")
    world.step(0.0)
    before = world.asv_state.copy()
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError, match="heading_command"):
            world.step(bad)
    np.testing.assert_array_equal(world.asv_state, before)
    with pytest.raises(ValueError, match="gecui"):
        world.expert("gecui")
    with pytest.raises(ValueError, match="method"):
        world.run("nope")
    world.run("colreg-apf")
    with pytest.raises(ValueError, match="already ended"):
        world.step(0.0)


@pytest.mark.parametrize(("spec", "needle"), BAD_SCENARIOS)
def test_no_panic_reaches_python(spec: dict[str, object], needle: str) -> None:
    """Every bad input raises ``ValueError`` or ``TypeError`` naming the field. ``pytest.raises``
    with those types lets a ``PanicException`` (a ``BaseException``) propagate and fail the test,
    and a spec that raises nothing fails it too."""
    for build in (World, asv_gym.RiverEnv):
        with pytest.raises((ValueError, TypeError)) as info:
            build(spec)
        assert needle in str(info.value)


def test_a_physics_step_that_does_not_divide_the_control_period_names_both_fields() -> None:
    # Found by the scenario property test: only `sim.dt` was set, and the error must name it.
    spec = _core.builtin_scenario("paper-head-on")
    spec["sim"]["dt"] = 0.09375
    with pytest.raises(ValueError, match=r"sim\.control_dt.*sim\.dt"):
        World(spec)
