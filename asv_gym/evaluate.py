"""The benchmark harness: run policies over a suite's families and aggregate the metrics.

Each family runs all its episodes at once in a :class:`asv_gym.vector.RiverVectorEnv` (one
environment per episode, seeded by the suite), and each environment's first episode is kept.
Per policy and family the harness reports, with 95 % intervals clustered by river (episodes on
one river are not independent): Wilson intervals with the cluster design's effective sample size
for rates, a seeded bootstrap over whole rivers for means and quantiles:

- safety: collision rate (split by fault: own, shared, other's; the own-fault rate counts a
  shared fault too), grounding rate, near-miss rate (episodes with a gap
  under ``d_0``), CPA distance (median and 5th percentile over encounters without a collision);
- COLREGs: the per-rule scores (Rules 14, 13, 17, 15, 2(b): shares of the encounters where the
  rule applies whose verdict is kept; Rule 9: the mean graded score of the free steps; Rule 8:
  the mean graded score, and the median lead time of the first evasive action), and apart from
  the rules the paper's eq. 10 convention, the share of encounters evaded to starboard;
- tracking and efficiency: RMS lane offset, progress, time, episode return.

"Encounters" are the obstacles and ships whose encounter was decided: they came within the
planner's influence range, or would have met the ASV within two minutes on overlapping tracks.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asv_gym import _core
from asv_gym.env import TASK_DEFAULTS
from asv_gym.policies import Policy
from asv_gym.suites import Family, Suite
from asv_gym.vector import RiverVectorEnv

Z95 = 1.959963984540054


@dataclass
class Interval:
    value: float | None
    lo: float | None
    hi: float | None

    def as_dict(self) -> dict[str, float | None]:
        return {"value": self.value, "lo": self.lo, "hi": self.hi}

    def fmt(self, spec: str = ".2f") -> str:
        if self.value is None:
            return "-"
        if self.lo is None or self.hi is None:
            return format(self.value, spec)
        return f"{format(self.value, spec)} [{format(self.lo, spec)}, {format(self.hi, spec)}]"


def wilson(successes: int, n: float, p: float | None = None) -> Interval:
    """Wilson score interval of a rate of ``successes`` in ``n`` (``n`` may be an effective sample
    size below the count, with the rate ``p`` given)."""
    if n == 0:
        return Interval(None, None, None)
    p = successes / n if p is None else p
    denom = 1 + Z95**2 / n
    centre = (p + Z95**2 / (2 * n)) / denom
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / denom
    return Interval(p, min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)))


def bootstrap(
    values: Sequence[float], stat: Callable[[np.ndarray], float], resamples: int = 1000
) -> Interval:
    """Seeded percentile bootstrap of ``stat`` (the same data give the same interval)."""
    x = np.asarray(values, dtype=np.float64)
    if len(x) == 0:
        return Interval(None, None, None)
    value = float(stat(x))
    if len(x) == 1:
        return Interval(value, None, None)
    rng = np.random.default_rng(0)
    stats = [float(stat(x[rng.integers(0, len(x), len(x))])) for _ in range(resamples)]
    lo, hi = np.percentile(stats, [2.5, 97.5])
    return Interval(value, float(lo), float(hi))


def _cluster_index(clusters: Sequence[Any]) -> list[np.ndarray] | None:
    """Indices of the units of each cluster, or ``None`` when there are fewer than two clusters
    (or the units carry no cluster)."""
    if not clusters or any(c is None for c in clusters):
        return None
    groups: dict[Any, list[int]] = {}
    for i, c in enumerate(clusters):
        groups.setdefault(c, []).append(i)
    return [np.asarray(g) for g in groups.values()] if len(groups) > 1 else None


def _cluster_resample(groups: list[np.ndarray], rng: np.random.Generator) -> np.ndarray:
    """Unit indices of one bootstrap resample of whole clusters."""
    picked = rng.integers(0, len(groups), len(groups))
    return np.concatenate([groups[k] for k in picked])


def clustered_rate(hits: Sequence[bool], clusters: Sequence[Any], resamples: int = 1000) -> Interval:
    """A rate's Wilson interval with the effective sample size of a cluster design: episodes on
    one river are not independent, so the count is divided by the design effect, the variance of
    a seeded bootstrap over whole clusters (rivers) over the variance of independent units (at
    least 1). For a rate of 0 or 1 the effective size is the number of clusters; without two
    clusters it is the plain Wilson interval."""
    x = np.asarray(hits, dtype=np.float64)
    n, k = len(x), int(x.sum())
    groups = _cluster_index(clusters)
    if groups is None:
        return wilson(k, n)
    if k in (0, n):
        # No variance to estimate a design effect from: take the conservative effective sample
        # size, one unit per cluster.
        return wilson(k, len(groups), k / n)
    p = k / n
    rng = np.random.default_rng(0)
    boot = np.array([x[_cluster_resample(groups, rng)].mean() for _ in range(resamples)])
    deff = max(1.0, float(boot.var()) / (p * (1 - p) / n))
    return wilson(k, n / deff, p)


def clustered_bootstrap(
    values: Sequence[float],
    clusters: Sequence[Any],
    stat: Callable[[np.ndarray], float],
    resamples: int = 1000,
) -> Interval:
    """Seeded percentile bootstrap of ``stat`` resampling whole clusters (rivers); the plain
    bootstrap over units when there are not two clusters."""
    groups = _cluster_index(clusters)
    if groups is None:
        return bootstrap(values, stat, resamples)
    x = np.asarray(values, dtype=np.float64)
    rng = np.random.default_rng(0)
    stats = [float(stat(x[_cluster_resample(groups, rng)])) for _ in range(resamples)]
    lo, hi = np.percentile(stats, [2.5, 97.5])
    return Interval(float(stat(x)), float(lo), float(hi))


def mean(x: np.ndarray) -> float:
    return float(np.mean(x))


def p5(x: np.ndarray) -> float:
    return float(np.percentile(x, 5))


def median(x: np.ndarray) -> float:
    return float(np.median(x))


@dataclass(frozen=True)
class Metric:
    """One reported metric: a ``rate`` (successes over units, Wilson interval) or a ``stat`` of
    per-unit values (seeded bootstrap interval), and which direction is better (what a
    regression check looks for; ``None``: no direction)."""

    name: str
    kind: str
    better: str | None
    stat: Callable[[np.ndarray], float] | None = None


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
    Metric("rule_9", "stat", "higher", mean),
    Metric("rule_8_score", "stat", "higher", mean),
    Metric("rule_8_lead_s", "stat", "higher", median),
    Metric("cpa_median_m", "stat", "higher", median),
    Metric("cpa_p5_m", "stat", "higher", p5),
    Metric("rms_offset_m", "stat", "lower", mean),
    Metric("progress", "stat", "higher", mean),
    Metric("time_s", "stat", None, mean),
    Metric("mean_return", "stat", "higher", mean),
)
#: The metrics by name.
METRIC = {m.name: m for m in METRICS}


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
        out: dict[str, Interval | int] = {
            "episodes": len(self.episodes),
            "encounters": len(self.encounters()),
        }
        for name, d in self.data().items():
            out[name] = interval(METRIC[name], d)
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


def run_family(
    policy: Policy,
    suite: Suite,
    family: Family,
    *,
    episodes: int | None = None,
    max_steps: int = TASK_DEFAULTS["max_steps"],
    samples: int = 2,
) -> FamilyResult:
    """Runs ``policy`` on every episode of ``family`` (the first episode of each environment)."""
    seeds = suite.seeds(family, episodes)
    policy.start(family.name)
    venv = RiverVectorEnv(len(seeds), family.scenario, max_steps=max_steps, **family.env_params(suite.split))
    obs, _ = venv.reset(seed=seeds)
    done = np.zeros(len(seeds), dtype=np.bool_)
    metrics: list[dict[str, Any] | None] = [None] * len(seeds)
    kept: list[Sample] = []
    while not done.all():
        obs, _, terminated, truncated, _ = venv.step(policy.act(obs, venv))
        for i in np.flatnonzero((terminated | truncated) & ~done):
            m = venv.final_metrics(int(i))
            if m is not None:
                m["river"] = river_label(family, m["river_seed"])
                m["cluster"] = cluster_label(family, m["river_seed"], seeds[i])
            metrics[i] = m
            done[i] = True
            if i < samples and m is not None:
                left, right, obstacles = venv.scene(int(i))
                kept.append(Sample(seeds[i], venv.trail(int(i)), left, right, obstacles, m["end_reason"]))
    episodes_done = [m for m in metrics if m is not None]
    return FamilyResult(policy.name, family.name, seeds, episodes_done, sorted(kept, key=lambda s: s.seed))


def check_policies(
    policies: Sequence[Policy], suite: Suite, *, max_steps: int = TASK_DEFAULTS["max_steps"]
) -> None:
    """Before a run: raises ``ValueError`` if a family cannot be built with these settings or a
    policy was made for observations of another size than a family's (a model trained with
    other sensor settings), naming both."""
    for family in suite.families:
        venv = RiverVectorEnv(1, family.scenario, max_steps=max_steps, **family.env_params(suite.split))
        (size,) = venv.single_observation_space.shape or (0,)
        for policy in policies:
            if policy.observation_size is not None and policy.observation_size != size:
                raise ValueError(
                    f"policy {policy.name!r} takes observations of {policy.observation_size} slots, but "
                    f"family {family.name!r} gives {size} (was it trained with other `rays` or `nearest`?)"
                )


def run_suite(
    policies: Sequence[Policy],
    suite: Suite,
    *,
    episodes: int | None = None,
    max_steps: int = TASK_DEFAULTS["max_steps"],
    progress: bool = True,
) -> list[FamilyResult]:
    """Runs every policy on every family of ``suite``."""
    results = []
    total = len(policies) * len(suite.families)
    for k, (policy, family) in enumerate((p, f) for p in policies for f in suite.families):
        if progress:
            print_progress(k, total, f"{policy.name} on {suite.id}/{family.name}")
        results.append(run_family(policy, suite, family, episodes=episodes, max_steps=max_steps))
    if progress:
        print_progress(total, total, "done")
    return results


def print_progress(done: int, total: int, what: str) -> None:
    """A one-line progress bar on stderr (a plain line per update when stderr is not a terminal)."""
    width = 30
    filled = width * done // max(total, 1)
    bar = f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {what}"
    if sys.stderr.isatty():
        end = "\n" if done == total else ""
        print(f"\r{bar[:100]:<100}", end=end, file=sys.stderr, flush=True)
    else:
        print(bar, file=sys.stderr, flush=True)


#: The table's columns: metric, heading, format.
COLUMNS = (
    ("collision_rate", "collision", ".2f"),
    ("collision_own_fault_rate", "own fault", ".2f"),
    ("collision_shared_fault_rate", "shared", ".2f"),
    ("grounding_rate", "grounding", ".2f"),
    ("rule_14", "R14", ".2f"),
    ("rule_13", "R13", ".2f"),
    ("rule_17", "R17", ".2f"),
    ("rule_15", "R15", ".2f"),
    ("rule_2b", "R2(b)", ".2f"),
    ("rule_9", "R9", ".2f"),
    ("rule_8_score", "R8", ".2f"),
    ("starboard_share", "eq. 10 stbd", ".2f"),
    ("cpa_p5_m", "CPA p5 m", ".1f"),
    ("rms_offset_m", "RMS m", ".1f"),
    ("progress", "progress", ".2f"),
    ("mean_return", "return", ".0f"),
)


def format_table(results: Sequence[FamilyResult]) -> str:
    """One Markdown table: a row per policy and family, 95 % intervals in brackets."""
    head = "| policy | family | episodes | " + " | ".join(c[1] for c in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (3 + len(COLUMNS))]
    for r in results:
        s = r.summary()
        cells = []
        for key, _, spec in COLUMNS:
            v = s[key]
            cells.append(v.fmt(spec) if isinstance(v, Interval) else str(v))
        lines.append(f"| {r.policy} | {r.family} | {s['episodes']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def pooled(results: Sequence[FamilyResult], apart: Sequence[str] = ("tight",)) -> list[FamilyResult]:
    """Per policy, every family's episodes pooled into one result (families in ``apart`` are
    left out: ``tight`` measures what happens when the rule cannot be kept)."""
    out = []
    for policy in dict.fromkeys(r.policy for r in results):
        mine = [r for r in results if r.policy == policy and r.family not in apart]
        if mine:
            episodes = [e for r in mine for e in r.episodes]
            seeds = [s for r in mine for s in r.seeds]
            out.append(FamilyResult(policy, "pooled", seeds, episodes))
    return out


def to_json(suite: Suite, results: Sequence[FamilyResult]) -> dict[str, Any]:
    """The results as one JSON object: per policy and family (``results``) and per policy with
    the families pooled (``pooled``), every metric with its interval, and under ``data`` what
    each metric was computed from (what ``--baseline`` compares against); ``families`` says
    which traffic each family has."""

    def row(r: FamilyResult) -> dict[str, Any]:
        summary = {k: (v.as_dict() if isinstance(v, Interval) else v) for k, v in r.summary().items()}
        return {"policy": r.policy, "family": r.family, **summary, "data": r.data()}

    return {
        "suite": suite.id,
        "suite_version": suite.version,
        "verdicts_version": _core.VERDICTS_VERSION,
        "families": {f.name: {"traffic": f.traffic, "episodes": f.episodes} for f in suite.families},
        "results": [row(r) for r in results],
        "pooled": [row(r) for r in pooled(results)],
    }


def to_csv_rows(results: Sequence[FamilyResult]) -> list[dict[str, Any]]:
    rows = []
    for r in results:
        row: dict[str, Any] = {"policy": r.policy, "family": r.family}
        for k, v in r.summary().items():
            if isinstance(v, Interval):
                row[k], row[f"{k}_lo"], row[f"{k}_hi"] = v.value, v.lo, v.hi
            else:
                row[k] = v
        rows.append(row)
    return rows
