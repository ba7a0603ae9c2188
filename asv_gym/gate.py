"""Benchmark results as a CI gate: requirements, regressions against a stored run, and reports.

A *requirement* is ``METRIC OP BOUND`` (``collision_rate<=0.01``, ``rule_14>=0.99``)
with ``METRIC`` one of the JSON keys of a result row (:data:`asv_gym.bench.METRICS`) and
``OP`` one of ``<=``, ``<``, ``>=``, ``>``. It is checked on every policy's pooled row (families
pooled, ``tight`` apart) or on each family's row, against the point estimate or, ``strict``,
against the 95 % bound that makes the claim: the upper bound when the metric must stay below
the bound, the lower bound when it must stay above. A row with no data for the metric (no
head-on encounter in a family, say) skips the check; a requirement that no row could check fails.

A *regression* check compares every policy × family (and pooled rows) with the same row of a
stored result of the same suite and version: for a rate, a one-sided two-proportion z-test; for a
statistic, a seeded bootstrap of the difference of the statistic (new − stored), one-sided; each
at level ``alpha`` in the metric's bad direction (:attr:`asv_gym.bench.Metric.better`).
Metrics without a direction (``time_s``) are not checked. The same run twice never regresses.

Reports: a JUnit XML file (one test case per check, so that CI dashboards list them) and a
Markdown summary with the failures first.
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from asv_gym.bench import METRIC, METRICS, POOLS

_OPS: dict[str, Callable[[float, float], bool]] = {
    "<=": operator.le,
    "<": operator.lt,
    ">=": operator.ge,
    ">": operator.gt,
}
#: Where requirements are checked.
SCOPES = ("pooled", "each-family")


class GateError(ValueError):
    """A requirement or baseline that cannot be used (a usage error, exit status 2)."""


@dataclass(frozen=True)
class Requirement:
    metric: str
    op: str
    bound: float

    @property
    def text(self) -> str:
        return f"{self.metric}{self.op}{self.bound:g}"

    @classmethod
    def parse(cls, text: str) -> Requirement:
        """``"collision_rate<=0.01"`` (spaces allowed); unknown metrics raise :class:`GateError`
        listing the known ones."""
        m = re.fullmatch(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=|<|>)\s*(\S+)\s*", text)
        if m is None:
            raise GateError(f"invalid requirement {text!r}: expected METRIC<=VALUE (or <, >=, >)")
        metric, op, raw = m.groups()
        if metric not in METRIC:
            known = ", ".join(m.name for m in METRICS)
            raise GateError(f"invalid requirement {text!r}: unknown metric {metric!r} (known: {known})")
        try:
            bound = float(raw)
        except ValueError:
            raise GateError(f"invalid requirement {text!r}: {raw!r} is not a number") from None
        if not math.isfinite(bound):
            raise GateError(f"invalid requirement {text!r}: the bound must be finite")
        return cls(metric, op, bound)


@dataclass(frozen=True)
class Check:
    """The verdict of one requirement or regression test on one result row."""

    kind: str  # "requirement" or "regression"
    name: str
    policy: str
    family: str
    status: str  # "pass", "fail" or "skip"
    message: str

    @property
    def failed(self) -> bool:
        return self.status == "fail"


def _rows(doc: dict[str, Any], scope: str) -> list[dict[str, Any]]:
    if scope not in SCOPES:
        raise GateError(f"invalid scope {scope!r}: expected one of {', '.join(SCOPES)}")
    rows: list[dict[str, Any]] = doc["pooled"] if scope == "pooled" else doc["results"]
    return rows


def check_requirements(
    doc: dict[str, Any], requirements: Sequence[Requirement], *, scope: str = "pooled", strict: bool = False
) -> list[Check]:
    """Checks each requirement on each row of ``doc`` (the JSON of :func:`asv_gym.bench.to_json`)."""
    checks = []
    for req in requirements:
        mine = []
        for row in _rows(doc, scope):
            cell = row[req.metric]
            which = ("hi" if req.op in ("<=", "<") else "lo") if strict else "value"
            value = cell.get(which)
            label = {"value": "estimate", "hi": "upper 95 % bound", "lo": "lower 95 % bound"}[which]
            if value is None:
                status, msg = "skip", f"{req.metric}: no data in this row"
            else:
                ok = _OPS[req.op](float(value), req.bound)
                status = "pass" if ok else "fail"
                verb = "meets" if ok else "violates"
                msg = f"{req.metric} {label} {float(value):.4g} {verb} {req.op} {req.bound:g}"
            mine.append(Check("requirement", req.text, row["policy"], row["family"], status, msg))
        if mine and all(c.status == "skip" for c in mine):
            mine = [
                Check(c.kind, c.name, c.policy, c.family, "fail", f"{req.metric}: no row had data to check")
                for c in mine
            ]
        checks.extend(mine)
    return checks


def _z_test_worse(new: dict[str, Any], old: dict[str, Any], better: str) -> float:
    """One-sided p-value that the new rate is worse than the old (two-proportion z-test)."""
    k1, n1, k0, n0 = int(new["successes"]), int(new["n"]), int(old["successes"]), int(old["n"])
    if n1 == 0 or n0 == 0:
        return 1.0
    p1, p0 = k1 / n1, k0 / n0
    pooled = (k1 + k0) / (n1 + n0)
    se = math.sqrt(pooled * (1 - pooled) * (1 / n1 + 1 / n0))
    diff = (p1 - p0) if better == "lower" else (p0 - p1)
    if se == 0.0:
        return 1.0 if diff <= 0 else 0.0
    return 0.5 * math.erfc(diff / se / math.sqrt(2.0))


def _bootstrap_worse(
    new: Sequence[float], old: Sequence[float], stat: Callable[[np.ndarray], float], better: str
) -> float:
    """One-sided bootstrap p-value that the statistic got worse: the share of resampled
    differences (new − old, signed so that positive is worse) at or below zero."""
    x, y = np.asarray(new, dtype=np.float64), np.asarray(old, dtype=np.float64)
    if len(x) < 2 or len(y) < 2:
        return 1.0
    rng = np.random.default_rng(0)
    sign = 1.0 if better == "lower" else -1.0
    diffs = np.array(
        [
            sign * (stat(x[rng.integers(0, len(x), len(x))]) - stat(y[rng.integers(0, len(y), len(y))]))
            for _ in range(2000)
        ]
    )
    return float(np.mean(diffs <= 0.0))


def check_results_document(doc: Any) -> None:
    """Raises :class:`GateError` unless ``doc`` has the shape of a results document as
    ``asv-gym benchmark --out`` writes it (``results.json``): the fields the comparison reads."""
    if not isinstance(doc, dict):
        raise GateError(f"is not a results document: a JSON {type(doc).__name__}, not an object")
    for key in ("suite", "suite_version", "results"):
        if key not in doc:
            raise GateError(f"is not a results document: it has no `{key}` (keys: {sorted(doc)[:8]})")
    for key in ("results", *POOLS):
        rows = doc.get(key, [])
        if not isinstance(rows, list) or not all(
            isinstance(r, dict) and isinstance(r.get("policy"), str) and isinstance(r.get("family"), str)
            for r in rows
        ):
            raise GateError(
                f"is not a results document: `{key}` is not a list of rows with `policy` and `family`"
            )


def check_regressions(doc: dict[str, Any], baseline: dict[str, Any], *, alpha: float = 0.05) -> list[Check]:
    """Compares every row of ``doc`` with the same policy × family of ``baseline``."""
    if not 0.0 < alpha < 0.5:
        raise GateError(f"invalid alpha {alpha}: expected a level between 0 and 0.5")
    for key in ("suite", "suite_version"):
        if doc.get(key) != baseline.get(key):
            raise GateError(
                f"cannot compare with the baseline: it ran {baseline.get('suite')!r} version "
                f"{baseline.get('suite_version')!r}, this run {doc.get('suite')!r} version "
                f"{doc.get('suite_version')!r}"
            )
    # Results from before the verdicts were versioned carry none: version 1.
    if doc.get("verdicts_version", 1) != baseline.get("verdicts_version", 1):
        raise GateError(
            f"cannot compare with the baseline: its rule verdicts are version "
            f"{baseline.get('verdicts_version', 1)!r}, this run's {doc.get('verdicts_version', 1)!r} "
            "(re-run the baseline with this version)"
        )
    stored = {(r["policy"], r["family"]): r for key in ("results", *POOLS) for r in baseline.get(key, [])}
    checks = []
    for row in [r for key in ("results", *POOLS) for r in doc.get(key, [])]:
        old = stored.get((row["policy"], row["family"]))
        for metric in METRICS:
            if metric.better is None:
                continue
            name = f"no regression in {metric.name}"
            if old is None or "data" not in old:
                checks.append(
                    Check("regression", name, row["policy"], row["family"], "skip", "not in the baseline")
                )
                continue
            new_d, old_d = row["data"][metric.name], old["data"][metric.name]
            if metric.kind == "rate":
                p = _z_test_worse(new_d, old_d, metric.better)
            else:
                assert metric.stat is not None
                p = _bootstrap_worse(new_d["values"], old_d["values"], metric.stat, metric.better)
            was, now = old[metric.name]["value"], row[metric.name]["value"]
            if p < alpha:
                msg = f"{metric.name} worse: {_fmt(was)} -> {_fmt(now)} (one-sided p = {p:.3g} < {alpha:g})"
                checks.append(Check("regression", name, row["policy"], row["family"], "fail", msg))
            else:
                msg = f"{metric.name} {_fmt(was)} -> {_fmt(now)} (p = {p:.3g})"
                checks.append(Check("regression", name, row["policy"], row["family"], "pass", msg))
    return checks


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.4g}"


def verdict(checks: Sequence[Check]) -> str:
    """One line: PASS or FAIL with the counts."""
    failed = sum(c.failed for c in checks)
    skipped = sum(c.status == "skip" for c in checks)
    head = "FAIL" if failed else "PASS"
    return f"{head}: {len(checks) - failed - skipped} passed, {failed} failed, {skipped} skipped"


def to_junit(checks: Sequence[Check], suite: str) -> str:
    """A JUnit XML report: one ``testsuite`` per check kind, one ``testcase`` per check, named
    ``policy/family`` (classname) and the requirement (name)."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    failures = sum(c.failed for c in checks)
    skipped = sum(c.status == "skip" for c in checks)
    lines.append(
        f'<testsuites name={quoteattr(f"asv-gym benchmark {suite}")} tests="{len(checks)}" '
        f'failures="{failures}" errors="0" skipped="{skipped}" time="0">'
    )
    for kind in dict.fromkeys(c.kind for c in checks):
        mine = [c for c in checks if c.kind == kind]
        lines.append(
            f'  <testsuite name={quoteattr(f"{suite} {kind}s")} tests="{len(mine)}" '
            f'failures="{sum(c.failed for c in mine)}" errors="0" '
            f'skipped="{sum(c.status == "skip" for c in mine)}" time="0">'
        )
        for c in mine:
            where = quoteattr(f"{c.policy}/{c.family}")
            head = f'    <testcase classname={where} name={quoteattr(c.name)} time="0"'
            if c.status == "pass":
                lines.append(f"{head}/>")
                continue
            tag = "failure" if c.failed else "skipped"
            lines.append(f"{head}>")
            lines.append(f"      <{tag} message={quoteattr(c.message)}/>")
            lines.append("    </testcase>")
        lines.append("  </testsuite>")
    lines.append("</testsuites>")
    return "\n".join(lines) + "\n"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def to_markdown(checks: Sequence[Check], suite: str) -> str:
    """A compact Markdown summary, failures first: the verdict, then one table row per check."""
    order = {"fail": 0, "skip": 1, "pass": 2}
    mark = {"fail": "**FAIL**", "skip": "skip", "pass": "pass"}
    lines = [
        f"### asv-gym benchmark `{suite}`: {verdict(checks)}",
        "",
        "| status | policy | family | check | detail |",
        "|---|---|---|---|---|",
    ]
    for c in sorted(checks, key=lambda c: order[c.status]):
        cells = [mark[c.status], *(_cell(t) for t in (c.policy, c.family, c.name, c.message))]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
