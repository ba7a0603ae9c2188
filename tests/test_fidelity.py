"""The fidelity contract (docs/design.md §8), on a sample small enough for CI: against a
reference whose physics step is fifty times finer (0.01 s, and everything the default step does
once per control period done at every physics step), the default step keeps trajectories within
0.25 m RMS over 300 s and CPA gaps within 0.1 m, with the same endings, on the paper scenarios
and on episodes of every family of ``quick``. ``python -m benchmarks.fidelity`` runs the whole study."""

from __future__ import annotations

import numpy as np
import pytest

import asv_gym
from asv_gym import suites
from benchmarks import fidelity

RMS_M, CPA_M = fidelity.RMS_M, fidelity.CPA_M


@pytest.mark.parametrize("scenario", ["paper-overtaking", "paper-head-on"])
def test_the_paper_runs_hold_the_contract(scenario: str) -> None:
    runs = []
    for dt in (fidelity.DEFAULT, fidelity.REFERENCE):
        fine = dt == fidelity.REFERENCE
        world = asv_gym.make_world(scenario, sim__dt=dt, sim__check_every_physics_step=fine, sim__record=True)
        world.run("colreg-apf")
        trajectory = world.trajectory()
        assert trajectory is not None
        # One sample per second, the recorded instant nearest to it.
        at = [int(np.argmin(np.abs(trajectory["time"] - t))) for t in range(fidelity.HORIZON)]
        runs.append((trajectory["asv"][at, :2], world.encounters(), world.end_reason))
    (a, ea, end_a), (b, eb, end_b) = runs
    assert end_a == end_b and [e["obstacle"] for e in ea] == [e["obstacle"] for e in eb] and ea
    assert fidelity.compare_tracks(a, b) < RMS_M
    gaps = [abs(x["min_distance_m"] - y["min_distance_m"]) for x, y in zip(ea, eb, strict=True)]
    assert max(gaps) < CPA_M, gaps


def test_episodes_of_every_quick_family_hold_the_contract() -> None:
    suite = suites.get_suite("quick")
    for family in suite.families:
        for seed in suite.seeds(family, 3):
            (ta, ma), (tb, mb) = (
                fidelity.track(family, suite, seed, dt) for dt in (fidelity.DEFAULT, fidelity.REFERENCE)
            )
            assert ma["end_reason"] == mb["end_reason"] and len(ta) == len(tb), (family.name, seed)
            assert fidelity.decided(ma) == fidelity.decided(mb), (family.name, seed)
            assert fidelity.compare_tracks(ta, tb) < RMS_M, (family.name, seed)
            assert all(d < CPA_M for d in fidelity.cpa_differences(ma, mb)), (family.name, seed)


@pytest.mark.parametrize(("family", "seed"), [("dense+current", 1776620219), ("fast-current", 3953524193)])
def test_a_current_is_taken_at_the_step_s_middle(family: str, seed: int) -> None:
    # Two episodes of standard v7 whose tracks parted from the reference's by 0.70 and 0.31 m
    # RMS over 300 s while each physics step held the current found at its start (a first-order
    # rule: 0.21 and 0.01 m at 0.25 s): with the current at the step's middle, a second-order
    # rule, they keep within 0.05 m.
    suite = suites.get_suite("standard")
    (chosen,) = [f for f in suite.families if f.name == family]
    (ta, ma), (tb, mb) = (
        fidelity.track(chosen, suite, seed, dt) for dt in (fidelity.DEFAULT, fidelity.REFERENCE)
    )
    assert ma["end_reason"] == mb["end_reason"] and len(ta) == len(tb) == fidelity.HORIZON + 1
    assert fidelity.compare_tracks(ta, tb) < 0.05


def weave(world: asv_gym.World) -> np.ndarray:
    """Sixty seconds of weaving about the expert's heading; the final x, y, heading."""
    for k in range(60):
        world.step(world.expert("colreg-apf")["heading_command"] + 0.3 * np.sin(k / 5))
    return np.asarray(world.asv_state[:3])


def test_the_autopilot_samples_at_its_own_rate_whatever_the_physics_step() -> None:
    # With a 0.01 s physics step the demand is held for ten steps: a finer step integrates the
    # same digital controller, so the two runs part only by the integration's error.
    a = weave(asv_gym.make_world("paper-head-on", sim__dt=0.1))
    b = weave(asv_gym.make_world("paper-head-on", sim__dt=0.01))
    assert np.abs(a - b).max() < 1e-6
    spec = asv_gym.load_scenario("paper-head-on")
    spec["asv"]["autopilot"] = {"period": 0.2}
    slow = weave(asv_gym.World({**spec, "sim": {**spec["sim"], "dt": 0.01}}))
    assert np.abs(slow[:2] - b[:2]).max() > 0.01, "the period is the vessel's, and it matters"
