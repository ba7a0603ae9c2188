"""The HTML report: one self-contained page (nothing from the network, no JavaScript) with a
chart per score, the pooled and per-family tables and a gallery of failures with their stills
and replay commands; opened in headless Chromium, screenshot taken and checked."""

from __future__ import annotations

import base64
import io
import os
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from asv_gym.bench import html
from asv_gym.cli import main
from asv_gym.style import PALETTE


class Elements(HTMLParser):
    """The tags, ids, classes and image sources of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.ids: set[str] = set()
        self.classes: list[str] = []
        self.images: list[str] = []
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        self.tags.append(tag)
        self.ids |= {a["id"]} if a.get("id") else set()
        self.classes += (a.get("class") or "").split()
        if tag == "img":
            self.images.append(a.get("src") or "")
        self.links += [v for k, v in attrs if k in ("href", "src") and v]


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    argv = ["benchmark", "--suite", "quick", "--policy", "random", "--policy", "colreg-apf",
            "--episodes", "3", "--out", str(out), "--html", "--gallery", "3", "--quiet"]  # fmt: skip
    assert main(argv) == 0
    return out / "report.html"


def test_the_page_is_self_contained_and_holds_every_part(report: Path) -> None:
    text = report.read_text(encoding="utf-8")
    page = Elements()
    page.feed(text)
    assert "script" not in page.tags
    assert all(link.startswith("data:image/png;base64,") for link in page.links), page.links
    assert {"rules", "pooled", "families", "gallery"} <= page.ids
    assert page.classes.count("chart") == len(html.CHARTS)
    assert page.tags.count("table") == 2
    # The random policy fails in every family; up to three of its failures are shown.
    assert page.classes.count("failure") >= 3
    assert len(page.images) == page.classes.count("failure")
    for src in page.images:
        with Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1]))) as still:
            assert still.size == (480, 360)
    assert text.count("asv-gym replay results.json --policy random --family") >= 3


def chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        if os.environ.get("CI"):
            pytest.fail("headless Chromium is not installed (.ci/run installs it)")
        pytest.skip("headless Chromium is not installed")
    return found


def test_chromium_draws_the_page_with_its_charts_and_stills(report: Path, tmp_path: Path) -> None:
    browser = chromium()
    flags = ["--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp_path / 'profile'}"]
    url = report.as_uri()
    dom = subprocess.run([browser, *flags, "--dump-dom", url], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    parsed = Elements()
    parsed.feed(dom.stdout)
    assert {"rules", "pooled", "families", "gallery"} <= parsed.ids
    assert parsed.classes.count("chart") == len(html.CHARTS)
    shot = tmp_path / "report.png"
    run = subprocess.run(
        [browser, *flags, f"--screenshot={shot}", "--window-size=1400,2400", url],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0 and shot.exists(), run.stderr[-2000:]
    with Image.open(shot) as image:
        pixels = np.asarray(image.convert("RGB")).reshape(-1, 3)
    water = np.array([int(PALETTE["water"][k : k + 2], 16) for k in (1, 3, 5)])
    # The stills were decoded and drawn: the river's water fills part of the page.
    assert (pixels == water).all(axis=1).sum() > 10_000
    # The charts' policy colours are drawn (the first policy's interval lines and dots).
    assert len(np.unique(pixels, axis=0)) > 200


def failure(family: str, seed: int, what: str) -> dict[str, Any]:
    return {"seed": seed, "what": [what], "moment_s": 10.0, "end_reason": "collision", "steps": 10}


def test_failures_are_chosen_worst_first_and_spread_over_families() -> None:
    doc = {
        "results": [
            {"policy": "p", "family": "a", "failures": [failure("a", 1, "rule_14 broken (target 0)"),
                                                         failure("a", 2, "collision"),
                                                         failure("a", 3, "collision")]},
            {"policy": "p", "family": "b", "failures": [failure("b", 4, "grounding")]},
            {"policy": "q", "family": "a", "failures": []},
        ]
    }  # fmt: skip
    chosen = html.choose_failures(doc, 2)
    assert [(f.family, f.seed) for f in chosen] == [("a", 2), ("b", 4)]
    four = [(f.family, f.seed) for f in html.choose_failures(doc, 4)]
    assert four == [("a", 2), ("a", 3), ("b", 4), ("a", 1)]
    assert html.choose_failures(doc, 0) == []


def test_a_chart_places_each_estimate_on_its_interval_and_says_where_there_is_none() -> None:
    rows = [
        {"policy": "p", "rule_14": {"value": 0.5, "lo": 0.25, "hi": 1.0}},
        {"policy": "q", "rule_14": {"value": None, "lo": None, "hi": None}},
    ]
    svg = html._chart("rule_14", "Rule 14", rows, {"p": "#0072B2", "q": "#E69F00"})
    # The axis runs over 194 px from x = 150: 0.5 at 247, the interval from 198.5 to 344.
    assert '<circle cx="247.0"' in svg
    assert 'x1="198.5"' in svg and 'x2="344.0"' in svg
    assert "no encounter judged" in svg
