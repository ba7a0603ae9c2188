"""Reproduction of the source paper's simulations (its Figures 3–6 and their outcomes).

The paper: Mei Jian Hong and Mohd Rizal Arshad, "A modified artificial potential field method for
riverine obstacles avoidance", Jurnal Teknologi (Sciences & Engineering), about 2016; Ge & Cui's
APF is S. S. Ge and Y. J. Cui, "Dynamic motion planning for mobile robots using potential field
method", Autonomous Robots 13(3): 207–222, 2002 (docs/design.md, References).

Two scenarios on the Kerian reach — overtaking and head-on, each with one static obstacle and one
target ship that does not avoid — are run with Ge & Cui's APF and with the paper's COLREGs APF,
and an obstacle-free run with balance control alone shows the tracking error per stretch.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from asv_gym import _core

SCENARIOS = ("paper-overtaking", "paper-head-on")
PLANNERS = ("gecui-apf", "colreg-apf")
FREE_RUN = ("paper-free", "balance")
#: Stretches of the reach (by x, m) over which the RMS centreline offset is reported.
STRETCHES = ((0.0, 400.0), (400.0, 800.0), (800.0, 1000.0))

#: The side the paper's ASV evades each obstacle to (docs/design.md §1): (scenario, planner) -> sides of
#: [static obstacle, target ship].
PAPER_SIDES: dict[tuple[str, str], tuple[str, str]] = {
    ("paper-overtaking", "gecui-apf"): ("port", "port"),
    ("paper-overtaking", "colreg-apf"): ("starboard", "starboard"),
    ("paper-head-on", "gecui-apf"): ("port", "port"),
    ("paper-head-on", "colreg-apf"): ("starboard", "starboard"),
}


def stretch_key(lo: float, hi: float) -> str:
    return f"{lo:.0f}-{hi:.0f}"


@dataclass
class Run:
    """One simulated run and its outcome."""

    scenario: str
    planner: str
    world: _core.World
    encounters: list[dict[str, Any]] = field(default_factory=list)

    @property
    def end_reason(self) -> str:
        reason = self.world.end_reason
        if reason is None:
            raise RuntimeError(f"{self.scenario} with {self.planner} has not ended")
        return reason

    @property
    def asv_collision(self) -> bool:
        return self.end_reason in ("collision", "grounding")

    def rms_offsets(self) -> dict[str, float | None]:
        return {stretch_key(lo, hi): self.world.rms_offset_over_x(lo, hi) for lo, hi in STRETCHES}

    def as_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "planner": self.planner,
            "asv_collision": self.asv_collision,
            "end_reason": self.end_reason,
            "end_time_s": round(self.world.time, 3),
            "rms_offset_m": {k: (None if v is None else round(v, 3)) for k, v in self.rms_offsets().items()},
            "encounters": self.encounters,
        }


def run_one(scenario: str, planner: str) -> Run:
    """Runs ``scenario`` (a built-in name) to its end with ``planner`` steering the ASV."""
    spec = _core.builtin_scenario(scenario)
    spec["sim"]["record"] = True
    world = _core.World(spec)
    world.run(planner)
    expected = PAPER_SIDES.get((scenario, planner))
    encounters = []
    for i, e in enumerate(world.encounters()):
        entry = {
            "obstacle": e["obstacle"],
            "kind": e["kind"],
            "encounter": e["encounter"],
            "evaded_to": e["evaded_to"],
            "min_distance_m": round(e["min_distance_m"], 3),
            "cpa_time_s": round(e["cpa_time_s"], 3),
        }
        if expected is not None and i < len(expected):
            entry["paper_evaded_to"] = expected[i]
            entry["matches_paper"] = expected[i] == e["evaded_to"]
        encounters.append(entry)
    return Run(scenario, planner, world, encounters)


@dataclass
class Report:
    runs: list[Run]


def run_paper() -> Report:
    """Runs the four paper combinations and the obstacle-free run."""
    runs = [run_one(s, p) for s in SCENARIOS for p in PLANNERS]
    runs.append(run_one(*FREE_RUN))
    return Report(runs)


def to_json(report: Report) -> dict[str, Any]:
    """The report as the JSON object printed by ``asv-gym paper --json``."""
    return {"runs": [r.as_dict() for r in report.runs]}


def _fmt(v: float | None, spec: str = ".1f") -> str:
    return "-" if v is None else format(v, spec)


def format_table(report: Report) -> str:
    """A plain-text table of every run and encounter."""
    head = (
        f"{'scenario':<17} {'planner':<11} {'obstacle':<11} {'encounter':<11} {'evaded':<10} "
        f"{'paper':<10} {'min gap m':>9} {'CPA s':>7}"
    )
    lines = [
        "Encounters (gap = distance between hulls at the closest point of approach)",
        head,
        "-" * len(head),
    ]
    for r in report.runs:
        for e in r.encounters:
            lines.append(
                f"{r.scenario:<17} {r.planner:<11} {e['obstacle']:<11} {e['encounter']:<11} "
                f"{e['evaded_to']:<10} {e.get('paper_evaded_to', '-'):<10} "
                f"{e['min_distance_m']:>9.2f} {e['cpa_time_s']:>7.1f}"
            )
    keys = [stretch_key(lo, hi) for lo, hi in STRETCHES]
    head2 = f"{'scenario':<17} {'planner':<11} {'collision':<9} {'end':<17} {'end s':>7} " + " ".join(
        f"{'RMS ' + k:>12}" for k in keys
    )
    lines += ["", "Runs (RMS centreline offset in m over stretches of x; '-' = not reached)", head2]
    lines.append("-" * len(head2))
    for r in report.runs:
        rms = r.rms_offsets()
        lines.append(
            f"{r.scenario:<17} {r.planner:<11} {('yes' if r.asv_collision else 'no'):<9} "
            f"{r.end_reason:<17} {r.world.time:>7.1f} " + " ".join(f"{_fmt(rms[k], '.2f'):>12}" for k in keys)
        )
    matched = [e["matches_paper"] for r in report.runs for e in r.encounters if "matches_paper" in e]
    lines += ["", f"Passing sides matching the paper: {sum(matched)} of {len(matched)}"]
    return "\n".join(lines)
