"""The paper's outcomes through the Python API and the ``asv-gym paper`` command."""

from __future__ import annotations

import json
import os
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from asv_gym import cli, paper
from asv_gym._core import builtin_scenario

D_0 = builtin_scenario("paper-overtaking")["planner"]["d_0"]


def runs_of(report: paper.Report, scenario: str, planner: str) -> paper.Run:
    (run,) = [r for r in report.runs if r.scenario == scenario and r.planner == planner]
    return run


@pytest.mark.parametrize("scenario", paper.SCENARIOS)
def test_colreg_apf_evades_everything_to_starboard(paper_report: paper.Report, scenario: str) -> None:
    run = runs_of(paper_report, scenario, "colreg-apf")
    assert not run.asv_collision
    assert [e["evaded_to"] for e in run.encounters] == ["starboard", "starboard"]
    assert all(e["min_distance_m"] >= D_0 for e in run.encounters)


def test_gecui_apf_evades_as_in_the_paper(paper_report: paper.Report) -> None:
    over = runs_of(paper_report, "paper-overtaking", "gecui-apf")
    assert [e["evaded_to"] for e in over.encounters] == ["port", "port"]
    head = runs_of(paper_report, "paper-head-on", "gecui-apf")
    assert head.encounters[0]["evaded_to"] == "port"


@pytest.mark.parametrize("scenario", paper.SCENARIOS)
@pytest.mark.parametrize("planner", paper.PLANNERS)
def test_runs_end_when_the_target_hits_the_obstacle(
    paper_report: paper.Report, scenario: str, planner: str
) -> None:
    run = runs_of(paper_report, scenario, planner)
    assert run.end_reason == "target-collision"
    events = run.world.events()
    assert events[-1]["kind"] == "target-collision"
    assert events[-1]["time_s"] == pytest.approx(run.world.time)


def test_encounter_types(paper_report: paper.Report) -> None:
    for planner in paper.PLANNERS:
        over = runs_of(paper_report, "paper-overtaking", planner)
        assert [e["encounter"] for e in over.encounters] == ["static", "overtaking"]
        head = runs_of(paper_report, "paper-head-on", planner)
        assert [e["encounter"] for e in head.encounters] == ["static", "head-on"]


def test_free_run_tracks_worse_on_the_bends(paper_report: paper.Report) -> None:
    run = runs_of(paper_report, *paper.FREE_RUN)
    assert run.end_reason == "end-of-reach"
    rms = run.rms_offsets()
    bend1, straight, bend2 = (rms[paper.stretch_key(lo, hi)] for lo, hi in paper.STRETCHES)
    assert bend1 is not None and straight is not None and bend2 is not None
    assert bend1 > straight and bend2 > straight


def test_table_reports_every_encounter(paper_report: paper.Report) -> None:
    table = paper.format_table(paper_report)
    assert table.count("starboard") >= 8
    assert "Passing sides matching the paper: 8 of 8" in table


def test_the_readme_and_docs_print_what_the_paper_run_prints(paper_report: paper.Report) -> None:
    """The README's encounter table and docs/paper.md's run table are this run's, line for line:
    a change to the simulator that moves a printed gap, time or offset must update them."""
    root = Path(__file__).resolve().parents[1]
    table = paper.format_table(paper_report).split("\n")
    rows = [line for line in table if line.startswith("paper-")]
    encounters = [line for line in rows if " obstacle " in line or " target " in line]
    runs = [line for line in rows if line not in encounters]
    assert len(encounters) == 8 and len(runs) == 5
    readme = (root / "README.md").read_text().split("\n")
    assert [line for line in readme if line in encounters] == encounters
    doc = (root / "docs" / "paper.md").read_text().split("\n")
    assert [line for line in doc if line in runs] == runs


def test_cli_json_and_figures(tmp_path: os.PathLike[str], capsys: pytest.CaptureFixture[str]) -> None:
    out = os.path.join(os.fspath(tmp_path), "figs")
    assert cli.main(["paper", "--json", "--out", out]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["runs"]) == 5
    for run in doc["runs"]:
        assert set(run) >= {
            "scenario",
            "planner",
            "asv_collision",
            "end_reason",
            "end_time_s",
            "rms_offset_m",
        }
        for e in run["encounters"]:
            assert e["kind"] in ("static", "target")
            assert e["evaded_to"] in ("port", "starboard")
            assert {"obstacle", "encounter", "min_distance_m", "cpa_time_s"} <= set(e)
    files = sorted(os.listdir(out))
    assert "overview.png" in files and len(files) == 6
    image = mpimg.imread(os.path.join(out, "paper-head-on_colreg-apf.png"))
    # A drawn figure, not a blank canvas.
    assert image.ndim == 3 and float(np.std(image[..., :3])) > 0.05


def test_module_entry_point_runs() -> None:
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "asv_gym", "paper", "--no-figures"], capture_output=True, text=True, check=True
    )
    assert "colreg-apf" in proc.stdout and "target-collision" in proc.stdout
