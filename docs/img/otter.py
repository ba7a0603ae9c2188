"""Plots of docs/vessels.md: the project's Otter against Fossen's `otter.py` (planar and 6-DOF)
on the turning circle and the zig-zags.

    cargo test --release -p asv-sim --test otter      # writes target/tmp/otter/*.csv
    python docs/img/otter.py                          # writes docs/img/otter-*.png
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from asv_gym.style import policy_colour

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "rust" / "sim" / "tests" / "data" / "otter"
OURS = ROOT / "target" / "tmp" / "otter"


def load(path: Path) -> dict[str, np.ndarray]:
    table = np.genfromtxt(path, delimiter=",", names=True)
    return {name: table[name] for name in table.dtype.names or ()}


def main() -> None:
    sources = [
        ("this project", lambda m: OURS / f"{m}.csv"),
        ("otter.py, planar", lambda m: DATA / f"{m}-3dof.csv"),
        ("otter.py, 6-DOF", lambda m: DATA / f"{m}-6dof.csv"),
    ]
    styles = [{"lw": 2.2}, {"lw": 1.2, "ls": "--"}, {"lw": 1.2, "ls": ":"}]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, (label, path) in enumerate(sources):
        d = load(path("turn"))
        turn = d["t"] >= 50.0
        ax.plot(d["x"][turn], d["y"][turn], color=policy_colour(k), label=label, **styles[k])
        bx.plot(d["t"], np.degrees(d["r"]), color=policy_colour(k), label=label, **styles[k])
    ax.set_aspect("equal")
    ax.set_xlabel("x, m (the approach's heading)")
    ax.set_ylabel("y, m (to port)")
    ax.set_title("turning circle: starboard shaft at 80 % from 60 s", fontsize=9)
    bx.set_xlabel("t, s")
    bx.set_ylabel("yaw rate, °/s (to port)")
    bx.set_xlim(55, 90)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "img" / "otter-turn.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, name in zip(axes, ("zigzag10", "zigzag20"), strict=True):
        for k, (label, path) in enumerate(sources):
            d = load(path(name))
            ax.plot(d["t"] - 60.0, np.degrees(d["psi"]), color=policy_colour(k), label=label, **styles[k])
        limit = 10 if name == "zigzag10" else 20
        for s in (-limit, limit):
            ax.axhline(s, color="grey", lw=0.6)
        ax.set_xlim(0, 20)
        ax.set_xlabel("t from the zig-zag's start, s")
        ax.set_ylabel("heading, °")
        ax.set_title(f"{limit}°/{limit}° zig-zag (±20 % shaft speed)", fontsize=9)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "img" / "otter-zigzag.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
