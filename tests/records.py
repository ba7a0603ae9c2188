"""Hand-made episode and encounter records, shaped as the core writes them, for the harness and
gate tests (the core's own verdicts are checked in rust/sim/tests/rules.rs)."""

from __future__ import annotations

from typing import Any

RULES = ("rule_14", "rule_13", "rule_17", "rule_15", "rule_2b", "rule_8", "fault")


def episode(**over: Any) -> dict[str, Any]:
    """An uneventful episode that reached the end of the reach; keyword arguments replace fields."""
    base: dict[str, Any] = {
        "end_reason": "end-of-reach",
        "collision": False,
        "grounding": False,
        "steps": 500,
        "time_s": 500.0,
        "return": 480.0,
        "progress": 1.0,
        "rms_offset_m": 2.0,
        "near_miss_steps": 0,
        "rule_9": 1.0,
        "encounters": [],
    }
    base.update(over)
    return base


def encounter(
    encounter: str, evaded_to: str, gap: float, decided: bool = True, **verdicts: Any
) -> dict[str, Any]:
    """An encounter record with the given verdicts (`None` for the rules not named)."""
    return {
        "kind": "static" if encounter == "static" else "target",
        "encounter": encounter,
        "evaded_to": evaded_to,
        "min_distance_m": gap,
        "decided": decided,
        "complete": decided,
        "entered_influence": decided,
        **{r: verdicts.get(r) for r in RULES},
        "action_lead_s": verdicts.get("action_lead_s"),
    }
