"""The results as a table, pooled over families, as JSON (``results.json``) and CSV rows."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from asv_gym import _core
from asv_gym.bench.metrics import FamilyResult
from asv_gym.bench.stats import Interval
from asv_gym.env import TASK_DEFAULTS
from asv_gym.suites import Suite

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


def pooled(
    results: Sequence[FamilyResult], apart: Sequence[str] = ("tight",), name: str = "pooled"
) -> list[FamilyResult]:
    """Per policy, every family's episodes pooled into one result called ``name`` (families in
    ``apart`` are left out: ``tight`` measures what happens when the rule cannot be kept)."""
    out = []
    for policy in dict.fromkeys(r.policy for r in results):
        mine = [r for r in results if r.policy == policy and r.family not in apart]
        if mine:
            episodes = [e for r in mine for e in r.episodes]
            seeds = [s for r in mine for s in r.seeds]
            out.append(FamilyResult(policy, name, seeds, episodes))
    return out


#: The pools of a results document: ``pooled`` (every family but ``tight`` and the
#: generalisation families) and ``generalisation`` (those families alone, where a suite has them).
POOLS = ("pooled", "generalisation")


def pools(suite: Suite, results: Sequence[FamilyResult]) -> dict[str, list[FamilyResult]]:
    """Per policy, the results pooled as :data:`POOLS` says (``generalisation`` only where the
    suite has generalisation families, :attr:`asv_gym.suites.Family.generalisation`)."""
    general = [f.name for f in suite.families if f.generalisation]
    out = {"pooled": pooled(results, ("tight", *general))}
    if general:
        others = [f.name for f in suite.families if not f.generalisation]
        out["generalisation"] = pooled(results, others, "generalisation")
    return out


def to_json(
    suite: Suite,
    results: Sequence[FamilyResult],
    *,
    episodes: int | None = None,
    max_steps: int = TASK_DEFAULTS["max_steps"],
    seed: int = 0,
) -> dict[str, Any]:
    """The results as one JSON object: per policy and family (``results``) and per policy with
    the families pooled (``pooled``, and ``generalisation`` where the suite has such families:
    :func:`pools`), every metric with its interval, and under ``data`` what
    each metric was computed from (what ``--baseline`` compares against); ``families`` says
    which traffic each family has. Each per-family row lists its ``failures``
    (:meth:`FamilyResult.failures`), and ``run`` holds the settings that rerun any episode
    (``asv-gym replay``): the episodes per family (``None``: each family's own), the step limit and
    the seed of a ``random`` policy."""

    def row(r: FamilyResult, failures: bool) -> dict[str, Any]:
        summary = {k: (v.as_dict() if isinstance(v, Interval) else v) for k, v in r.summary().items()}
        listed = {"failures": r.failures()} if failures else {}
        return {"policy": r.policy, "family": r.family, **summary, **listed, "data": compact(r.data())}

    return {
        "suite": suite.id,
        "suite_version": suite.version,
        "verdicts_version": _core.VERDICTS_VERSION,
        "run": {"episodes": episodes, "max_steps": max_steps, "seed": seed},
        "families": {f.name: {"traffic": f.traffic, "episodes": f.episodes} for f in suite.families},
        "results": [row(r, True) for r in results],
        **{key: [row(r, False) for r in rows] for key, rows in pools(suite, results).items()},
    }


def compact(data: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """A row's ``data`` as results.json stores it: each unit's cluster an index into the row's
    ``cluster_labels`` (written once, not once per unit and metric) and each hit 0 or 1. The
    intervals come out the same: a bootstrap groups units by cluster in the order they first
    appear, whatever the clusters are called."""
    labels: dict[Any, int] = {}
    out: dict[str, Any] = {}
    for name, d in data.items():
        d = dict(d)
        if "clusters" in d:
            d["clusters"] = [labels.setdefault(c, len(labels)) for c in d["clusters"]]
        if "hits" in d:
            d["hits"] = [int(h) for h in d["hits"]]
        out[name] = d
    return {"cluster_labels": list(labels), **out}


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
