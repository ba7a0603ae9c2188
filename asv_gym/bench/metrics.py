"""The benchmark's metrics: their table (name, kind, the better direction, how each is computed
from the episodes' records), and one policy × family's result."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asv_gym.bench.stats import Interval, clustered_bootstrap, clustered_rate, mean, median, p5, wilson
from asv_gym.suites import Family


@dataclass(frozen=True)
class Metric:
    """One reported metric: a ``rate`` (successes over units, Wilson interval) or a ``stat`` of
    per-unit values (seeded bootstrap interval), and which direction is better (what a
    regression check looks for; ``None``: no direction). ``graded`` marks a stat whose every
    value lies in [0, 1] (the graded rule scores and the progress)."""

    name: str
    kind: str
    better: str | None
    stat: Callable[[np.ndarray], float] | None = None
    graded: bool = False

    @property
    def unit(self) -> bool:
        """Whether every value lies in [0, 1] (a rate or a graded stat), so that an interval
        formed from its values can be kept there."""
        return self.kind == "rate" or self.graded


#: Every metric of a summary, in table order; their names are the JSON and CSV keys. The rule
#: scores are the shares of encounters where the rule applies whose verdict (computed in the core,
#: :mod:`asv_gym` README "Rule scores") is kept.
METRICS: tuple[Metric, ...] = (
    Metric("collision_rate", "rate", "lower"),
    Metric("collision_own_fault_rate", "rate", "lower"),
    Metric("collision_shared_fault_rate", "rate", "lower"),
    Metric("collision_other_fault_rate", "rate", "lower"),
    Metric("grounding_rate", "rate", "lower"),
    Metric("near_miss_rate", "rate", "lower"),
    Metric("starboard_share", "rate", "higher"),
    Metric("judged_share", "rate", None),
    Metric("rule_14", "rate", "higher"),
    Metric("rule_13", "rate", "higher"),
    Metric("rule_17", "rate", "higher"),
    Metric("rule_15", "rate", "higher"),
    Metric("rule_2b", "rate", "higher"),
    Metric("rule_9", "stat", "higher", mean, graded=True),
    Metric("rule_8_score", "stat", "higher", mean, graded=True),
    Metric("rule_8_lead_s", "stat", "higher", median),
    Metric("cpa_median_m", "stat", "higher", median),
    Metric("cpa_p5_m", "stat", "higher", p5),
    Metric("rms_offset_m", "stat", "lower", mean),
    Metric("progress", "stat", "higher", mean, graded=True),
    Metric("time_s", "stat", None, mean),
    Metric("mean_return", "stat", "higher", mean),
)
#: The metrics by name.
METRIC = {m.name: m for m in METRICS}
#: The rules an encounter's verdicts judge, as its record's keys.
RULES = ("rule_14", "rule_13", "rule_17", "rule_15", "rule_2b")


def moment(metrics: dict[str, Any]) -> float:
    """The moment of an episode worth a still, s: its collision or grounding; else the CPA of
    its first broken encounter, else of its closest decided encounter; else its end."""
    if metrics["collision"] or metrics["grounding"]:
        return float(metrics["time_s"])
    decided = [e for e in metrics["encounters"] if e["decided"]]
    broken = [e for e in decided if any(e.get(r) is False for r in RULES)]
    for chosen in (broken, sorted(decided, key=lambda e: e["min_distance_m"])):
        if chosen:
            return float(min(chosen[0]["cpa_time_s"], metrics["time_s"]))
    return float(metrics["time_s"])


@dataclass
class Sample:
    """One episode kept for plotting: its track, banks and obstacles."""

    seed: int
    trail: np.ndarray
    left: np.ndarray
    right: np.ndarray
    obstacles: np.ndarray
    end_reason: str


@dataclass
class FamilyResult:
    policy: str
    family: str
    seeds: list[int]
    episodes: list[dict[str, Any]]
    samples: list[Sample] = field(default_factory=list)
    _summary: dict[str, Interval | int] | None = field(default=None, init=False, repr=False, compare=False)

    def encounters(self) -> list[dict[str, Any]]:
        """The decided encounters."""
        return [e for e, _ in self.encounters_with_river()]

    def encounters_with_river(self) -> list[tuple[dict[str, Any], Any]]:
        """The decided encounters (see docs/rules.md), each with its episode's
        cluster (:func:`cluster_of`)."""
        return [
            (e, cluster_of(ep))
            for ep in self.episodes
            for e in ep["encounters"]
            if e["decided"] and e.get("complete", True)
        ]

    def failures(self) -> list[dict[str, Any]]:
        """Every episode that collided, grounded or broke a rule, as what reruns it (its seed)
        and what went wrong: ``what`` (``collision``, ``grounding``, ``rule_14 broken`` …, with
        the obstacle or ship), ``moment_s`` (the collision or grounding, else the first broken
        encounter's CPA), the end reason and the steps."""
        out = []
        for ep in self.episodes:
            what: list[str] = [k for k in ("collision", "grounding") if ep[k]]
            what += [
                f"{r} broken ({e['obstacle']})" for e in ep["encounters"] for r in RULES if e.get(r) is False
            ]
            if what:
                out.append(
                    {
                        "seed": ep.get("seed"),
                        "what": what,
                        "moment_s": moment(ep),
                        "end_reason": ep["end_reason"],
                        "steps": ep["steps"],
                    }
                )
        return out

    def data(self) -> dict[str, dict[str, Any]]:
        """What each metric is computed from: ``{"successes", "n", "hits"}`` for a rate,
        ``{"values"}`` (one per episode or per encounter) for a statistic, each with the
        ``clusters`` (river seeds) of its units. Stored in the JSON results, so that a later run
        can test itself against them (:mod:`asv_gym.gate`)."""
        eps = self.episodes
        rivers = [cluster_of(ep) for ep in eps]
        enc = self.encounters_with_river()

        def rate(hits: list[bool], clusters: list[Any]) -> dict[str, Any]:
            return {"successes": sum(hits), "n": len(hits), "hits": hits, "clusters": clusters}

        def stat(values: list[float], clusters: list[Any]) -> dict[str, Any]:
            return {"values": values, "clusters": clusters}

        def verdict(rule: str) -> dict[str, Any]:
            applies = [(bool(e[rule]), r) for e, r in enc if e.get(rule) is not None]
            return rate([v for v, _ in applies], [r for _, r in applies])

        def fault(ep: dict[str, Any]) -> str | None:
            """Whose fault the episode's collision was: the colliding encounter's (the ASV's
            own where it has none, as with a bank)."""
            if not ep["collision"]:
                return None
            faults = {e.get("fault") for e in ep["encounters"]} - {None}
            return next((f for f in ("own", "shared", "other") if f in faults), "own")

        # CPA over the encounters without a collision (a collision's "gap" is an overlap) that
        # reached it (one cut off by the ASV's own crash has no CPA).
        clear = [
            (float(e["min_distance_m"]), r)
            for e, r in enc
            if e["min_distance_m"] > 0 and not e.get("cut_off")
        ]
        gaps = stat([g for g, _ in clear], [r for _, r in clear])
        decided = [(e, cluster_of(ep)) for ep in eps for e in ep["encounters"] if e["decided"]]
        give_way = [(e, r) for e, r in enc if e.get("action_lead_s") is not None]
        rule_8 = [(float(e["rule_8"]), r) for e, r in enc if e.get("rule_8") is not None]
        with_rule_9 = [
            (float(ep["rule_9"]), r)
            for ep, r in zip(eps, rivers, strict=True)
            if ep.get("rule_9") is not None
        ]
        values: dict[str, dict[str, Any]] = {
            "collision_rate": rate([bool(e["collision"]) for e in eps], rivers),
            # The headline own-fault rate counts a shared fault too (the ASV failed a duty).
            "collision_own_fault_rate": rate([fault(e) in ("own", "shared") for e in eps], rivers),
            "collision_shared_fault_rate": rate([fault(e) == "shared" for e in eps], rivers),
            "collision_other_fault_rate": rate([fault(e) == "other" for e in eps], rivers),
            "grounding_rate": rate([bool(e["grounding"]) for e in eps], rivers),
            "near_miss_rate": rate([e["near_miss_steps"] > 0 for e in eps], rivers),
            "starboard_share": rate([e["evaded_to"] == "starboard" for e, _ in enc], [r for _, r in enc]),
            # The decided encounters whose verdicts count: an encounter the end of the reach or
            # the time limit cut off before its CPA is not judged (one the ASV's crash cut off is).
            "judged_share": rate(
                [bool(e.get("complete", True)) for e, _ in decided], [c for _, c in decided]
            ),
            "rule_14": verdict("rule_14"),
            "rule_13": verdict("rule_13"),
            "rule_17": verdict("rule_17"),
            "rule_15": verdict("rule_15"),
            "rule_2b": verdict("rule_2b"),
            "rule_9": stat([v for v, _ in with_rule_9], [r for _, r in with_rule_9]),
            "rule_8_score": stat([v for v, _ in rule_8], [r for _, r in rule_8]),
            "rule_8_lead_s": stat([float(e["action_lead_s"]) for e, _ in give_way], [r for _, r in give_way]),
            "cpa_median_m": gaps,
            "cpa_p5_m": gaps,
            "rms_offset_m": stat([float(e["rms_offset_m"]) for e in eps], rivers),
            "progress": stat([float(e["progress"]) for e in eps], rivers),
            "time_s": stat([float(e["time_s"]) for e in eps], rivers),
            "mean_return": stat([float(e["return"]) for e in eps], rivers),
        }
        assert list(values) == [m.name for m in METRICS]
        return values

    def summary(self) -> dict[str, Interval | int]:
        """Every metric with its interval (computed once: the bootstraps are most of a
        benchmark's cost after the stepping)."""
        if self._summary is not None:
            return self._summary
        out: dict[str, Interval | int] = {
            "episodes": len(self.episodes),
            "encounters": len(self.encounters()),
        }
        for name, d in self.data().items():
            out[name] = interval(METRIC[name], d)
        self._summary = out
        return out


def cluster_of(episode: dict[str, Any]) -> Any:
    """The cluster an episode's units belong to: the label :func:`run_family` gives it
    (:func:`cluster_label`), else its river's generator seed."""
    return episode.get("cluster", episode.get("river", episode.get("river_seed")))


def river_label(family: Family, river_seed: int | None) -> str:
    """A label naming one river: its fixed source, or its generator settings and seed (two
    families on the same seed but other settings have other rivers)."""
    if family.scenario != "random":
        return family.scenario
    fixed = family.params.get("fixed_river")
    key = (
        {"fixed": fixed}
        if fixed is not None
        else {"river": family.params.get("river", {}), "seed": river_seed}
    )
    return json.dumps(key, sort_keys=True)


def cluster_label(family: Family, river_seed: int | None, episode_seed: int) -> str:
    """The cluster of an episode: its river (:func:`river_label`) where the family draws its
    rivers, since episodes on one river are not independent; the episode itself where every
    episode sails one fixed river or scenario, since one cluster would give no design effect to
    estimate, and an episode's encounters are not independent either."""
    label = river_label(family, river_seed)
    if family.scenario == "random" and family.params.get("fixed_river") is None:
        return label
    return json.dumps({"river": label, "episode": episode_seed}, sort_keys=True)


def interval(metric: Metric, data: dict[str, Any]) -> Interval:
    """The metric's point estimate and 95 % interval from its data (see :meth:`FamilyResult.data`),
    clustered by river where the units carry their rivers."""
    clusters = data.get("clusters", [])
    if metric.kind == "rate":
        if "hits" not in data:
            return wilson(int(data["successes"]), int(data["n"]))
        return clustered_rate(data["hits"], clusters)
    assert metric.stat is not None
    return clustered_bootstrap(data["values"], clusters, metric.stat)
