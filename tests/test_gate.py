"""The CI gate: requirements, strict bounds, regressions against a stored run, JUnit and Markdown."""

from __future__ import annotations

import copy
import json
import os
import pathlib
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np
import pytest
import xmlschema

from asv_gym import bench, cli, gate, policies, suites
from tests.records import episode

SCHEMA = xmlschema.XMLSchema(pathlib.Path(__file__).parent / "data" / "junit.xsd")


def doc_of(*families: list[dict[str, Any]], policy: str = "p", version: int = 1) -> dict[str, Any]:
    """A results document of hand-made episodes, one family per list."""
    suite = suites.Suite("hand", version, tuple(suites.Family(f"f{k}") for k in range(len(families))))
    results = [
        bench.FamilyResult(policy, f"f{k}", list(range(len(eps))), eps) for k, eps in enumerate(families)
    ]
    return bench.to_json(suite, results)


# Family f0: 1 collision in 20 episodes; family f1: none in 20.
ONE_IN_20 = [episode(collision=True)] + [episode() for _ in range(19)]
NONE_IN_20 = [episode() for _ in range(20)]


def test_a_requirement_that_holds_passes_and_one_that_fails_names_everything() -> None:
    doc = doc_of(ONE_IN_20, NONE_IN_20)
    (ok,) = gate.check_requirements(doc, [gate.Requirement.parse("collision_rate <= 0.05")])
    assert ok.status == "pass" and ok.family == "pooled"  # 1 in 40 pooled
    checks = gate.check_requirements(
        doc, [gate.Requirement.parse("collision_rate<0.04")], scope="each-family"
    )
    assert [c.status for c in checks] == ["fail", "pass"]
    bad = checks[0]
    assert (bad.policy, bad.family, bad.name) == ("p", "f0", "collision_rate<0.04")
    assert "0.05" in bad.message and "< 0.04" in bad.message  # the value and the bound


def test_strict_checks_the_bound_that_makes_the_claim() -> None:
    doc = doc_of(ONE_IN_20)
    row = doc["results"][0]["collision_rate"]
    assert row["lo"] < row["value"] < row["hi"]
    upper = gate.Requirement("collision_rate", "<=", (row["value"] + row["hi"]) / 2)
    assert gate.check_requirements(doc, [upper], scope="each-family")[0].status == "pass"
    assert gate.check_requirements(doc, [upper], scope="each-family", strict=True)[0].status == "fail"
    # A score that must stay high is held to its lower bound.
    low = row["lo"] / 2 + row["value"] / 2
    lower = gate.Requirement("collision_rate", ">=", low)
    assert gate.check_requirements(doc, [lower], scope="each-family")[0].status == "pass"
    assert gate.check_requirements(doc, [lower], scope="each-family", strict=True)[0].status == "fail"


def test_rows_without_data_skip_and_a_requirement_nothing_could_check_fails() -> None:
    doc = doc_of(NONE_IN_20)  # no encounters at all
    (c,) = gate.check_requirements(doc, [gate.Requirement.parse("rule_14>=0.9")])
    assert c.status == "fail" and "no row had data" in c.message


@pytest.mark.parametrize("text", ["collision<=0.1", "collision_rate=0.1", "collision_rate<=x", "rms<=nan"])
def test_bad_requirements_are_usage_errors_listing_the_metrics(text: str) -> None:
    with pytest.raises(gate.GateError) as info:
        gate.Requirement.parse(text)
    if text.startswith("collision<"):
        assert "collision_rate" in str(info.value) and "rule_14" in str(info.value)


def test_a_baseline_of_another_suite_version_is_refused() -> None:
    with pytest.raises(gate.GateError, match="version"):
        gate.check_regressions(doc_of(NONE_IN_20), doc_of(NONE_IN_20, version=2))


def noisy(sigma: float) -> policies.Policy:
    rng = np.random.default_rng(7)
    expert = policies.make_policy("colreg-apf")
    return policies.Policy(
        "colreg-apf",
        lambda obs, venv: np.clip(expert.act(obs, venv) + rng.normal(0, sigma, (len(obs), 1)), -1, 1).astype(
            np.float32
        ),
    )


def test_a_synthetic_regression_is_flagged_and_a_rerun_is_not() -> None:
    suite = suites.Suite(
        "gate-test",
        1,
        (
            suites.Family(
                "static", params={"static_obstacles": [2, 3], "targets": [0, 0], "max_current": 0.0}
            ),
        ),
    )
    run = lambda p: bench.to_json(suite, bench.run_suite([p], suite, episodes=40, progress=False))  # noqa: E731
    base = run(policies.make_policy("colreg-apf"))
    again = run(policies.make_policy("colreg-apf"))
    assert not [c for c in gate.check_regressions(again, base) if c.failed]
    worse = run(noisy(1.0))
    failed = {c.name for c in gate.check_regressions(worse, base) if c.failed}
    assert "no regression in collision_rate" in failed, failed  # 0 of 40 collided before
    assert failed <= {f"no regression in {m.name}" for m in bench.METRICS if m.better is not None}


def test_rates_are_compared_with_a_one_sided_test() -> None:
    base = doc_of([episode() for _ in range(100)])
    many = doc_of([episode(collision=k < 10) for k in range(100)])
    few = doc_of([episode(collision=k < 1) for k in range(100)])
    name = "no regression in collision_rate"
    by = lambda checks: {c.name: c for c in checks if c.family == "f0"}  # noqa: E731
    assert by(gate.check_regressions(many, base))[name].failed  # 0 -> 10 in 100
    assert not by(gate.check_regressions(few, base))[name].failed  # 0 -> 1 in 100: not significant
    assert not by(gate.check_regressions(base, many))[name].failed  # better is never a regression


def test_junit_validates_and_counts_the_checks(tmp_path: os.PathLike[str]) -> None:
    doc = doc_of(ONE_IN_20, NONE_IN_20)
    checks = gate.check_requirements(
        doc,
        [gate.Requirement.parse("collision_rate<=0.01"), gate.Requirement.parse("rule_14>=0.5")],
        scope="each-family",
    )
    checks += gate.check_regressions(doc, doc)
    text = gate.to_junit(checks, "hand & <friends>")
    SCHEMA.validate(text)
    root = ET.fromstring(text)
    cases = root.findall("./testsuite/testcase")
    assert len(cases) == len(checks)
    assert int(root.get("failures", "-1")) == len(root.findall(".//failure")) == sum(c.failed for c in checks)
    assert root.findall(".//failure")[0].get("message", "").startswith("collision_rate")


def test_markdown_is_a_table_with_failures_first() -> None:
    doc = doc_of(ONE_IN_20, NONE_IN_20)
    checks = gate.check_requirements(
        doc, [gate.Requirement.parse("collision_rate<=0.01")], scope="each-family"
    )
    lines = gate.to_markdown(checks, "hand").splitlines()
    assert lines[0].startswith("### ") and "FAIL" in lines[0]
    table = [ln for ln in lines if ln.startswith("|")]
    assert table[1] == "|---|---|---|---|---|"
    assert all(ln.count("|") - ln.count("\\|") == 6 for ln in table)
    assert "FAIL" in table[2] and "pass" in table[-1]


def run_cli(argv: list[str]) -> int:
    try:
        return cli.main(argv)
    except SystemExit as e:
        return int(e.code or 0)


def test_cli_exit_status_reports_and_baseline(
    tmp_path: os.PathLike[str], capsys: pytest.CaptureFixture[str]
) -> None:
    folder = os.fspath(tmp_path)
    common = ["benchmark", "--suite", "quick", "--policy", "colreg-apf", "--episodes", "3"]
    junit, md, out = (os.path.join(folder, n) for n in ("r.xml", "r.md", "out"))
    assert run_cli([*common, "--require", "progress>=0.0", "--out", out, "--quiet"]) == 0
    assert capsys.readouterr().out.strip().startswith("PASS")
    code = run_cli([*common, "--require", "collision_rate<=-1", "--junit", junit, "--markdown", md])
    assert code == 1
    err = capsys.readouterr().err
    assert "FAIL colreg-apf / pooled: collision_rate<=-1" in err
    SCHEMA.validate(junit)
    assert "FAIL" in pathlib.Path(md).read_text(encoding="utf-8")
    baseline = os.path.join(out, "results.json")
    assert run_cli([*common, "--baseline", baseline, "--require-no-regression", "--quiet"]) == 0
    stale = json.loads(pathlib.Path(baseline).read_text(encoding="utf-8"))
    stale["suite_version"] = 0
    stale_path = os.path.join(folder, "stale.json")
    pathlib.Path(stale_path).write_text(json.dumps(stale), encoding="utf-8")
    assert run_cli([*common, "--baseline", stale_path]) == 2
    assert "version" in capsys.readouterr().err
    assert run_cli([*common, "--require", "nope<=1"]) == 2
    assert run_cli([*common, "--require-no-regression"]) == 2


def test_results_json_carries_pooled_rows_and_the_data_behind_each_metric() -> None:
    doc = doc_of(ONE_IN_20, NONE_IN_20)
    assert [r["family"] for r in doc["pooled"]] == ["pooled"]
    data = doc["pooled"][0]["data"]
    assert (data["collision_rate"]["successes"], data["collision_rate"]["n"]) == (1, 40)
    assert sum(data["collision_rate"]["hits"]) == 1 and len(data["collision_rate"]["clusters"]) == 40
    assert len(data["rms_offset_m"]["values"]) == 40
    assert set(data) == {"cluster_labels"} | {m.name for m in bench.METRICS}
    # Each unit's cluster is an index into the row's labels, the labels in order of appearance.
    clusters = data["collision_rate"]["clusters"]
    assert list(dict.fromkeys(clusters)) == list(range(len(data["cluster_labels"])))
    # The summary is recomputed from the data exactly.
    for m in bench.METRICS:
        again = bench.interval(m, copy.deepcopy(data[m.name])).as_dict()
        assert again == doc["pooled"][0][m.name]
        labels = [data["cluster_labels"][k] for k in data[m.name].get("clusters", [])]
        named = bench.interval(m, {**data[m.name], "clusters": labels}).as_dict()
        assert named == again, m.name
