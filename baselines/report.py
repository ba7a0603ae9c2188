"""Tables of the learned baselines over their training seeds, from ``asv-gym benchmark`` results.

    python baselines/report.py test.json [more.json ...] [--train train.json ...] [--brief]

A policy ``sb3:.../METHOD/seed_K/model.zip`` is seed K of METHOD; every other policy is a method
of one run (a planner). Per method and for the families pooled (``tight`` and the
generalisation families apart), for the generalisation families pooled, and for ``tight``, each
score is the mean over the seeds of the seed's score, with a 95 % Student-t interval across the
seeds (a row is a method, not one lucky run), and the return is also given as the interquartile
mean over seeds × episodes. With ``--train`` (the same policies on ``standard-train``), the
train-test gap: the pooled score on the training rivers less the one on the test rivers, per
method.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from asv_gym.bench import METRIC, POOLS, wilson
from asv_gym.suites import YIELDING_FAMILIES, get_suite

#: Two-sided 97.5 % quantiles of Student's t by degrees of freedom (seeds − 1).
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}

#: The columns of the tables: metric, header, format.
COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("collision_rate", "collision", ".3f"),
    ("collision_own_fault_rate", "own fault", ".3f"),
    ("collision_shared_fault_rate", "shared", ".3f"),
    ("collision_other_fault_rate", "other's fault", ".3f"),
    ("grounding_rate", "grounding", ".3f"),
    ("rule_14", "Rule 14", ".2f"),
    ("rule_13", "Rule 13", ".2f"),
    ("rule_17", "Rule 17", ".2f"),
    ("rule_15", "Rule 15", ".2f"),
    ("rule_9", "Rule 9", ".2f"),
    ("rule_8_score", "Rule 8", ".2f"),
    ("cpa_p5_m", "CPA p5 m", ".1f"),
    ("progress", "progress", ".2f"),
    ("mean_return", "return", ".0f"),
)
#: The columns of the README's shorter tables (``--brief``).
BRIEF = (
    "collision_rate",
    "collision_own_fault_rate",
    "grounding_rate",
    "rule_14",
    "rule_17",
    "rule_15",
    "rule_9",
    "rule_8_score",
    "progress",
)
#: Header and format of every column, ``tight``'s Rule 2(b) included.
HEADER = {n: (h, spec) for n, h, spec in (*COLUMNS, ("rule_2b", "Rule 2(b)", ".2f"))}
TIGHT_COLUMNS = ("collision_rate", "grounding_rate", "rule_2b", "cpa_p5_m", "mean_return")
#: The generalisation families of ``standard`` (:attr:`asv_gym.suites.Family.generalisation`).
GENERALISATION = tuple(f.name for f in get_suite("standard").families if f.generalisation)
#: The per-family tables of baselines/README.md: title, families, the metrics of each cell.
FAMILY_TABLES: tuple[tuple[str, tuple[str, ...], tuple[str | tuple[str, ...], ...]], ...] = (
    (
        "Traffic that keeps the rules (collision / own fault, shared included / the rule of the encounter)",
        tuple(f for name in YIELDING_FAMILIES for f in (name, f"{name}+yielding")),
        ("collision_rate", "collision_own_fault_rate", ("rule_14", "rule_17", "rule_15")),
    ),
    (
        "Generalisation, per family (collision / own fault, shared included / grounding)",
        ("mixed", *GENERALISATION),
        ("collision_rate", "collision_own_fault_rate", "grounding_rate"),
    ),
)
SEED = re.compile(r"^sb3:(?:.*/)?(?P<method>[^/]+)/seed_(?P<seed>\d+)/model\.zip$")


def method_of(policy: str) -> str:
    """The method a policy is a run of: ``sb3: METHOD`` for ``.../METHOD/seed_K/model.zip``."""
    m = SEED.match(policy)
    return f"sb3: {m['method']}" if m else policy


def score(row: dict[str, Any], metric: str) -> float | None:
    """A result row's point value of ``metric``."""
    value = row[metric]["value"]
    return None if value is None else float(value)


def across(values: Sequence[float | None], unit: bool = False) -> tuple[float, float, float] | None:
    """Mean and 95 % t-interval of the seeds' values (None where a seed has none), kept within
    [0, 1] for a ``unit`` metric (a rate, a graded score, the progress)."""
    v = np.array([x for x in values if x is not None], dtype=np.float64)
    if len(v) == 0:
        return None
    m = float(v.mean())
    if len(v) == 1:
        return m, m, m
    half = T975.get(len(v) - 1, 1.96) * float(v.std(ddof=1)) / math.sqrt(len(v))
    lo, hi = m - half, m + half
    return (m, max(lo, 0.0), min(hi, 1.0)) if unit else (m, lo, hi)


def iqm(values: Sequence[float]) -> float:
    """The interquartile mean: the mean with a quarter of the values cut from each end (as
    ``scipy.stats.trim_mean(values, 0.25)``)."""
    v = np.sort(np.asarray(values, dtype=np.float64))
    cut = len(v) // 4
    return float(v[cut : len(v) - cut].mean())


def rows_by_method(doc: dict[str, Any], family: str) -> dict[str, list[dict[str, Any]]]:
    """The result rows of ``family`` (a pool, ``pooled`` or ``generalisation``, or a family name),
    grouped by method."""
    rows = doc.get(family, []) if family in POOLS else [r for r in doc["results"] if r["family"] == family]
    out: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        out.setdefault(method_of(r["policy"]), []).append(r)
    return out


def cell(rows: Sequence[dict[str, Any]], metric: str) -> tuple[float, float, float] | None:
    """A method's score: over several seeds, their mean and t-interval; for a single run, its
    own 95 % interval (clustered by river)."""
    if len(rows) == 1:
        own = rows[0][metric]
        if own["value"] is None:
            return None
        value = float(own["value"])
        lo, hi = own["lo"], own["hi"]
        return value, value if lo is None else float(lo), value if hi is None else float(hi)
    return across([score(r, metric) for r in rows], METRIC[metric].unit)


def fmt_cell(c: tuple[float, float, float] | None, spec: str) -> str:
    if c is None:
        return "-"
    m, lo, hi = c
    return f"{format(m, spec)} [{format(lo, spec)}, {format(hi, spec)}]"


def first(rows: Sequence[dict[str, Any]], metrics: Sequence[str]) -> tuple[float, float, float] | None:
    """The cell of the first of ``metrics`` with a value for ``rows``."""
    for m in metrics:
        if rows and (c := cell(rows, m)) is not None:
            return c
    return None


def table(doc: dict[str, Any], family: str, columns: Sequence[str], iqm_column: bool = True) -> str:
    """Per method, each score of ``family`` (a pool or a family; a pool with the return's
    interquartile mean unless not ``iqm_column``)."""
    head = ["method", "seeds", *(HEADER[c][0] for c in columns)]
    pooled = family in POOLS and iqm_column
    if pooled:
        head.append("return IQM (seeds × episodes)")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for method, rows in rows_by_method(doc, family).items():
        cells = [method, str(len(rows))]
        cells += [fmt_cell(cell(rows, c), HEADER[c][1]) for c in columns]
        if pooled:
            cells.append(f"{iqm([v for r in rows for v in r['data']['mean_return']['values']]):.0f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def family_table(
    doc: dict[str, Any], families: Sequence[str], metrics: Sequence[str | tuple[str, ...]]
) -> str:
    """Per method (rows) and family (columns), the point values of ``metrics`` joined by " / "
    (over several seeds, their mean); an entry that is a tuple of metrics shows the first with a
    value in that family (the rule of its encounters)."""
    lines = ["| method | " + " | ".join(families) + " |", "|" + "---|" * (len(families) + 1)]
    by_family = {f: rows_by_method(doc, f) for f in families}
    for method in rows_by_method(doc, families[0]):
        cells = [method]
        for f in families:
            rows = by_family[f].get(method, [])
            values = [first(rows, (m,) if isinstance(m, str) else m) for m in metrics]
            cells.append(" / ".join("-" if v is None else f"{v[0]:.2f}" for v in values))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def gap_table(test: dict[str, Any], train: dict[str, Any], columns: Sequence[str]) -> str:
    """Per method, the pooled score on the training rivers less the one on the test rivers (mean
    over seeds of each seed's gap)."""
    head = ["method", *(HEADER[c][0] for c in columns)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    a, b = rows_by_method(train, "pooled"), rows_by_method(test, "pooled")
    for method in b:
        if method not in a:
            continue
        cells = [method]
        for c in columns:
            on_train = {r["policy"]: score(r, c) for r in a[method]}
            gaps = []
            for r in b[method]:
                tr, te = on_train.get(r["policy"]), score(r, c)
                gaps.append(None if tr is None or te is None else tr - te)
            cell = across(gaps)
            cells.append("-" if cell is None else format(cell[0], "+" + HEADER[c][1]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def vo_bound(row: dict[str, Any]) -> float:
    """The upper bound of a planner's collision rate that the learned methods are held to: its
    95 % Wilson bound over the episodes as independent units. (The clustered interval falls back
    to one unit per river where a rate is 0, which for `vo`'s 0 of 750 gives 0.19, a bound any
    method would meet.)"""
    d = row["data"]["collision_rate"]
    hi = wilson(int(d["successes"]), int(d["n"])).hi
    assert hi is not None
    return hi


#: The graded rules a learned method must keep at least as well as the best planner does.
GRADED_RULES = ("rule_8_score", "rule_9", "rule_14", "rule_15", "rule_17")


def targets_table(doc: dict[str, Any]) -> str:
    """Issue 31's targets, per learned method (the mean over its seeds, with the t-interval) and
    pool: own-fault collisions (shared included) under 1 %, all collisions no higher than `vo`'s
    upper bound (:func:`vo_bound`), groundings under 0.5 %, each graded rule at least the best
    planner's score, and every seed passing ``tight``'s shoals safely (Rule 2(b)) in at least 95 %
    of them. A target is met (``yes``) on the point estimate; the interval says how surely."""
    head = ["method", "pool", "own + shared < 1 %", "collisions ≤ vo's bound", "groundings < 0.5 %"]
    head += [f"{HEADER[r][0]} ≥ best planner" for r in GRADED_RULES] + ["`tight` ≥ 95 %, worst seed"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    tight = rows_by_method(doc, "tight")
    for pool in POOLS:
        if not doc.get(pool):
            continue
        by_method = rows_by_method(doc, pool)
        # Every method of one run but `random`, which plans nothing.
        planners = {m: rows for m, rows in by_method.items() if not m.startswith("sb3: ") and m != "random"}
        vo = vo_bound(planners["vo"][0]) if "vo" in planners else None
        best = {}
        for r in GRADED_RULES:
            scored = [(c[0], m) for m, rows in planners.items() if (c := cell(rows, r)) is not None]
            best[r] = max(scored, default=None)

        def verdict(c: tuple[float, float, float] | None, ok: bool, text: str) -> str:
            return "-" if c is None else f"{'yes' if ok else 'no'} ({text})"

        for method, rows in by_method.items():
            if not method.startswith("sb3: "):
                continue
            metrics = ("collision_own_fault_rate", "collision_rate", "grounding_rate")
            own, every, ground = (cell(rows, m) for m in metrics)
            cells = [method, pool]
            cells.append(verdict(own, own is not None and own[0] < 0.01, fmt_cell(own, ".3f")))
            every_ok = every is not None and vo is not None and every[0] <= vo
            bound = "" if vo is None else f"; vo ≤ {vo:.3f}"
            cells.append(verdict(every, every_ok, fmt_cell(every, ".3f") + bound))
            cells.append(verdict(ground, ground is not None and ground[0] < 0.005, fmt_cell(ground, ".3f")))
            for r in GRADED_RULES:
                c, b = cell(rows, r), best[r]
                ok = c is not None and b is not None and c[0] >= b[0]
                cells.append(
                    verdict(
                        c,
                        ok,
                        "" if c is None else f"{c[0]:.2f}" + ("" if b is None else f"; {b[1]} {b[0]:.2f}"),
                    )
                )
            if pool == "pooled" and method in tight:
                worst = min(
                    (v for r in tight[method] if (v := score(r, "rule_2b")) is not None), default=None
                )
                cells.append("-" if worst is None else f"{'yes' if worst >= 0.95 else 'no'} ({worst:.2f})")
            else:
                cells.append("")
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def merged(paths: Sequence[str]) -> dict[str, Any]:
    """The results files of one suite version (runs of different policies) as one."""
    docs = []
    for path in paths:
        with open(path, encoding="utf-8") as f:
            docs.append(json.load(f))
    suites = {(d["suite"], d["suite_version"]) for d in docs}
    if len(suites) != 1:
        raise SystemExit(f"the files hold different suites: {sorted(suites)}")
    return {
        **docs[0],
        "results": [r for d in docs for r in d["results"]],
        **{key: [r for d in docs for r in d.get(key, [])] for key in POOLS},
    }


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("test", nargs="+", help="results.json files of the test suite (standard)")
    parser.add_argument("--train", nargs="+", help="results.json files of the policies on standard-train")
    parser.add_argument("--brief", action="store_true", help="only the pools, in the README's columns")
    args = parser.parse_args()
    test = merged(args.test)
    if args.brief:
        for pool in POOLS:
            if test.get(pool):
                print(f"**{test['suite']} v{test['suite_version']}, {pool}:**\n")
                print(table(test, pool, BRIEF, iqm_column=False) + "\n")
        return
    names = [n for n, _, _ in COLUMNS]
    print(f"**{test['suite']} v{test['suite_version']}, pooled (`tight` and generalisation apart):**\n")
    print(table(test, "pooled", names))
    if test.get("generalisation"):
        print("\n**The generalisation families, pooled:**\n")
        print(table(test, "generalisation", names))
    if any(r["family"] == "tight" for r in test["results"]):
        print("\n**`tight`:**\n")
        print(table(test, "tight", TIGHT_COLUMNS))
    if any(r["policy"].startswith("sb3:") for r in test["results"]):
        print("\n**Issue 31's targets, per learned method (mean over its seeds):**\n")
        print(targets_table(test))
    families = {r["family"] for r in test["results"]}
    for title, shown, metrics in FAMILY_TABLES:
        if set(shown) <= families:
            print(f"\n**{title}:**\n")
            print(family_table(test, shown, metrics))
    if args.train:
        train = merged(args.train)
        print(f"\n**Train-test gap ({train['suite']} less {test['suite']}, pooled):**\n")
        print(gap_table(test, train, names))


if __name__ == "__main__":
    main()
