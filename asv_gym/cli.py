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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    code: int = args.func(args)
    return code
