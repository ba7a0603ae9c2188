"""Learning curves of the PPO baselines over their training seeds.

    python baselines/plot_curves.py runs --out docs/learning_curves.png

Reads ``RUNS/METHOD/seed_K/progress.csv`` (SB3's CSV log, written by ``train_ppo.py``; DAgger's
log of its iterations is passed over) and draws, against environment steps, the mean return of
the training episodes (the raw reward, before VecNormalize) and their success rate (the share
that reached the end of the reach): one line per seed, the mean over seeds in bold.
"""

from __future__ import annotations

import argparse
import csv
import glob
import os

import numpy as np


def read(path: str) -> dict[str, np.ndarray]:
    """The steps, returns and success rates of one ``progress.csv``."""
    steps, returns, success = [], [], []
    with open(path, encoding="utf-8") as f:
        for row in csv.DictReader(f):
            if row.get("rollout/ep_rew_mean"):
                steps.append(float(row["time/total_timesteps"]))
                returns.append(float(row["rollout/ep_rew_mean"]))
                success.append(float(row["rollout/success_rate"] or "nan"))
    return {"steps": np.array(steps), "return": np.array(returns), "success": np.array(success)}


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("runs", help="the folder train_all.sh wrote")
    parser.add_argument("--out", default="docs/learning_curves.png")
    args = parser.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods: dict[str, list[dict[str, np.ndarray]]] = {}
    for path in sorted(glob.glob(os.path.join(args.runs, "*", "seed_*", "progress.csv"))):
        method = os.path.basename(os.path.dirname(os.path.dirname(path)))
        log = read(path)
        if len(log["steps"]):  # DAgger's log has no training episodes
            methods.setdefault(method, []).append(log)
    if not methods:
        raise SystemExit(f"no RUNS/METHOD/seed_K/progress.csv under {args.runs!r}")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for (method, seeds), colour in zip(
        methods.items(), ("tab:blue", "tab:orange", "tab:green"), strict=False
    ):
        for key, ax in zip(("return", "success"), axes, strict=True):
            for s in seeds:
                ax.plot(s["steps"], s[key], color=colour, lw=0.6, alpha=0.5)
            n = min(len(s["steps"]) for s in seeds)
            mean = np.mean([s[key][:n] for s in seeds], axis=0)
            ax.plot(seeds[0]["steps"][:n], mean, color=colour, lw=2, label=f"{method} ({len(seeds)} seeds)")
    axes[0].set_ylabel("mean training-episode return")
    axes[1].set_ylabel("success rate (end of reach reached)")
    for ax in axes:
        ax.set_xlabel("environment steps")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(f"PPO on the training split: {', '.join(methods)}")
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
