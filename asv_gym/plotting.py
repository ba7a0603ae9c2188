"""Figures in the manner of the paper's Figures 3–6: banks, static obstacle, target track, ASV
track, and both vessels' positions at the encounter times."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from asv_gym.paper import Report, Run

ASV_COLOUR = "tab:blue"
TARGET_COLOUR = "tab:red"
BANK_COLOUR = "saddlebrown"


def draw_run(ax: Axes, run: Run, *, annotate: bool = True) -> None:
    """Draws one run on ``ax``."""
    from matplotlib.patches import Circle

    world = run.world
    river = world.river
    for bank in (river.left_bank, river.right_bank):
        ax.plot(bank[:, 0], bank[:, 1], color=BANK_COLOUR, lw=1.5)
    c = river.centreline
    ax.plot(c[:, 0], c[:, 1], color="grey", lw=0.6, ls="--", label="centreline")
    for x, y, r in world.obstacles:
        ax.add_patch(Circle((x, y), r, color="black", zorder=3))
    traj: dict[str, Any] | None = world.trajectory()
    assert traj is not None, "runs are recorded"
    asv = traj["asv"]
    ax.plot(asv[:, 0], asv[:, 1], color=ASV_COLOUR, lw=1.4, label="ASV")
    for k, track in enumerate(traj["targets"]):
        ax.plot(
            track[:, 0], track[:, 1], color=TARGET_COLOUR, lw=1.4, label="target ship" if k == 0 else None
        )
    if annotate:
        times = traj["time"]
        for e in run.encounters:
            i = int(np.searchsorted(times, e["cpa_time_s"]))
            i = min(i, len(times) - 1)
            ax.plot(asv[i, 0], asv[i, 1], "o", color=ASV_COLOUR, ms=5, zorder=4)
            for track in traj["targets"]:
                ax.plot(track[i, 0], track[i, 1], "s", color=TARGET_COLOUR, ms=5, zorder=4)
            ax.annotate(
                f"t = {times[i]:.0f} s\n{e['obstacle']}: {e['evaded_to']}",
                (asv[i, 0], asv[i, 1]),
                xytext=(8, 18),
                textcoords="offset points",
                fontsize=7,
                arrowprops={"arrowstyle": "-", "lw": 0.5},
            )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    ax.set_title(f"{run.scenario} — {run.planner}: {run.end_reason} at {world.time:.0f} s", fontsize=9)


def paper_figures(report: Report, out_dir: str) -> list[str]:
    """Writes one PNG per run and an overview PNG to ``out_dir``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for run in report.runs:
        fig, ax = plt.subplots(figsize=(10, 5.5))
        draw_run(ax, run)
        ax.legend(loc="upper right", fontsize=8)
        path = os.path.join(out_dir, f"{run.scenario}_{run.planner}.png")
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    runs = [r for r in report.runs if r.scenario != "paper-free"]
    fig, axes = plt.subplots(2, 2, figsize=(14, 8))
    for ax, run in zip(axes.flat, runs, strict=False):
        draw_run(ax, run)
        # Zoom on the encounters (x 100–800 m) to show the passing sides.
        ax.set_xlim(150, 800)
        ax.set_ylim(-300, -120)
    axes.flat[0].legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    path = os.path.join(out_dir, "overview.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)
    return paths
