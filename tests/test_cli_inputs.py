"""Every file argument's shape and every count's bound is checked before a benchmark runs, and
each error names its flag: exit status 2, one ``asv-gym: error: argument FLAG`` line, no
traceback, and no policy × family job started."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest

from asv_gym import bench
from asv_gym.cli import main

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "baselines" / "models" / "dagger" / "seed_0" / "model.zip"


@pytest.fixture(autouse=True)
def no_run(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the suite ran before the arguments were checked")

    monkeypatch.setattr(bench, "run_suite", refuse)


def usage_error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err.strip()
    assert info.value.code == 2 and "Traceback" not in err, err
    return err.splitlines()[-1]


@pytest.mark.parametrize(
    "content",
    [
        "[]",
        '"results.json"',
        "{}",
        "null",
        "7",
        '{"suite": "quick", "suite_version": 1, "results": [1]}',
        '{"suite": "quick", "suite_version": 1}',
    ],
)
def test_a_baseline_that_is_not_a_results_document_is_refused(
    content: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "baseline.json"
    path.write_text(content)
    line = usage_error(["benchmark", "--baseline", str(path), "--quiet"], capsys)
    assert "argument --baseline" in line and "not a results document" in line, line


@pytest.mark.parametrize("flag", ["--episodes", "--max-steps"])
def test_counts_beyond_their_bound_are_refused_at_once(flag: str, capsys: pytest.CaptureFixture[str]) -> None:
    line = usage_error(["benchmark", flag, str(10**12)], capsys)
    assert f"argument {flag}" in line, line


@pytest.mark.parametrize("flag", ["--junit", "--markdown"])
def test_a_report_path_that_is_a_folder_is_refused(
    flag: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line = usage_error(["benchmark", flag, str(tmp_path)], capsys)
    assert f"argument {flag}" in line and "is a folder" in line, line


def test_a_normalization_json_that_is_a_folder_names_the_policy(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(MODEL, tmp_path / "model.zip")
    (tmp_path / "normalization.json").mkdir()
    line = usage_error(["benchmark", "--policy", f"sb3:{tmp_path / 'model.zip'}"], capsys)
    assert "argument --policy" in line and "normalization.json" in line, line


def test_a_model_of_another_observation_size_names_the_policy(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from stable_baselines3 import PPO

    from asv_gym import RiverEnv

    PPO("MlpPolicy", RiverEnv(rays=5), n_steps=64, device="cpu").save(tmp_path / "model.zip")
    line = usage_error(["benchmark", "--policy", f"sb3:{tmp_path / 'model.zip'}"], capsys)
    assert "argument --policy" in line and "slots" in line and "rays" in line, line
