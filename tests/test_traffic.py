"""Traffic in the benchmark suites: every family says which traffic it has, ferries cross, and
target ships that keep the rules give way where the rules make them the give-way vessel."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import pytest

from asv_gym import bench, policies, suites


def family(name: str) -> suites.Family:
    return next(f for f in suites.get_suite("standard").families if f.name == name)


def test_every_family_says_its_traffic() -> None:
    for suite_id in ("standard", "quick"):
        for f in suites.get_suite(suite_id).families:
            assert f.traffic, f.name
    assert family("static").traffic == "1-3 static obstacles"
    assert family("crossing").traffic == "1 target ship (crossing), ignoring the rules"
    assert family("crossing+yielding").traffic == "1 target ship (crossing), keeping the rules"
    assert "50% keeping the rules" in family("mixed").traffic


def run(name: str, policy: str, episodes: int) -> list[dict[str, Any]]:
    suite = suites.get_suite("standard")
    sub = replace(suite, families=(family(name),))
    (result,) = bench.run_suite([policies.make_policy(policy)], sub, episodes=episodes, progress=False)
    return result.episodes


@pytest.mark.parametrize("conduct", ["crossing", "crossing+yielding"])
def test_ferries_cross_from_either_bank_and_are_judged_under_rule_15(conduct: str) -> None:
    episodes = run(conduct, "balance", 16)
    crossings = [e for ep in episodes for e in ep["encounters"] if e["complete"]]
    assert len(crossings) >= 12
    assert all(e["encounter"] == "crossing" and e["rule_15"] is not None for e in crossings)
    sides = {e["give_way"] for e in crossings}
    assert sides == {True, False}, "ferries from both banks"


def stood_on(episodes: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [e for ep in episodes for e in ep["encounters"] if e["complete"] and e["give_way"] is False]


def test_a_ferry_that_keeps_the_rules_gives_way_to_an_asv_standing_on() -> None:
    # Balance control ignores the ferry: it stands on whichever side the ferry comes from. Over
    # the family's 50 episodes, encounters where the ASV stands on, some on a bend, where a ferry
    # bound for the ASV's track can lie off the straight line along its course (in standard v8,
    # seed 1654498233's ferry stood on too and ran the ASV down, until the give-way test read
    # the river frame), and some where the ferry is far ahead and must hold off the track rather
    # than steer for the ASV's stern across its bow.
    episodes = run("crossing+yielding", "balance", 50)
    kept = stood_on(episodes)
    assert len(kept) >= 15
    assert all(e["min_distance_m"] >= 10.0 and e["rule_15"] for e in kept)
    # Ferries that ignore the rules run it down. It stood on lawfully but never acted in
    # extremis (Rule 17(b)), so the fault is shared.
    rammed = [
        e
        for ep in run("crossing", "balance", 16)
        for e in ep["encounters"]
        if e["give_way"] is False and e["min_distance_m"] <= 0.0
    ]
    assert rammed and all(e["fault"] == "shared" and e["rule_15"] is False for e in rammed)
    assert all(e["extremis_at_s"] is not None for e in rammed)


def test_an_overtaker_that_keeps_the_rules_passes_clear() -> None:
    overtaken = [e for ep in run("overtaken+yielding", "balance", 12) for e in ep["encounters"]]
    assert len(overtaken) >= 10
    assert all(e["complete"] and e["min_distance_m"] >= 10.0 and e["rule_17"] for e in overtaken)


def test_a_stand_on_asv_that_never_acts_shares_the_fault_of_being_run_down() -> None:
    """Rule 17(b): balance control stands on for overtakers that ignore the rules and never acts
    in extremis, so the collisions are never the other vessel's fault alone."""
    episodes = run("overtaken", "balance", 24)
    collided = [ep for ep in episodes if ep["collision"]]
    assert len(collided) >= 6, len(collided)
    faults = [e["fault"] for ep in collided for e in ep["encounters"] if e["fault"]]
    assert faults and all(f in ("own", "shared") for f in faults), faults
    s = bench.FamilyResult("balance", "overtaken", list(range(len(episodes))), episodes).summary()
    own, shared, other = (
        s[k]
        for k in ("collision_own_fault_rate", "collision_shared_fault_rate", "collision_other_fault_rate")
    )
    assert isinstance(own, bench.Interval) and isinstance(shared, bench.Interval)
    assert isinstance(other, bench.Interval) and other.value == 0.0
    assert own.value == s["collision_rate"].value and shared.value is not None and shared.value > 0.0
