"""River files as users have them: RFC 7946 GeoJSON in longitude and latitude gives the same reach,
and the same episode, as the reach in metres, within the tangent-plane projection's stated error.

The degrees are made by PROJ (pyproj), an independent implementation: an azimuthal equidistant
projection centred near the source paper's river (5.1° N, 100.5° E) keeps every distance from
its centre exact on the WGS84 ellipsoid, so its metres are ground metres.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyproj
import pytest

from asv_gym import River, World

CENTRE = (100.5, 5.1)
Reach = tuple[np.ndarray, np.ndarray]
#: The smallest radius of curvature of the WGS84 ellipsoid, m (river/geodesy.rs).
RHO = 6_335_439.0


def in_degrees(points: np.ndarray) -> list[list[float]]:
    aeqd = pyproj.CRS.from_proj4(f"+proj=aeqd +lon_0={CENTRE[0]} +lat_0={CENTRE[1]} +datum=WGS84 +units=m")
    to_lon_lat = pyproj.Transformer.from_crs(aeqd, "EPSG:4326", always_xy=True)
    lon, lat = to_lon_lat.transform(points[:, 0], points[:, 1])
    degrees: list[list[float]] = np.column_stack([lon, lat]).tolist()
    return degrees


def bank_lines(left: Any, right: Any, **members: Any) -> str:
    features = [
        {"type": "Feature", "properties": {"bank": b}, "geometry": {"type": "LineString", "coordinates": c}}
        for b, c in (("left", left), ("right", right))
    ]
    return json.dumps({"type": "FeatureCollection", **members, "features": features})


@pytest.fixture
def reach() -> tuple[np.ndarray, np.ndarray]:
    """A procedural reach 1.5 km long, its bounding box centred on the origin (so that the
    tangent plane of its degrees touches the ellipsoid at the centre of the projection)."""
    river = River.generate(seed=11, length=1500.0, width_min=60.0, width_max=110.0)
    left, right = river.left_bank[::4], river.right_bank[::4]
    both = np.vstack([left, right])
    centre = (both.min(axis=0) + both.max(axis=0)) / 2
    return left - centre, right - centre


def test_a_reach_in_degrees_is_the_reach_in_metres(
    reach: tuple[np.ndarray, np.ndarray], tmp_path: Path
) -> None:
    left, right = reach
    path = tmp_path / "reach.geojson"
    path.write_text(bank_lines(in_degrees(left), in_degrees(right)))
    degrees, metres = River.from_geojson(str(path)), River.from_banks(left, right)
    d = float(np.linalg.norm(np.vstack([left, right]), axis=1).max())
    # Distances from the centre within d^3 / (6 rho^2), lengths within d^2 / (2 rho^2) of true.
    assert abs(degrees.length - metres.length) <= metres.length * d**2 / (2 * RHO**2) + 1e-6
    # The loader's plane touches at the centre of the degrees' bounding box, which lies a few
    # millimetres from PROJ's centre: the banks agree once that shift is taken out.
    shift = np.mean(degrees.left_bank - left, axis=0)
    assert np.linalg.norm(shift) < 0.01
    for got, want in ((degrees.left_bank, left), (degrees.right_bank, right)):
        np.testing.assert_allclose(got - shift, want, atol=d**3 / (6 * RHO**2) + 1e-4)


def test_the_same_episode_in_degrees_and_in_metres(
    reach: tuple[np.ndarray, np.ndarray], tmp_path: Path
) -> None:
    left, right = reach
    (tmp_path / "deg.geojson").write_text(bank_lines(in_degrees(left), in_degrees(right)))
    (tmp_path / "m.geojson").write_text(bank_lines(left.tolist(), right.tolist()))
    runs = []
    for river in (
        {"kind": "geojson", "path": str(tmp_path / "deg.geojson")},
        {"kind": "geojson", "path": str(tmp_path / "m.geojson"), "crs": "planar"},
    ):
        world = World(
            {
                "river": river,
                "current": {"max_speed": 0.4},
                "asv": {"station": 20.0},
                "obstacles": [{"station": 500.0, "offset": -3.0, "radius": 5.0}],
                "targets": [{"station": 1100.0, "direction": "upstream", "speed": 1.5}],
                "sim": {"max_time": 600.0, "record": True},
            }
        )
        world.run("colreg-apf")
        runs.append(world)
    deg, m = runs
    assert deg.end_reason == m.end_reason
    td, tm = deg.trajectory(), m.trajectory()
    assert td is not None and tm is not None and td["time"].shape == tm["time"].shape
    # The same manoeuvres to a millimetre in the river frame (station, offset).
    np.testing.assert_allclose(td["asv_frame"][:, :2], tm["asv_frame"][:, :2], atol=1e-3)
    verdicts = [
        {k: v for k, v in e.items() if k.startswith("rule_") or k == "fault"} for e in deg.encounters()
    ]
    assert verdicts == [
        {k: v for k, v in e.items() if k.startswith("rule_") or k == "fault"} for e in m.encounters()
    ]


def test_degrees_read_as_metres_and_metres_read_as_degrees_are_refused(reach: Reach, tmp_path: Path) -> None:
    left, right = reach
    path = tmp_path / "deg.geojson"
    path.write_text(bank_lines(in_degrees(left), in_degrees(right)))
    with pytest.raises(ValueError, match=r"at least 10 m \(are these degrees"):
        River.from_geojson(str(path), crs="planar")
    path.write_text(bank_lines(left.tolist(), right.tolist()))
    with pytest.raises(ValueError, match="not a longitude and latitude"):
        River.from_geojson(str(path))
    # A `crs` member naming a projected CRS (the 2008 GeoJSON form) says metres.
    crs = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32647"}}
    path.write_text(bank_lines(left.tolist(), right.tolist(), crs=crs))
    assert River.from_geojson(str(path)).length == pytest.approx(River.from_banks(left, right).length)
