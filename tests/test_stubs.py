"""``_core.pyi`` describes the native module: mypy's stubtest checks every name, signature,
class and ``__all__`` of the stub against the compiled module (pyo3's text signatures), so a
function added, removed or given another parameter in the bindings alone fails here."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def test_stubtest_finds_the_stub_true_to_the_module(tmp_path: Path) -> None:
    # Run outside the checkout, so that the installed package (its compiled core) is the one checked.
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "asv_gym._core"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
