"""Figures in the manner of the paper's Figures 3–6: banks, static obstacle, target track, ASV
track, and both vessels' positions at the encounter times."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import numpy as np

from asv_gym.style import PALETTE, policy_colour

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from asv_gym.paper import Report, Run

ASV_COLOUR = PALETTE["asv"]
TARGET_COLOUR = PALETTE["stand_on"]
BANK_COLOUR = PALETTE["bank"]
OBSTACLE_COLOUR = PALETTE["obstacle"]


def draw_run(ax: Axes, run: Run, *, annotate: bool = True) -> None:
    """Draws one run on ``ax``."""
    from matplotlib.patches import Circle

    world = run.world
    river = world.river
    for bank in (river.left_bank, river.right_bank):
        ax.plot(bank[:, 0], bank[:, 1], color=BANK_COLOUR, lw=1.5)
    c = river.centreline
    ax.plot(c[:, 0], c[:, 1], color=PALETTE["centreline"], lw=0.6, ls="--", label="centreline")
    for x, y, r in world.obstacles:
        ax.add_patch(Circle((x, y), r, color=OBSTACLE_COLOUR, zorder=3))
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


def benchmark_figures(results: Any, out_dir: str) -> list[str]:
    """A bar chart of the safety rates and rule scores (:data:`asv_gym.bench.html.CHARTS`) per
    family, and one sample-trajectory figure per policy."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    os.makedirs(out_dir, exist_ok=True)
    policies = list(dict.fromkeys(r.policy for r in results))
    families = list(dict.fromkeys(r.family for r in results))
    from asv_gym.bench.html import CHARTS

    metrics = CHARTS
    cols = 5
    rows = (len(metrics) + cols - 1) // cols
    height = 1.0 + 0.16 * len(families) * max(len(policies), 1) ** 0.5
    fig, grid = plt.subplots(rows, cols, figsize=(3.6 * cols, height * rows), squeeze=False)
    panels = list(grid.flat)
    width = 0.8 / max(len(policies), 1)
    for ax, (key, title) in zip(panels, metrics, strict=False):
        for k, policy in enumerate(policies):
            vals: list[float] = []
            errs: list[list[float]] = [[], []]
            for fam in families:
                r = next((r for r in results if r.policy == policy and r.family == fam), None)
                v = r.summary()[key] if r is not None else None
                value = v.value if v is not None and v.value is not None else 0.0
                vals.append(value)
                errs[0].append(max(0.0, value - (v.lo if v is not None and v.lo is not None else value)))
                errs[1].append(max(0.0, (v.hi if v is not None and v.hi is not None else value) - value))
            ys = np.arange(len(families)) + k * width
            ax.barh(ys, vals, width, xerr=errs, label=policy, capsize=2, color=policy_colour(k))
        ax.set_yticks(np.arange(len(families)) + width * (len(policies) - 1) / 2, families, fontsize=7)
        if panels.index(ax) % cols:
            ax.set_yticklabels([])
        ax.set_xlim(0, 1)
        ax.set_title(title, fontsize=10)
    for ax in panels[len(metrics) :]:
        ax.set_axis_off()
    panels[0].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    paths = [os.path.join(out_dir, "rates.png")]
    fig.savefig(paths[0], dpi=110)
    plt.close(fig)
    for policy in policies:
        samples = [s for r in results if r.policy == policy for s in r.samples[:1]]
        if not samples:
            continue
        cols = min(len(samples), 4)
        rows = (len(samples) + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(4.5 * cols, 4 * rows), squeeze=False)
        for ax, r, s in zip(
            axes.flat, [r for r in results if r.policy == policy and r.samples], samples, strict=False
        ):
            ax.plot(s.left[:, 0], s.left[:, 1], color=BANK_COLOUR, lw=1)
            ax.plot(s.right[:, 0], s.right[:, 1], color=BANK_COLOUR, lw=1)
            for x, y, rad in s.obstacles:
                ax.add_patch(Circle((x, y), rad, color=OBSTACLE_COLOUR))
            ax.plot(s.trail[:, 0], s.trail[:, 1], color=ASV_COLOUR, lw=1.2)
            pad = 60.0
            ax.set_xlim(s.trail[:, 0].min() - pad, s.trail[:, 0].max() + pad)
            ax.set_ylim(s.trail[:, 1].min() - pad, s.trail[:, 1].max() + pad)
            ax.set_aspect("equal")
            ax.set_title(f"{r.family} seed {s.seed}: {s.end_reason}", fontsize=8)
        for ax in axes.flat[len(samples) :]:
            ax.set_axis_off()
        fig.suptitle(policy, fontsize=10)
        fig.tight_layout()
        safe = policy.replace("/", "_").replace(":", "_")
        path = os.path.join(out_dir, f"trajectories_{safe}.png")
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths
