"""Replays: an episode of a benchmark's results reruns exactly (every metric as the benchmark
recorded it), the video holds the frames of the window around its moment, the still is the
moment's frame, and bad requests get one clear error."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from asv_gym import bench, policies, replay, suites
from asv_gym.cli import main

SUITE = suites.get_suite("quick")
FAMILY = next(f for f in SUITE.families if f.name == "static")
EPISODES = 6


def same_episode(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """The benchmark's record of an episode and a rerun's, the labels the harness adds apart."""
    return {k: v for k, v in a.items() if k not in ("seed", "river", "cluster")} == b


def benchmark(out: Path, policy: str) -> Path:
    assert main(["benchmark", "--suite", "quick", "--policy", policy, "--episodes", str(EPISODES),
                 "--out", str(out), "--quiet"]) == 0  # fmt: skip
    return out / "results.json"


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A results.json of the random policy (which collides and grounds) on quick."""
    return benchmark(tmp_path_factory.mktemp("bench"), "random")


@pytest.fixture(scope="module")
def clean_results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A results.json of colreg-apf on quick (which fails in few episodes)."""
    return benchmark(tmp_path_factory.mktemp("bench"), "colreg-apf")


def test_a_rerun_reproduces_every_episode_of_its_family_exactly() -> None:
    for spec in ("random", "colreg-apf"):
        policy = policies.make_policy(spec)
        ran = bench.run_family(policy, SUITE, FAMILY, episodes=EPISODES)
        seeds = ran.seeds
        watched = replay.watch(policies.make_policy(spec), SUITE, FAMILY, seeds, episodes=EPISODES)
        assert all(same_episode(ep, watched[ep["seed"]].metrics) for ep in ran.episodes), spec


def test_the_video_holds_the_window_and_the_still_the_moment(
    results: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = json.loads(results.read_text())
    row = next(r for r in doc["results"] if r["family"] == FAMILY.name)
    failure = row["failures"][0]
    assert any(w in ("collision", "grounding") for w in failure["what"]), failure
    seed, moment = failure["seed"], failure["moment_s"]
    out, still = tmp_path / "r.gif", tmp_path / "r.png"
    argv = ["replay", str(results), "--family", FAMILY.name, "--seed", str(seed), "--out", str(out),
            "--still", str(still), "--before", "20", "--after", "5"]  # fmt: skip
    assert main(argv) == 0
    # The steps from 20 s before the moment to the one that holds it, the episode's last.
    last = math.ceil(moment - 1e-6)
    shown = last - max(0, math.ceil(moment - 20 - 1e-6)) + 1
    assert f"({shown} frames, steps {last - shown + 1}-{last})" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert 1 < gif.n_frames <= shown  # Pillow merges identical frames
    watched = replay.watch(
        policies.make_policy("random"),
        SUITE,
        FAMILY,
        [seed],
        episodes=EPISODES,
        stills={seed: moment},
        windows={seed: (moment - 3, moment + 3)},
    )[seed]
    assert watched.still is not None
    with Image.open(still) as png:
        np.testing.assert_array_equal(np.asarray(png.convert("RGB")), watched.still)
    # The still is the frame of the step that holds the moment: the episode's last.
    assert watched.steps[-1] == failure["steps"] == math.ceil(moment - 1e-6)
    np.testing.assert_array_equal(watched.frames[-1], watched.still)
    assert watched.metrics["end_reason"] == failure["end_reason"]
    assert watched.metrics["steps"] == failure["steps"]


def test_an_episode_without_a_listed_failure_is_watched_from_its_first_step(
    clean_results: Path, tmp_path: Path
) -> None:
    doc = json.loads(clean_results.read_text())
    row = next(r for r in doc["results"] if r["family"] == FAMILY.name)
    listed = {f["seed"] for f in row["failures"]}
    seeds = SUITE.seeds(FAMILY, EPISODES)
    clean = [s for s in seeds if s not in listed]
    assert clean, "colreg-apf fails in every episode"
    seed = clean[0]
    out = tmp_path / "r.mp4"
    argv = ["replay", str(clean_results), "--policy", "colreg-apf", "--family", FAMILY.name,
            "--seed", str(seed), "--out", str(out), "--full", "--width", "320", "--height",
            "240"]  # fmt: skip
    assert main(argv) == 0
    import imageio.v2 as imageio

    with imageio.get_reader(str(out)) as video:
        assert video.get_data(0).shape == (240, 320, 3)
    # The first frame is the episode's start: the frame of a freshly reset family.
    watched = replay.watch(
        policies.make_policy("colreg-apf"),
        SUITE,
        FAMILY,
        [seed],
        episodes=EPISODES,
        windows={seed: (0.0, 0.0)},
    )[seed]
    fresh = bench.run.family_env(SUITE, FAMILY, seeds, 1000)
    fresh.reset(seed=seeds)
    assert watched.steps == [0]
    np.testing.assert_array_equal(watched.frames[0], fresh.frame(seeds.index(seed)))


@pytest.mark.parametrize(
    ("extra", "flag"),
    [
        (["--family", "static", "--seed", "7"], "--seed"),
        (["--family", "nowhere", "--seed", "7"], "--family"),
        (["--family", "static", "--seed", "7", "--policy", "vo"], "--policy"),
        (["--family", "static", "--seed", "7", "--out", "r.avi"], "--out"),
        (["--family", "static", "--seed", "7", "--fps", "0"], "--fps"),
        (["--family", "static", "--seed", "7", "--view", "0.5"], "--view"),
        (["--family", "static", "--seed", "-1"], "--seed"),
    ],
)
def test_a_bad_replay_request_names_its_flag(
    results: Path, extra: list[str], flag: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(["replay", str(results), *extra])
    err = capsys.readouterr().err.strip()
    assert info.value.code == 2 and "Traceback" not in err, err
    assert flag in err.splitlines()[-1], err


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: d["results"][0].update(failures=["x"]), "results[0].failures[0]"),
        (lambda d: d["results"][0].update(failures={"a": 1}), "results[0].failures"),
        (lambda d: d["results"][0]["failures"].append({"seed": 1}), "steps"),
        (lambda d: d.update(run=[1]), "run"),
        (lambda d: d["run"].update(episodes=0), "run.episodes"),
        (lambda d: d["run"].update(seed="abc"), "run.seed"),
        (lambda d: d["results"][0].update(family="nope"), "results[0].family"),
    ],
)
def test_a_malformed_results_document_is_refused_naming_the_field(
    results: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], change: Any, field: str
) -> None:
    doc = json.loads(results.read_text())
    change(doc)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    for argv in (["replay", str(bad), "--family", "static", "--seed", "7"], ["report", str(bad)]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        err = capsys.readouterr().err.strip()
        assert info.value.code == 2 and "Traceback" not in err, err
        assert field in err.splitlines()[-1], err


def test_results_of_another_suite_version_are_refused(
    results: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = json.loads(results.read_text())
    stale = tmp_path / "stale.json"
    stale.write_text(json.dumps({**doc, "suite_version": doc["suite_version"] - 1}))
    with pytest.raises(SystemExit) as info:
        main(["replay", str(stale), "--family", "static", "--seed", "7"])
    assert info.value.code == 2
    assert "cannot be rerun" in capsys.readouterr().err
