"""Run in the root of a checkout without a compiled core, by a Python that has the asv_gym wheel
installed (the wheel stage of ``.ci/run``): the source folder shadows the installed package, and
importing it must raise an ``ImportError`` that says what to do, naming the folder."""

from __future__ import annotations

import os
import sys

if __name__ == "__main__":
    sys.path.insert(0, os.getcwd())
    try:
        import asv_gym  # noqa: F401
    except ImportError as e:
        message = str(e)
        assert "pip install -e ." in message and os.getcwd() in message, message
        assert type(e) is ImportError, type(e)  # not the bare ModuleNotFoundError of `_core`
        print("shadowed import: the source folder says how to fix it")
    else:
        raise AssertionError("the source folder without a compiled core imported")
