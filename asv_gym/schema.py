"""The environment's contract, as the core declares it (``_core.schema()``), written out as the
README's observation and reward tables, docs/multi-agent.md's table of the slots a ferry reads
along its route and docs/vessels.md's table of the vessel models' parameters: ``python -m
asv_gym.schema`` prints them, and a test checks that each document holds exactly what it prints, so
a slot, a term or a parameter added to the core alone fails the test until the document is
regenerated."""

from __future__ import annotations

import sys
from typing import Any

from asv_gym import _core

#: The markers around each generated table.
MARKERS = {
    "observation": "observation slots",
    "ferry": "ferry slots",
    "reward": "reward terms",
    "vessel": "vessel parameters",
}
#: The document that holds each table, from the repository's root.
DOCUMENTS = {
    "observation": "README.md",
    "ferry": "docs/multi-agent.md",
    "reward": "README.md",
    "vessel": "docs/vessels.md",
}


def _row(*cells: str) -> str:
    return "| " + " | ".join(cells) + " |"


def observation_table(schema: dict[str, Any]) -> str:
    """The observation's slots as a Markdown table, for the default settings' ray and obstacle
    counts (``rays`` and ``nearest`` change how many of each there are)."""
    obs = schema["observation"]
    own = obs["own"]
    lines = [_row("slot", "name", "meaning", "scale"), _row("---", "---", "---", "---")]
    lines += [_row(str(i), f"`{s['name']}`", s["meaning"], s["scale"]) for i, s in enumerate(own)]
    ray = obs["ray"]
    lines.append(
        _row(
            f"{len(own)} … {len(own)}+R−1", f"`{ray['name']}`", ray["meaning"] + " (R = `rays`)", ray["scale"]
        )
    )
    parts = obs["obstacle"]
    lines.append(
        _row(
            f"then {len(parts)} × K",
            ", ".join(f"`obstacle_k_{p['name']}`" for p in parts),
            "the K (`nearest`) nearest obstacles or ships within `sensor_range`, nearest first: "
            + "; ".join(p["meaning"] for p in parts),
            ", ".join(dict.fromkeys(p["scale"] for p in parts)),
        )
    )
    return "\n".join(lines)


def ferry_table(schema: dict[str, Any]) -> str:
    """The slots a ferry that is an agent reads differently (along its route), as a Markdown
    table: slot, name, what it holds for a ferry."""
    lines = [_row("slot", "name", "for a ferry"), _row("---", "---", "---")]
    lines += [
        _row(str(i), f"`{s['name']}`", s["ferry"])
        for i, s in enumerate(schema["observation"]["own"])
        if "ferry" in s
    ]
    return "\n".join(lines)


def reward_table(schema: dict[str, Any]) -> str:
    """The reward's terms as a Markdown table: name, keyword and default weight, what it charges."""
    lines = [_row("term", "weight (keyword = default)", "charges"), _row("---", "---", "---")]
    lines += [
        _row(t["name"], f"`{t['name']}_weight` = {t['default_weight']:g}", t["doc"]) for t in schema["reward"]
    ]
    return "\n".join(lines)


def vessel_table(schema: dict[str, Any]) -> str:
    """The vessel models' parameters as a Markdown table: name, models, unit, bounds, meaning."""
    lines = [
        _row("parameter", "models", "unit", "bounds", "what it is"),
        _row("---", "---", "---", "---", "---"),
    ]
    lines += [
        _row(
            f"`{p['name']}`",
            ", ".join(p["models"]),
            p["unit"],
            f"{p['bounds'][0]:g} to {p['bounds'][1]:g}",
            p["doc"].strip(),
        )
        for p in schema["vessel_parameters"]
    ]
    return "\n".join(lines)


def tables() -> dict[str, str]:
    """Each generated table by its marker name."""
    schema = _core.schema()
    return {
        "observation": observation_table(schema),
        "ferry": ferry_table(schema),
        "reward": reward_table(schema),
        "vessel": vessel_table(schema),
    }


def marked(name: str, table: str) -> str:
    """``table`` between the README markers of ``name``."""
    what = MARKERS[name]
    return f"<!-- generated: {what} (python -m asv_gym.schema) -->\n{table}\n<!-- end: {what} -->"


def main() -> None:
    for name, table in tables().items():
        sys.stdout.write(marked(name, table) + "\n\n")


if __name__ == "__main__":
    main()
