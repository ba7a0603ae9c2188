"""The benchmark harness: metrics on hand-made episodes, determinism, the CLI."""

from __future__ import annotations

import importlib.util
import json
import os
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from asv_gym import World, bench, cli, policies, suites
from tests.records import encounter, episode


def summary(*eps: dict[str, Any]) -> dict[str, Any]:
    return bench.FamilyResult("p", "f", list(range(len(eps))), list(eps)).summary()


def test_a_pass_to_port_lowers_the_starboard_share() -> None:
    s = summary(
        episode(encounters=[encounter("static", "starboard", 9.0)]),
        episode(encounters=[encounter("static", "port", 12.0)]),
        episode(encounters=[encounter("static", "port", 30.0, decided=False)]),  # never an encounter
    )
    assert s["encounters"] == 2
    assert s["starboard_share"].value == 0.5
    assert s["cpa_median_m"].value == pytest.approx(10.5)


def test_a_collision_and_a_grounding_are_counted_apart() -> None:
    s = summary(
        episode(collision=True, end_reason="collision"),
        episode(grounding=True, end_reason="grounding"),
        episode(),
        episode(),
    )
    assert s["collision_rate"].value == 0.25 and s["grounding_rate"].value == 0.25
    lo, hi = s["collision_rate"].lo, s["collision_rate"].hi
    assert lo is not None and hi is not None and 0.0 < lo < 0.25 < hi < 1.0


def test_a_near_miss_is_an_episode_with_a_gap_under_d0() -> None:
    s = summary(episode(near_miss_steps=3), episode(), episode(), episode())
    assert s["near_miss_rate"].value == 0.25


def test_rule_scores_count_only_the_encounters_where_the_rule_applies() -> None:
    s = summary(
        episode(encounters=[encounter("head-on", "starboard", 12.0, rule_14=True)]),
        episode(
            encounters=[
                encounter("head-on", "port", 12.0, rule_14=False),
                encounter("static", "starboard", 8.0),
                encounter("overtaken", "port", 9.0, rule_17=True),
            ]
        ),
    )
    assert s["rule_14"].value == 0.5 and s["rule_17"].value == 1.0
    assert s["rule_15"].value is None  # no crossing: no score, not a pass
    # The paper's eq. 10 convention, apart from the rules: two of four evaded to starboard.
    assert s["starboard_share"].value == 0.5


def test_collisions_split_by_fault_and_cpa_leaves_them_out() -> None:
    s = summary(
        episode(
            collision=True, encounters=[encounter("overtaken", "port", -0.1, rule_17=False, fault="other")]
        ),
        episode(collision=True, encounters=[encounter("head-on", "port", -0.2, rule_14=False, fault="own")]),
        episode(
            collision=True, encounters=[encounter("crossing", "port", -0.3, rule_15=False, fault="shared")]
        ),
        # Two collisions on one step: the worse fault counts; a bank or a collision with no
        # fault recorded is the ASV's own.
        episode(
            collision=True,
            encounters=[
                encounter("overtaken", "port", -0.1, rule_17=False, fault="other"),
                encounter("crossing", "port", -0.1, rule_15=False, fault="shared"),
            ],
        ),
        episode(collision=True),
        episode(encounters=[encounter("static", "starboard", 6.0)]),
        # Cut off by a crash 80 m before its CPA: judged, but no CPA distance.
        episode(encounters=[{**encounter("head-on", "port", 80.0, rule_14=False), "cut_off": True}]),
        episode(),
    )
    assert s["collision_rate"].value == 5 / 8
    # The headline own-fault rate counts a shared fault: the ASV failed a duty there too.
    assert s["collision_own_fault_rate"].value == 4 / 8
    assert s["collision_shared_fault_rate"].value == 2 / 8
    assert s["collision_other_fault_rate"].value == 1 / 8
    assert s["cpa_median_m"].value == 6.0 and s["cpa_p5_m"].value == 6.0  # the overlaps are not distances


def test_rule_9_and_rule_8_are_averaged_over_the_episodes_and_encounters_that_have_them() -> None:
    s = summary(
        episode(
            rule_9=0.0, encounters=[encounter("head-on", "starboard", 9.0, rule_14=True, action_lead_s=40.0)]
        ),
        episode(
            rule_9=1.0, encounters=[encounter("static", "starboard", 9.0, action_lead_s=20.0, rule_8=0.5)]
        ),
        episode(rule_9=None, encounters=[encounter("head-on", "starboard", 9.0, rule_8=0.0)]),
    )
    assert s["rule_9"].value == 0.5
    assert s["rule_8_lead_s"].value == 30.0
    # The graded score counts an encounter with no action (0) and leaves out one without a
    # score (no risk of collision, or a stand-on vessel).
    assert s["rule_8_score"].value == 0.25


def test_the_simulator_reports_the_hand_made_geometries() -> None:
    """End to end: an obstacle 4 m to starboard of a straight run is passed to port (balance
    control does not avoid), with a near miss; one dead ahead is hit."""
    river = {"kind": "banks", "left": [[0.0, 60.0], [2000.0, 60.0]], "right": [[0.0, -60.0], [2000.0, -60.0]]}
    base = {"river": river, "asv": {"position": [10.0, 0.0], "heading_deg": 0.0}, "sim": {"max_time": 300.0}}
    passed = World({**base, "obstacles": [{"position": [300.0, -7.0], "radius": 2.0}]})
    assert passed.run("balance") == "time-limit"
    (e,) = passed.encounters()
    assert e["evaded_to"] == "port" and e["min_distance_m"] == pytest.approx(3.0, abs=0.01)
    hit = World({**base, "obstacles": [{"position": [300.0, 0.0], "radius": 2.0}]})
    assert hit.run("balance") == "collision" and hit.collided_with == {"kind": "static", "index": 0}
    # The COLREGs rule evades the same obstacle to starboard, outside d_0.
    avoided = World({**base, "obstacles": [{"position": [300.0, 0.0], "radius": 2.0}]})
    assert avoided.run("colreg-apf") == "time-limit"
    (e,) = avoided.encounters()
    assert e["evaded_to"] == "starboard" and e["min_distance_m"] >= 5.0


def test_same_command_same_numbers() -> None:
    suite = suites.get_suite("quick")
    chosen = [policies.make_policy("colreg-apf"), policies.make_policy("random", seed=1)]
    a = bench.to_json(suite, bench.run_suite(chosen, suite, episodes=2, progress=False))
    chosen = [policies.make_policy("colreg-apf"), policies.make_policy("random", seed=1)]
    b = bench.to_json(suite, bench.run_suite(chosen, suite, episodes=2, progress=False))
    assert a == b
    assert a["suite"] == "quick" and len(a["results"]) == 2 * len(suite.families)


def test_a_familys_numbers_do_not_depend_on_the_families_run_before_it() -> None:
    # What lets a sweep run families anywhere, in any order (asv_gym.cluster): the random
    # policy restarts its generator for each family.
    suite = suites.get_suite("quick")
    last = replace(suite, families=suite.families[-1:])
    run = lambda s: bench.to_json(  # noqa: E731
        s, bench.run_suite([policies.make_policy("random", seed=3)], s, episodes=3, progress=False)
    )
    assert run(suite)["results"][-1] == run(last)["results"][0]


def test_benchmark_ray_without_the_ray_extra_names_the_argument(capsys) -> None:
    if importlib.util.find_spec("ray") is not None:
        pytest.skip("ray is installed here; tests_ray/ covers --ray")
    with pytest.raises(SystemExit) as e:
        cli.main(["benchmark", "--ray", "local", "--episodes", "1", "--quiet"])
    assert e.value.code == 2
    assert "argument --ray: needs the ray extra" in capsys.readouterr().err


def test_suite_seeds_are_fixed_by_id_version_and_family() -> None:
    std = suites.get_suite("standard")
    fam = std.families[0]
    assert std.seeds(fam, 3) == std.seeds(fam, 3)
    assert std.seeds(fam, 3) != std.seeds(std.families[1], 3)
    assert {f.name for f in std.families} >= {"static", "head-on+current", "overtaken", "mixed", "tight"}
    with pytest.raises(ValueError, match="quick"):
        suites.get_suite("nope")


def test_tight_family_leaves_no_starboard_passage() -> None:
    from asv_gym.vector import RiverVectorEnv

    tight = next(f for f in suites.get_suite("standard").families if f.name == "tight")
    env = RiverVectorEnv(4, **tight.params)
    env.reset(seed=0)
    blocked = 0
    for i in range(4):
        river = env.river_of(i)
        _, right, obstacles = env.scene(i)
        for x, y, r in obstacles:
            gap = np.min(np.hypot(right[:, 0] - x, right[:, 1] - y)) - r
            _, offset, _, _, _ = river.frame(x, y)
            # A narrow starboard gap, and the shoal reaches past the centreline.
            assert gap < 7.0 and offset + r > 2.5
            blocked += 1
    assert blocked >= 4


def test_callables_and_unknown_policies() -> None:
    pol = policies.make_policy(lambda obs: np.zeros((len(obs), 1)))
    suite = suites.get_suite("quick")
    (res,) = [bench.run_family(pol, suite, suite.families[0], episodes=2, max_steps=30)]
    assert len(res.episodes) == 2 and all(e["steps"] <= 30 for e in res.episodes)
    with pytest.raises(ValueError, match="sb3:PATH"):
        policies.make_policy("clever")
    with pytest.raises(FileNotFoundError):
        policies.make_policy("sb3:/nonexistent/model.zip")


def test_benchmark_cli_writes_json_csv_and_figures(
    tmp_path: os.PathLike[str], capsys: pytest.CaptureFixture[str]
) -> None:
    out = os.path.join(os.fspath(tmp_path), "bench")
    code = cli.main(
        ["benchmark", "--suite", "quick", "--policy", "colreg-apf", "--episodes", "2", "--json", "--out", out]
    )
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    row = doc["results"][0]
    for key in ("episodes", "collision_rate", "starboard_share", "cpa_p5_m", "rms_offset_m", "mean_return"):
        assert key in row
    assert set(row["collision_rate"]) == {"value", "lo", "hi"}
    assert {"results.json", "results.csv", "rates.png"} <= set(os.listdir(out))
