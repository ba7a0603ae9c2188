"""The core's modules import downwards only: ``rust/sim/src``'s top-level modules form the layers
below, each importing (``crate::...`` in code, not in comments or tests) only from layers under it.
A new upward import — a cycle — fails here."""

from __future__ import annotations

import re
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "rust" / "sim" / "src"

#: Bottom first; a module may import from any module of an earlier layer.
LAYERS = (
    ("error", "geom", "prefetch"),
    ("river", "vessel", "planners"),
    ("sensors", "colreg"),
    ("traffic",),
    ("world",),
    ("scenario",),
    ("task",),
    ("batch", "multi_batch", "render"),
)


def imports() -> dict[str, dict[str, str]]:
    """Each top-level module's imports of other top-level modules, with where one is."""
    found: dict[str, dict[str, str]] = {}
    for path in SRC.rglob("*.rs"):
        rel = path.relative_to(SRC)
        top = rel.parts[0].removesuffix(".rs")
        if top == "lib" or rel.name == "tests.rs":
            continue
        code = path.read_text(encoding="utf-8").split("#[cfg(test)]")[0]
        for n, line in enumerate(code.splitlines(), 1):
            for other in re.findall(r"crate::(\w+)", line.split("//")[0]):
                if other != top and other not in ("Error", "Result", "Vec2"):
                    found.setdefault(top, {}).setdefault(other, f"{rel}:{n}")
    return found


def test_every_module_is_in_a_layer() -> None:
    layered = {m for layer in LAYERS for m in layer}
    tops = {p.stem if p.is_file() else p.name for p in SRC.iterdir() if p.name != "lib.rs"}
    assert tops == layered, tops ^ layered


def test_the_core_imports_downwards_only() -> None:
    level = {m: k for k, layer in enumerate(LAYERS) for m in layer}
    upward = [
        f"{where}: {module} (layer {level[module]}) imports {other} (layer {level[other]})"
        for module, deps in imports().items()
        for other, where in deps.items()
        if level[other] >= level[module]
    ]
    assert not upward, "\n".join(upward)
