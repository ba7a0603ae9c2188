"""The ``asv-gym`` command line."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from collections.abc import Callable, Sequence
from typing import Any

from asv_gym import _core


class UsageError(Exception):
    """A command-line argument that cannot be used; reported as ``asv-gym: error: ...``."""


def _writable_folder(path: str, flag: str) -> str:
    """Creates ``path`` if needed and checks a file can be written there, before any work is
    done, so that an unwritable folder never costs a finished run its results."""
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as e:
        raise UsageError(f"argument {flag}: cannot write to {path!r} ({e.strerror or e})") from None
    return path


def _int_in(lo: int, hi: int | None = None) -> Callable[[str], int]:
    """An argparse type: an integer of at least ``lo`` (and at most ``hi``)."""
    want = f"an integer from {lo} to {hi}" if hi is not None else f"an integer of at least {lo}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {want}, got {text!r}") from None
        if value < lo or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"expected {want}, got {value}")
        return value

    return parse


def _read_results(path: str, flag: str) -> dict[str, Any]:
    """A results document (``results.json``) read and checked, or a usage error naming ``flag``."""
    from asv_gym import gate

    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
        raise UsageError(f"argument {flag}: cannot read {path!r}: {e}") from None
    try:
        gate.check_results_document(doc)
    except gate.GateError as e:
        raise UsageError(f"argument {flag}: {path!r} {e}") from None
    checked: dict[str, Any] = doc
    return checked


def _number(text: str, positive: bool) -> float:
    """A finite number, at least 0 (above 0 where ``positive``), or an argparse error."""
    want = "a finite number above 0" if positive else "a finite number of at least 0"
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {want}, got {text!r}") from None
    if not math.isfinite(value) or value < 0.0 or (positive and value == 0.0):
        raise argparse.ArgumentTypeError(f"expected {want}, got {text!r}")
    return value


def _seconds(text: str) -> float:
    """An argparse type: a number of seconds, at least 0."""
    return _number(text, positive=False)


def _positive(text: str) -> float:
    """An argparse type: a number above 0."""
    return _number(text, positive=True)


def _paper(args: argparse.Namespace) -> int:
    from asv_gym import paper

    if not args.no_figures:
        _writable_folder(args.out, "--out")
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

    from asv_gym import bench, gate, policies, suites

    if args.out:
        _writable_folder(args.out, "--out")
    elif args.html:
        raise UsageError("argument --html: needs --out (the report is written there as report.html)")
    for flag, path in (("--junit", args.junit), ("--markdown", args.markdown)):
        if path:
            if os.path.isdir(path):
                raise UsageError(f"argument {flag}: {path!r} is a folder; give the path of a file to write")
            _writable_folder(os.path.dirname(os.path.abspath(path)), flag)
    try:
        requirements = [gate.Requirement.parse(r) for r in args.require or []]
    except gate.GateError as e:
        raise UsageError(f"argument --require: {e}") from None
    baseline = None
    if args.baseline:
        baseline = _read_results(args.baseline, "--baseline")
    elif args.require_no_regression:
        raise UsageError("argument --require-no-regression: needs --baseline")
    if not 0.0 < args.alpha < 0.5:
        raise UsageError(f"argument --alpha: expected a level between 0 and 0.5, got {args.alpha}")
    try:
        suite = suites.get_suite(args.suite)
    except (KeyError, ValueError) as e:
        raise UsageError(f"argument --suite: {e}") from None
    try:
        chosen = [policies.make_policy(p, seed=args.seed) for p in (args.policy or ["colreg-apf"])]
    except (ValueError, OSError) as e:
        raise UsageError(f"argument --policy: {e}") from None
    try:
        bench.check_policies(chosen, suite, max_steps=args.max_steps)
    except ValueError as e:
        flag = "--max-steps" if "max_steps" in str(e) else "--policy"
        raise UsageError(f"argument {flag}: {e}") from None
    if baseline is not None and (baseline.get("suite"), baseline.get("suite_version")) != (
        suite.id,
        suite.version,
    ):
        raise UsageError(
            f"argument --baseline: it holds suite {baseline.get('suite')!r} version "
            f"{baseline.get('suite_version')!r}, not {suite.id!r} version {suite.version}"
        )
    if baseline is not None and baseline.get("verdicts_version", 1) != _core.VERDICTS_VERSION:
        raise UsageError(
            f"argument --baseline: it was scored by rule verdicts version "
            f"{baseline.get('verdicts_version', 1)!r}, not this version's {_core.VERDICTS_VERSION}"
        )
    if args.ray is None:
        results = bench.run_suite(
            chosen, suite, episodes=args.episodes, max_steps=args.max_steps, progress=not args.quiet
        )
    else:
        from asv_gym import cluster

        try:
            results = cluster.run_suite(
                args.policy or ["colreg-apf"],
                suite,
                address=args.ray,
                seed=args.seed,
                episodes=args.episodes,
                max_steps=args.max_steps,
                progress=not args.quiet,
            )
        except (ValueError, ConnectionError) as e:
            raise UsageError(f"argument --ray: {e}") from None
    doc = bench.to_json(suite, results, episodes=args.episodes, max_steps=args.max_steps, seed=args.seed)
    checks = gate.check_requirements(doc, requirements, scope=args.require_on, strict=args.strict)
    if baseline is not None:
        try:
            regressions = gate.check_regressions(doc, baseline, alpha=args.alpha)
        except gate.GateError as e:
            raise UsageError(f"argument --baseline: {e}") from None
        if not args.require_no_regression:
            # Reported, but not failing the run.
            regressions = [
                gate.Check(c.kind, c.name, c.policy, c.family, "skip", f"not required: {c.message}")
                if c.failed
                else c
                for c in regressions
            ]
        checks += regressions
    if args.out:
        with open(os.path.join(args.out, "results.json"), "w", encoding="utf-8") as f:
            json.dump(doc, f)
        rows = bench.to_csv_rows(results)
        with open(os.path.join(args.out, "results.csv"), "w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        from asv_gym import plotting

        paths = plotting.benchmark_figures(results, args.out)
        if args.html:
            paths.append(
                _write_report(doc, os.path.join(args.out, "report.html"), "results.json", args.gallery)
            )
        if not args.quiet:
            print(f"wrote results.json, results.csv and {len(paths)} figures to {args.out}/", file=sys.stderr)
    if args.junit:
        with open(args.junit, "w", encoding="utf-8") as f:
            f.write(gate.to_junit(checks, suite.id))
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(gate.to_markdown(checks, suite.id))
    if args.quiet:
        pass
    elif args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(f"suite {suite.id} v{suite.version}; 95 % intervals in brackets")
        print(bench.format_table(results))
        titles = {
            "pooled": "All families pooled, `tight` and the generalisation families apart:",
            "generalisation": "The generalisation families pooled:",
        }
        if len(suite.families) > 1:
            for key, pool in bench.pools(suite, results).items():
                print(f"\n{titles[key]}")
                print(bench.format_table(pool))
    if checks:
        for c in checks:
            if c.failed and not args.quiet:
                print(f"FAIL {c.policy} / {c.family}: {c.name}: {c.message}", file=sys.stderr)
        print(gate.verdict(checks), file=sys.stdout if args.quiet else sys.stderr)
        return 1 if any(c.failed for c in checks) else 0
    return 0


def _write_report(doc: dict[str, Any], path: str, results_path: str, per_policy: int) -> str:
    """Writes the HTML report of ``doc`` to ``path``; returns the path."""
    from asv_gym.bench import html

    failures = html.choose_failures(doc, per_policy)
    html.draw_stills(doc, failures)
    with open(path, "w", encoding="utf-8") as f:
        f.write(html.page(doc, failures, results_path))
    return path


def _report(args: argparse.Namespace) -> int:
    doc = _read_results(args.results, "RESULTS")
    _suite_of(doc, "RESULTS")
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(args.results)), "report.html")
    _writable_folder(os.path.dirname(os.path.abspath(out)), "--out")
    path = _write_report(doc, out, args.results, args.gallery)
    print(f"wrote {path}")
    return 0


def _is_int(v: Any, lo: int) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= lo


def _check_rerunnable(doc: dict[str, Any], suite: Any, flag: str) -> None:
    """Raises a usage error naming the field unless ``doc``'s run settings and failure lists
    have the shapes ``asv-gym benchmark --out`` writes and its families are ``suite``'s."""

    def bad(field: str, value: Any, want: str) -> UsageError:
        return UsageError(f"argument {flag}: invalid `{field}` = {value!r}: {want}")

    run = doc.get("run", {})
    if not isinstance(run, dict):
        raise bad("run", run, "expected an object of the run's settings")
    if run.get("episodes") is not None and not _is_int(run["episodes"], 1):
        raise bad("run.episodes", run["episodes"], "expected a positive integer or null")
    for key, lo in (("max_steps", 1), ("seed", 0)):
        if key in run and not _is_int(run[key], lo):
            raise bad(f"run.{key}", run[key], f"expected an integer of at least {lo}")
    names = {f.name for f in suite.families}
    for k, row in enumerate(doc["results"]):
        if row["family"] not in names:
            raise bad(f"results[{k}].family", row["family"], f"not a family of {suite.id}")
        failures = row.get("failures", [])
        if not isinstance(failures, list):
            raise bad(f"results[{k}].failures", failures, "expected a list")
        for j, f in enumerate(failures):
            where = f"results[{k}].failures[{j}]"
            if not isinstance(f, dict):
                raise bad(where, f, "expected an object")
            checks = (
                ("seed", _is_int(f.get("seed"), 0), "an integer of at least 0"),
                ("steps", _is_int(f.get("steps"), 0), "an integer of at least 0"),
                ("moment_s", isinstance(f.get("moment_s"), int | float) and math.isfinite(f["moment_s"]),
                 "a finite number of seconds"),
                ("end_reason", isinstance(f.get("end_reason"), str), "a string"),
                ("what", isinstance(f.get("what"), list) and all(isinstance(w, str) for w in f["what"]),
                 "a list of strings"),
            )  # fmt: skip
            for key, ok, want in checks:
                if not ok:
                    raise bad(f"{where}.{key}", f.get(key), f"expected {want}")


def _suite_of(doc: dict[str, Any], flag: str) -> Any:
    """The suite a results document ran, checked to be the version this asv-gym has, and the
    document checked to rerun there."""
    from asv_gym import suites

    try:
        suite = suites.get_suite(str(doc["suite"]))
    except (KeyError, ValueError) as e:
        raise UsageError(f"argument {flag}: {e}") from None
    if doc.get("suite_version") != suite.version:
        raise UsageError(
            f"argument {flag}: it ran suite {suite.id!r} version {doc.get('suite_version')!r}; this "
            f"asv-gym has version {suite.version}, whose episodes differ: they cannot be rerun"
        )
    if doc.get("verdicts_version", 1) != _core.VERDICTS_VERSION:
        print(
            f"asv-gym: note: the results were judged by rule verdicts version "
            f"{doc.get('verdicts_version', 1)}, this asv-gym by version {_core.VERDICTS_VERSION}: the "
            "episodes rerun the same, but may be judged otherwise",
            file=sys.stderr,
        )
    _check_rerunnable(doc, suite, flag)
    return suite


def _replay(args: argparse.Namespace) -> int:
    from asv_gym import policies, replay

    doc = _read_results(args.results, "RESULTS")
    suite = _suite_of(doc, "RESULTS")
    ran = list(dict.fromkeys(r["policy"] for r in doc["results"]))
    spec = args.policy if args.policy is not None else (ran[0] if len(ran) == 1 else None)
    if spec is None:
        raise UsageError(f"argument --policy: the results hold several policies; choose one of {ran}")
    if spec not in ran:
        raise UsageError(f"argument --policy: {spec!r} is not in the results (they hold {ran})")
    family = next((f for f in suite.families if f.name == args.family), None)
    if family is None:
        raise UsageError(
            f"argument --family: {args.family!r} is not a family of {suite.id} "
            f"(its families: {', '.join(f.name for f in suite.families)})"
        )
    settings = doc.get("run") or {}
    episodes = settings.get("episodes")
    max_steps = settings.get("max_steps", _core.task_defaults()["max_steps"])
    out = args.out or f"replay-{family.name}-{args.seed}.gif"
    still = args.still or os.path.splitext(out)[0] + "-moment.png"
    for path, flag in ((out, "--out"), (still, "--still")):
        _writable_folder(os.path.dirname(os.path.abspath(path)), flag)
    if os.path.splitext(out)[1].lower() not in (".gif", ".mp4"):
        raise UsageError(f"argument --out: {out!r} is neither a .gif nor an .mp4 file")
    try:
        _core.check_render(args.width, args.height, args.view)
    except ValueError as e:
        raise UsageError(f"argument --view: {e}") from None
    try:
        policy = policies.make_policy(spec, seed=int(settings.get("seed", 0)))
    except (ValueError, OSError) as e:
        raise UsageError(f"argument --policy: {e}") from None
    row = next((r for r in doc["results"] if r["policy"] == spec and r["family"] == family.name), None)
    stored = next((f for f in (row or {}).get("failures", []) if f.get("seed") == args.seed), None)
    common = {"episodes": episodes, "max_steps": max_steps}
    try:
        if stored is None:
            # No failure of this episode is listed: a first pass finds its moment.
            first = replay.watch(policy, suite, family, [args.seed], **common)[args.seed]
            at = replay.moment(first.metrics)
        else:
            at = float(stored["moment_s"])
    except ValueError as e:
        raise UsageError(f"argument --seed: {e}") from None
    window = (0.0, float("inf")) if args.full else (at - args.before, at + args.after)
    size = (args.width, args.height)
    seen = replay.watch(
        policy,
        suite,
        family,
        [args.seed],
        windows={args.seed: window},
        stills={args.seed: at},
        render_size=size,
        render_view_m=args.view,
        **common,
    )[args.seed]
    m = seen.metrics
    ended = (m.get("end_reason"), m.get("steps"))
    if stored is not None and ended != (stored["end_reason"], stored["steps"]):
        print(
            f"asv-gym: error: the rerun ended {ended[0]} after {ended[1]} steps; the results say "
            f"{stored['end_reason']} after {stored['steps']}: the policy or the simulator changed",
            file=sys.stderr,
        )
        return 1
    replay.write_video(seen.frames, out, args.fps)
    if seen.still is not None:
        replay.write_still(seen.still, still)
    what = ", ".join(stored["what"]) if stored is not None else m.get("end_reason")
    print(f"{suite.id}/{family.name} seed {args.seed}, {spec}: {what}; moment at {at:.0f} s")
    print(f"wrote {out} ({len(seen.frames)} frames, steps {seen.steps[0]}-{seen.steps[-1]}) and {still}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from asv_gym.replay import AFTER_S, BEFORE_S

    parser = argparse.ArgumentParser(
        prog="asv-gym",
        description="River ASV simulator with the COLREGs-compliant APF planner of Mei and Arshad.",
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
            "grounding and near-miss rates, the COLREGs rule scores (Rules 14, 13, 17, 15, 2(b), 9, 8), "
            "the paper's eq. 10 starboard share, CPA distances, RMS offset, progress, time and return, with "
            "95 % intervals clustered by river."
        ),
    )
    b.add_argument(
        "--suite", default="quick", help="paper, standard, standard-train or quick (default: quick)"
    )
    b.add_argument(
        "--policy",
        action="append",
        help=f"{', '.join(_core.planner_methods())}, random, sb3:PATH or rllib:PATH; repeat for several",
    )
    b.add_argument(
        "--episodes",
        type=_int_in(1, _core.MAX_ENVS),
        default=None,
        help="episodes per family (default: the suite's; each family runs as one vector env)",
    )
    max_steps = _core.task_defaults()["max_steps"]
    b.add_argument(
        "--max-steps",
        type=_int_in(1, 2**32 - 1),
        default=max_steps,
        help=f"control steps per episode (default: {max_steps})",
    )
    b.add_argument("--seed", type=_int_in(0, 2**63 - 1), default=0, help="seed of the random policy")
    b.add_argument(
        "--ray",
        metavar="ADDRESS",
        default=None,
        help="run the policy × family jobs on the Ray cluster at ADDRESS (auto, HOST:PORT, ray://HOST:PORT; "
        "'local' starts one here); the same results as without it; needs the ray extra",
    )
    b.add_argument("--json", action="store_true", help="print the results as one JSON object")
    b.add_argument("--out", default=None, help="folder for results.json, results.csv and figures")
    b.add_argument("--html", action="store_true", help="write the HTML report to --out as report.html")
    b.add_argument(
        "--gallery",
        type=_int_in(0, 1000),
        default=6,
        help="failures shown per policy in the HTML report, each rerun for its still (default 6)",
    )
    g = b.add_argument_group(
        "CI gate",
        "Exit status 0 when every check holds, 1 when one fails (listed on stderr), 2 on a usage error.",
    )
    g.add_argument(
        "--require",
        action="append",
        metavar="METRIC<=VALUE",
        help="a requirement such as collision_rate<=0.01 or rule_14>=0.9 (METRIC: a JSON key of a "
        "result row; OP: <=, <, >=, >); repeat for several",
    )
    g.add_argument(
        "--require-on",
        choices=("pooled", "each-family"),
        default="pooled",
        help="check requirements on each policy's pooled row (default) or on every family's row",
    )
    g.add_argument(
        "--strict",
        action="store_true",
        help="check the 95 %% bound that makes the claim (upper for <=, lower for >=), not the estimate",
    )
    g.add_argument(
        "--baseline", metavar="RESULTS.json", help="a stored results.json of the same suite version"
    )
    g.add_argument(
        "--require-no-regression",
        action="store_true",
        help="fail when a metric got significantly worse than in --baseline (otherwise only reported)",
    )
    g.add_argument(
        "--alpha", type=float, default=0.05, help="level of the one-sided regression tests (default 0.05)"
    )
    g.add_argument("--junit", metavar="PATH", help="write a JUnit XML report, one test case per check")
    g.add_argument("--markdown", metavar="PATH", help="write a Markdown summary, failures first")
    g.add_argument("--quiet", action="store_true", help="print only the verdict line")
    b.set_defaults(func=_benchmark)
    r = sub.add_parser(
        "replay",
        help="rerun one episode of a benchmark's results and write it as a GIF or MP4",
        description=(
            "Reruns one episode of RESULTS (a results.json of `asv-gym benchmark --out`) "
            "deterministically, stepping its family as the benchmark did, and writes the frames around "
            "its moment (the collision or grounding, else the CPA of its first broken encounter, else of "
            "its closest one) as a GIF or MP4 and a still of the moment as a PNG."
        ),
    )
    r.add_argument("results", metavar="RESULTS", help="a results.json written by asv-gym benchmark --out")
    r.add_argument("--policy", help="the policy, as given to the benchmark (default: the only one)")
    r.add_argument("--family", required=True, help="the family of the suite")
    r.add_argument("--seed", type=_int_in(0, 2**64 - 1), required=True, help="the episode's seed")
    r.add_argument("--out", help="the .gif or .mp4 to write (default: replay-FAMILY-SEED.gif)")
    r.add_argument("--still", help="the .png of the moment (default: beside --out, ending -moment.png)")
    r.add_argument(
        "--before", type=_seconds, default=BEFORE_S, help=f"seconds before the moment ({BEFORE_S:g})"
    )
    r.add_argument("--after", type=_seconds, default=AFTER_S, help=f"seconds after the moment ({AFTER_S:g})")
    r.add_argument("--full", action="store_true", help="show the whole episode")
    r.add_argument("--fps", type=_positive, default=10.0, help="frames per second of the video (default 10)")
    r.add_argument("--width", type=_int_in(16, 4096), default=640, help="frame width, pixels (default 640)")
    r.add_argument("--height", type=_int_in(16, 4096), default=480, help="frame height, pixels (default 480)")
    r.add_argument("--view", type=_positive, default=200.0, help="metres across a frame (default 200)")
    r.set_defaults(func=_replay)
    h = sub.add_parser(
        "report",
        help="write the HTML report of a benchmark's results",
        description=(
            "Writes one self-contained HTML page from RESULTS (a results.json of `asv-gym benchmark "
            "--out`): per-rule charts with 95 %% intervals for every policy, the pooled and per-family "
            "tables, and a gallery of failures, each with a still of its moment (rerun) and the command "
            "that replays it."
        ),
    )
    h.add_argument("results", metavar="RESULTS", help="a results.json written by asv-gym benchmark --out")
    h.add_argument("--out", help="the .html to write (default: report.html beside RESULTS)")
    h.add_argument(
        "--gallery", type=_int_in(0, 1000), default=6, help="failures shown per policy (default 6)"
    )
    h.set_defaults(func=_report)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; bad arguments and bad input (a model file, a suite name) exit with
    status 2 and one ``asv-gym: error:`` line, never a traceback."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except UsageError as e:
        parser.exit(2, f"{parser.prog}: error: {e}\n")
    except (ValueError, TypeError, OSError) as e:
        parser.exit(2, f"{parser.prog}: error: {e}\n")
    return code
