"""Shared fixtures."""

from __future__ import annotations

import pytest

from asv_gym import paper


@pytest.fixture(scope="session")
def paper_report() -> paper.Report:
    return paper.run_paper()
