"""The benchmark report: one self-contained HTML page made from a results document.

The page holds, with nothing fetched from the network and no JavaScript: per-metric charts of
every policy's pooled score with its 95 % interval (inline SVG), the pooled table, the
per-family table, and a gallery of the failures — each collision, grounding and broken rule,
with a still of its moment (a PNG inline, drawn by rerunning the episode, :mod:`asv_gym.replay`)
and the command that replays it.
"""

from __future__ import annotations

import base64
import html
import io
import shlex
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from asv_gym.bench.report import COLUMNS
from asv_gym.env import TASK_DEFAULTS
from asv_gym.style import MARKS, PALETTE, policy_colour

#: The charted metrics (all of them in [0, 1]): key, title.
CHARTS = (
    ("collision_rate", "collisions"),
    ("collision_own_fault_rate", "collisions, own fault"),
    ("grounding_rate", "groundings"),
    ("rule_14", "Rule 14 (head-on)"),
    ("rule_13", "Rule 13 (overtaking)"),
    ("rule_17", "Rule 17 (stand-on)"),
    ("rule_15", "Rule 15 (crossing)"),
    ("rule_2b", "Rule 2(b) (no starboard passage)"),
    ("rule_9", "Rule 9 (starboard side)"),
    ("rule_8_score", "Rule 8 (early, clear action)"),
)
#: The per-family table's columns.
FAMILY_COLUMNS = ("collision_rate", "grounding_rate", "rule_14", "rule_13", "rule_17", "rule_15", "rule_2b",
                  "rule_9", "rule_8_score")  # fmt: skip
#: The order failures are shown in: what went wrong first.
SEVERITY = ("collision", "grounding")


@dataclass
class Failure:
    """One failed episode in the gallery."""

    policy: str
    family: str
    seed: int
    what: list[str]
    end_reason: str
    steps: int
    moment_s: float
    #: The still of its moment, PNG bytes (``None``: not drawn).
    still: bytes | None = None


def choose_failures(doc: dict[str, Any], per_policy: int) -> list[Failure]:
    """Up to ``per_policy`` failures of each policy: collisions first, then groundings, then
    broken rules, spread over the families (one per family before a second)."""
    chosen: list[Failure] = []
    for policy in dict.fromkeys(r["policy"] for r in doc["results"]):
        mine = [
            Failure(
                policy,
                r["family"],
                int(f["seed"]),
                list(f["what"]),
                f["end_reason"],
                int(f["steps"]),
                float(f["moment_s"]),
            )
            for r in doc["results"]
            if r["policy"] == policy
            for f in r.get("failures", [])
            if f.get("seed") is not None
        ]

        def rank(f: Failure) -> int:
            return next((k for k, w in enumerate(SEVERITY) if w in f.what), len(SEVERITY))

        mine.sort(key=rank)
        # Round by round, the worst failure left of each family; the rank within a family is
        # its order in `mine`.
        by_family: dict[str, list[Failure]] = {}
        for f in mine:
            by_family.setdefault(f.family, []).append(f)
        picked: list[Failure] = []
        for round_ in range(per_policy):
            taken = [fs[round_] for fs in by_family.values() if round_ < len(fs)]
            if not taken:
                break
            picked += sorted(taken, key=rank)
        chosen.extend(sorted(picked[:per_policy], key=rank))
    return chosen


def draw_stills(doc: dict[str, Any], failures: Sequence[Failure], size: tuple[int, int] = (480, 360)) -> None:
    """Draws each failure's still by rerunning its family once per policy (``doc``'s run
    settings), in place."""
    from PIL import Image

    from asv_gym import policies, replay, suites

    suite = suites.get_suite(doc["suite"])
    run = doc.get("run") or {}
    families = {f.name: f for f in suite.families}
    groups: dict[tuple[str, str], list[Failure]] = {}
    for f in failures:
        groups.setdefault((f.policy, f.family), []).append(f)
    for (policy, family), group in groups.items():
        watched = replay.watch(
            policies.make_policy(policy, seed=int(run.get("seed", 0))),
            suite,
            families[family],
            [f.seed for f in group],
            episodes=run.get("episodes"),
            max_steps=run.get("max_steps", TASK_DEFAULTS["max_steps"]),
            stills={f.seed: f.moment_s for f in group},
            render_size=size,
        )
        for f in group:
            still = watched[f.seed].still
            if still is not None:
                buf = io.BytesIO()
                Image.fromarray(still).save(buf, format="PNG", optimize=True)
                f.still = buf.getvalue()


def _cell(v: Any, spec: str = ".2f") -> str:
    if not isinstance(v, dict) or v.get("value") is None:
        return "–"
    text = format(v["value"], spec)
    if v.get("lo") is not None and v.get("hi") is not None:
        text += f' <span class="ci">[{format(v["lo"], spec)}, {format(v["hi"], spec)}]</span>'
    return text


def _chart(key: str, title: str, rows: Sequence[dict[str, Any]], colours: dict[str, str]) -> str:
    """One metric as an SVG: a row per policy, its estimate a dot on its 95 % interval's line."""
    w, left, right, line = 360, 150, 16, 22
    h = 28 + line * len(rows) + 18
    span = w - left - right

    def x(v: float) -> float:
        return left + span * min(max(v, 0.0), 1.0)

    parts = [f'<svg class="chart" id="chart-{key}" width="{w}" height="{h}" viewBox="0 0 {w} {h}" '
             f'role="img" aria-label="{html.escape(title)}">',
             f'<text x="4" y="16" class="title">{html.escape(title)}</text>']  # fmt: skip
    for tick in (0.0, 0.25, 0.5, 0.75, 1.0):
        parts.append(f'<line x1="{x(tick):.1f}" y1="24" x2="{x(tick):.1f}" y2="{h - 16}" class="grid"/>')
        parts.append(f'<text x="{x(tick):.1f}" y="{h - 4}" class="tick">{tick:g}</text>')
    for k, row in enumerate(rows):
        y = 24 + line * k + line / 2
        name = row["policy"]
        parts.append(f'<text x="{left - 6}" y="{y + 4:.1f}" class="name">{html.escape(_short(name))}</text>')
        v = row.get(key)
        if not isinstance(v, dict) or v.get("value") is None:
            parts.append(f'<text x="{left + 4}" y="{y + 4:.1f}" class="none">no encounter judged</text>')
            continue
        colour = colours.get(name, "#777777")
        if v.get("lo") is not None and v.get("hi") is not None:
            parts.append(f'<line x1="{x(v["lo"]):.1f}" y1="{y:.1f}" x2="{x(v["hi"]):.1f}" y2="{y:.1f}" '
                         f'stroke="{colour}" stroke-width="3"/>')  # fmt: skip
        parts.append(f'<circle cx="{x(v["value"]):.1f}" cy="{y:.1f}" r="4.5" fill="{colour}"/>')
    parts.append("</svg>")
    return "".join(parts)


def _short(policy: str) -> str:
    """A policy's name short enough for a chart's label (a model file by its folders)."""
    if policy.startswith("sb3:") or policy.startswith("rllib:"):
        parts = policy.split(":", 1)[1].rstrip("/").split("/")
        return "/".join(parts[-3:-1]) if len(parts) >= 3 else parts[-1]
    return policy


def _table(rows: Sequence[dict[str, Any]], columns: Sequence[tuple[str, str, str]], family: bool) -> str:
    head = "<tr><th>policy</th>" + ("<th>family</th>" if family else "") + "<th>episodes</th>"
    head += "".join(f"<th>{html.escape(title)}</th>" for _, title, _ in columns) + "</tr>"
    body = []
    for r in rows:
        cells = f"<td>{html.escape(r['policy'])}</td>"
        cells += f"<td>{html.escape(r['family'])}</td>" if family else ""
        cells += f"<td>{html.escape(str(r.get('episodes', '')))}</td>"
        cells += "".join(f"<td>{_cell(r.get(key), spec)}</td>" for key, _, spec in columns)
        body.append(f"<tr>{cells}</tr>")
    return f"<table>{head}{''.join(body)}</table>"


def _gallery(failures: Sequence[Failure], results_path: str) -> str:
    if not failures:
        return "<p>No episode collided, grounded or broke a rule.</p>"
    cards = []
    for f in failures:
        img = (
            f'<img alt="the moment of {html.escape(f.family)} seed {f.seed}" '
            f'src="data:image/png;base64,{base64.b64encode(f.still).decode()}">'
            if f.still is not None
            else "<p>(no still)</p>"
        )
        args = [results_path, "--policy", f.policy, "--family", f.family, "--seed", str(f.seed)]
        command = "asv-gym replay " + " ".join(shlex.quote(a) for a in args)
        cards.append(
            f'<figure class="failure">{img}<figcaption><b>{html.escape(", ".join(f.what))}</b><br>'
            f"{html.escape(f.policy)} · {html.escape(f.family)} · seed {f.seed} · "
            f"{html.escape(f.end_reason)} after {f.steps} steps, moment at {f.moment_s:.0f} s"
            f"<pre>{html.escape(command)}</pre></figcaption></figure>"
        )
    return f'<div class="gallery">{"".join(cards)}</div>'


STYLE = """
body{font-family:system-ui,sans-serif;margin:1.5em;color:#14141e;max-width:1400px}
h1{font-size:1.4em} h2{font-size:1.15em;margin-top:1.6em}
table{border-collapse:collapse;font-size:.8em} td,th{border:1px solid #ccc;padding:2px 5px;text-align:right}
td:first-child,td:nth-child(2),th{text-align:left} .ci{color:#777}
.charts{display:flex;flex-wrap:wrap;gap:12px} svg.chart text{font-size:11px}
svg .title{font-weight:600} svg .grid{stroke:#ddd} svg .tick{text-anchor:middle;fill:#777}
svg .name{text-anchor:end} svg .none{fill:#999;font-style:italic}
.gallery{display:flex;flex-wrap:wrap;gap:14px} figure.failure{margin:0;width:480px;font-size:.8em}
figure.failure img{width:480px;border:1px solid #ccc} pre{white-space:pre-wrap;background:#f3f3f3;padding:3px}
summary{cursor:pointer;margin-bottom:.5em}
.legend span{display:inline-block;width:.9em;height:.9em;margin:0 .3em 0 1em;vertical-align:middle}
"""


def page(doc: dict[str, Any], failures: Sequence[Failure], results_path: str = "results.json") -> str:
    """The report as one HTML document."""
    pooled = doc.get("pooled", [])
    policies = list(dict.fromkeys(r["policy"] for r in doc["results"]))
    colours = {p: policy_colour(k) for k, p in enumerate(policies)}
    charts = "".join(_chart(key, title, pooled, colours) for key, title in CHARTS)
    family_columns = [c for c in COLUMNS if c[0] in FAMILY_COLUMNS]
    legend = "".join(
        f'<span style="background:{PALETTE[n]}"></span>{html.escape(MARKS[n])}'
        for n in ("asv", "give_way", "stand_on", "no_duty", "obstacle", "ray")
    )
    title = f"asv-gym benchmark: {doc['suite']} v{doc['suite_version']}"
    general = doc.get("generalisation", [])
    general_note = ", which are pooled on their own" if general else ""
    general_table = (
        '<h2 id="generalisation">Generalisation families, pooled</h2>\n'
        f"{_table(general, COLUMNS, family=False)}\n"
        if general
        else ""
    )
    run = doc.get("run") or {}
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>{STYLE}</style></head><body>
<h1>{html.escape(title)}</h1>
<p>Rule verdicts version {html.escape(str(doc.get("verdicts_version", 1)))}; {len(policies)} policies;
step limit {html.escape(str(run.get("max_steps", "–")))}; 95 % intervals clustered by river.
Families pooled apart from <code>tight</code> and the generalisation families{general_note}.</p>
<h2 id="rules">Scores, pooled over the families</h2>
<div class="charts">{charts}</div>
<h2 id="pooled">Pooled</h2>
{_table(pooled, COLUMNS, family=False)}
{general_table}<h2 id="gallery">Failures</h2>
<p class="legend">In each still:{legend}</p>
{_gallery(failures, results_path)}
<h2 id="families">Per family</h2>
<details><summary>{len(doc["results"])} rows: every policy on every family</summary>
{_table(doc["results"], family_columns, family=True)}
</details>
</body></html>
"""
