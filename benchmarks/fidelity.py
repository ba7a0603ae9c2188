"""The fidelity contract (docs/design.md §8): what the core's physics step changes against a
reference fifty times finer.

    python -m benchmarks.fidelity [--episodes 12] [--suite standard] [--step S]   (from the checkout)

Runs each episode twice, at the physics step under test (``--step``, the core's default unless
given; the vessels tracked on the river and the encounters decided once per 1 s control period)
and at the reference's (0.01 s, with everything done at every physics step:
``check_every_physics_step``), and reports, in Markdown:

- **trajectories**: for ``--episodes`` episodes of every family of the suite under the
  COLREGs-APF expert (each run steering by its own expert, closed loop), the RMS distance
  between the two ASV tracks over the first 300 s (one sample per control step), and the
  difference of every encounter's CPA gap;
- **outcomes**: for ``colreg-apf``, ``vo`` and ``sbmpc`` on every episode of the suite, the share
  of episodes whose end reason and every encounter's rule verdicts (and fault) are identical,
  the episodes that differ and how, and whether each pooled rate of the reference lies inside
  the default step's 95 % interval.

The contract a change to the step must keep is in docs/design.md §8; tests/test_fidelity.py
holds a small sample of it in CI.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

import numpy as np

from asv_gym import bench, policies, suites
from asv_gym.bench.metrics import RULES
from asv_gym.env import RiverEnv

#: The core's default physics step, s, and the reference's.
DEFAULT, REFERENCE = float(suites.RANDOM_DEFAULTS["physics_dt"]), 0.01


def settings(physics_dt: float) -> dict[str, Any]:
    """The settings of a run at ``physics_dt``: the reference's checks everything every step."""
    return {"physics_dt": physics_dt, "check_every_physics_step": physics_dt == REFERENCE}


#: Seconds of track compared.
HORIZON = 300


def track(
    family: suites.Family, suite: suites.Suite, seed: int, physics_dt: float
) -> tuple[np.ndarray, dict[str, Any]]:
    """The ASV's positions each control step (up to ``HORIZON``) of one episode under the
    COLREGs-APF expert, and its metrics."""
    env = RiverEnv(family.scenario, **settings(physics_dt), **family.env_params(suite.split))
    env.reset(seed=seed)
    positions = [env.asv_state[:2].copy()]
    while True:
        _, _, terminated, truncated, info = env.step(env.expert_action("colreg-apf"))
        if len(positions) <= HORIZON:
            positions.append(env.asv_state[:2].copy())
        if terminated or truncated:
            return np.array(positions), info["episode_metrics"]


def compare_tracks(a: np.ndarray, b: np.ndarray) -> float:
    """RMS distance between two tracks over the steps both have, m."""
    n = min(len(a), len(b))
    return float(np.sqrt(np.mean(np.sum((a[:n] - b[:n]) ** 2, axis=1))))


def decided(m: dict[str, Any]) -> set[str]:
    """The obstacles and ships whose encounter an episode decided."""
    return {e["obstacle"] for e in m["encounters"] if e["decided"]}


def cpa_differences(ma: dict[str, Any], mb: dict[str, Any]) -> list[float]:
    """The CPA gap differences of the encounters both episodes decided, m."""
    gaps = {e["obstacle"]: e["min_distance_m"] for e in mb["encounters"] if e["decided"]}
    return [abs(e["min_distance_m"] - gaps[e["obstacle"]]) for e in ma["encounters"]
            if e["decided"] and e["obstacle"] in gaps]  # fmt: skip


def outcome(m: dict[str, Any]) -> tuple[Any, ...]:
    """An episode's end reason and every encounter's verdicts and fault."""
    verdicts = tuple((e["obstacle"], *(e.get(r) for r in RULES), e.get("fault")) for e in m["encounters"])
    return (m["end_reason"], verdicts)


#: The contract's bounds on a track's RMS distance and on a CPA gap's difference, m.
RMS_M, CPA_M = 0.25, 0.1


def difference(a: dict[str, Any], b: dict[str, Any], step: float) -> str:
    """What differs between two episodes' outcomes (``a``'s at ``step``), in words."""
    if a["end_reason"] != b["end_reason"]:
        return f"{a['end_reason']} at {step} s, {b['end_reason']} at {REFERENCE} s"
    other = {e["obstacle"]: e for e in b["encounters"]}
    for e in a["encounters"]:
        f = other.get(e["obstacle"], {})
        for key in (*RULES, "fault"):
            if e.get(key) != f.get(key):
                return f"{e['obstacle']} {key}: {e.get(key)} at {step} s, {f.get(key)} at {REFERENCE} s"
    return "the encounters decided"


def trajectories(suite: suites.Suite, episodes: int, step: float = DEFAULT) -> dict[str, Any]:
    rms, cpa, ends, over = [], [], 0, []
    for family in suite.families:
        for seed in suite.seeds(family, episodes):
            (ta, ma), (tb, mb) = track(family, suite, seed, step), track(family, suite, seed, REFERENCE)
            rms.append(compare_tracks(ta, tb))
            gaps = cpa_differences(ma, mb)
            cpa += gaps
            ends += ma["end_reason"] == mb["end_reason"]
            same = ma["end_reason"] == mb["end_reason"] and len(ta) == len(tb) and decided(ma) == decided(mb)
            if not same or rms[-1] > RMS_M or any(g > CPA_M for g in gaps):
                over.append((family.name, seed, rms[-1], max(gaps, default=0.0), same))
    return {"episodes": len(rms), "rms": np.array(rms), "cpa": np.array(cpa), "same_end": ends, "over": over}


def outcomes(suite: suites.Suite, planners: Sequence[str], step: float = DEFAULT) -> list[dict[str, Any]]:
    rows = []
    for name in planners:
        same, total, differ = 0, 0, []
        fast: list[bench.FamilyResult] = []
        fine: list[bench.FamilyResult] = []
        for family in suite.families:
            a = bench.run_family(policies.make_policy(name), suite, family, **settings(step))
            b = bench.run_family(policies.make_policy(name), suite, family, **settings(REFERENCE))
            fast.append(a)
            fine.append(b)
            for ea, eb in zip(a.episodes, b.episodes, strict=True):
                total += 1
                if outcome(ea) == outcome(eb):
                    same += 1
                else:
                    differ.append((family.name, ea["seed"], difference(ea, eb, step)))
        pa, pb = bench.pooled(fast)[0].summary(), bench.pooled(fine)[0].summary()
        inside = {
            k: pa[k].lo is None or pa[k].lo <= (pb[k].value or 0.0) <= pa[k].hi  # type: ignore[operator]
            for k in ("collision_rate", "grounding_rate", *RULES)
            if getattr(pa[k], "value", None) is not None
        }
        rows.append({"planner": name, "same": same, "total": total, "differ": differ, "inside": inside})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=12, help="episodes per family for the tracks")
    parser.add_argument("--suite", default="standard")
    parser.add_argument("--step", type=float, default=DEFAULT, help="the physics step under test, s")
    args = parser.parse_args()
    suite, step = suites.get_suite(args.suite), args.step
    t = trajectories(suite, args.episodes, step)
    print(f"Tracks, {t['episodes']} episodes of {suite.id} (colreg-apf, {step} s against {REFERENCE} s):\n")
    print("| measure | median | 95th percentile | max |")
    print("|---|---|---|---|")
    for label, v in (("RMS track distance over 300 s, m", t["rms"]), ("CPA gap difference, m", t["cpa"])):
        print(f"| {label} | {np.median(v):.3f} | {np.percentile(v, 95):.3f} | {v.max():.3f} |")
    print(
        f"\nSame end reason: {t['same_end']} of {t['episodes']}; outside the bounds ({RMS_M} m, {CPA_M} m):"
    )
    for family, seed, rms, gap, same in t["over"]:
        ending = "" if same else "; the endings, lengths or decided encounters differ"
        print(f"- {family} seed {seed}: RMS {rms:.3f} m, largest CPA difference {gap:.3f} m{ending}")
    print()
    print(f"Outcomes, every episode of {suite.id}:\n")
    print(f"| planner | identical end and verdicts | reference pooled rates inside the {step} s intervals |")
    print("|---|---|---|")
    rows = outcomes(suite, ("colreg-apf", "vo", "sbmpc"), step)
    for r in rows:
        outside = [k for k, ok in r["inside"].items() if not ok]
        note = f" (outside: {', '.join(outside)})" if outside else ""
        share = f"{r['same']} of {r['total']} ({100 * r['same'] / r['total']:.1f} %)"
        print(f"| {r['planner']} | {share} | {len(r['inside']) - len(outside)} of {len(r['inside'])}{note} |")
    for r in rows:
        for family, seed, what in r["differ"]:
            print(f"- {r['planner']}, {family} seed {seed}: {what}")


if __name__ == "__main__":
    main()
