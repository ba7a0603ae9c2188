"""Shared fixtures."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest

from asv_gym import paper


@pytest.fixture(scope="session")
def paper_report() -> paper.Report:
    return paper.run_paper()


@pytest.fixture(scope="session", autouse=True)
def sb3_log_folder(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Keeps stable-baselines3's default loggers out of the system's temporary folder: an SB3
    model trained without ``set_logger`` makes an ``SB3-<date>`` folder there, or in
    ``SB3_LOGDIR`` where that is set (inherited by the tests' subprocesses too)."""
    before = os.environ.get("SB3_LOGDIR")
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3"))
    yield
    if before is None:
        del os.environ["SB3_LOGDIR"]
    else:
        os.environ["SB3_LOGDIR"] = before
