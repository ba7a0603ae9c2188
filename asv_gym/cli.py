"""The ``asv-gym`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence


def _paper(args: argparse.Namespace) -> int:
    from asv_gym import paper

    report = paper.run_paper()
    if not args.no_figures:
        from asv_gym import plotting

        paths = plotting.paper_figures(report, args.out)
        print(f"wrote {len(paths)} figures to {args.out}/", file=sys.stderr)
    if args.json:
        print(json.dumps(paper.to_json(report), indent=2))
    else:
        print(paper.format_table(report))
    return 0


def _benchmark(args: argparse.Namespace) -> int:
    import csv
    import os

    from asv_gym import evaluate, policies, suites

    suite = suites.get_suite(args.suite)
    chosen = [policies.make_policy(p, seed=args.seed) for p in (args.policy or ["colreg-apf"])]
    results = evaluate.run_suite(chosen, suite, episodes=args.episodes, max_steps=args.max_steps)
    doc = evaluate.to_json(suite, results)
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "results.json"), "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=2)
        rows = evaluate.to_csv_rows(results)
        with open(os.path.join(args.out, "results.csv"), "w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        from asv_gym import plotting

        paths = plotting.benchmark_figures(results, args.out)
        print(f"wrote results.json, results.csv and {len(paths)} figures to {args.out}/", file=sys.stderr)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(f"suite {suite.id} v{suite.version}; 95 % intervals in brackets")
        print(evaluate.format_table(results))
        if len(suite.families) > 1:
            print("\nAll families pooled, `tight` apart:")
            print(evaluate.format_table(evaluate.pooled(results)))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="asv-gym",
        description="River ASV simulator with the COLREGs-compliant APF planner of Zhang et al.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "paper",
        help="reproduce the source paper's overtaking and head-on scenarios",
        description=(
            "Runs the paper's two scenarios with Ge & Cui's APF and with the COLREGs-compliant APF, "
            "plus an obstacle-free run, prints the outcome table and writes figures."
        ),
    )
    p.add_argument("--out", default="paper-out", help="folder for the figures (default: paper-out)")
    p.add_argument("--json", action="store_true", help="print the results as one JSON object")
    p.add_argument("--no-figures", action="store_true", help="skip drawing the figures")
    p.set_defaults(func=_paper)
    b = sub.add_parser(
        "benchmark",
        help="compare heading policies on a fixed, seeded scenario suite",
        description=(
            "Runs each policy on every family of a suite and prints per policy and family the collision, "
            "grounding and near-miss rates, the share of evasions to starboard, head-on compliance, CPA "
            "distances, RMS offset, progress, time and return, with 95 %% intervals."
        ),
    )
    b.add_argument("--suite", default="quick", help="paper, standard or quick (default: quick)")
    b.add_argument(
        "--policy",
        action="append",
        help="colreg-apf, gecui-apf, khatib-apf, balance, random or sb3:PATH; repeat for several",
    )
    b.add_argument("--episodes", type=int, default=None, help="episodes per family (default: the suite's)")
    b.add_argument("--max-steps", type=int, default=1000, help="control steps per episode")
    b.add_argument("--seed", type=int, default=0, help="seed of the random policy")
    b.add_argument("--json", action="store_true", help="print the results as one JSON object")
    b.add_argument("--out", default=None, help="folder for results.json, results.csv and figures")
    b.set_defaults(func=_benchmark)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    code: int = args.func(args)
    return code
