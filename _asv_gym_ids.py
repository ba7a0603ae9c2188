"""asv-gym's Gymnasium ids, registered in every Python process that imports Gymnasium.

Gymnasium 1.x has no plugin entry points (its 0.x ``gymnasium.envs`` group was removed in 1.0), so
a fresh process — a ``SubprocVecEnv`` or ``AsyncVectorEnv`` worker under the spawn or forkserver
start method — knows ``asv_gym/River-v0`` only if something imports asv_gym there first. The
``asv_gym_ids.pth`` file installed beside this module makes the interpreter call :func:`install`
at start-up; it adds an import hook that registers the ids (with string entry points, so asv_gym
itself is imported only when an env is made) the moment Gymnasium is imported. It costs nothing in
a process that never imports Gymnasium, and ``ASV_GYM_NO_IMPORT_HOOK=1`` (any value but ``0``,
``false`` or ``no``) turns it off.

This module is the one place the ids are written; ``asv_gym`` registers them through it too.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import os
import sys
import warnings
from collections.abc import Sequence
from types import ModuleType
from typing import Any

# No `max_episode_steps`: the task truncates episodes itself at its `max_steps` setting (with
# `end_reason == "step-limit"` in the metrics), so there is one truncation mechanism and
# `gymnasium.make(..., max_steps=N)` runs N steps.
IDS: dict[str, dict[str, str]] = {
    "asv_gym/River-v0": {
        "entry_point": "asv_gym.env:RiverEnv",
        "vector_entry_point": "asv_gym.vector:RiverVectorEnv",
    },
    "asv_gym/RiverDiscrete-v0": {
        "entry_point": "asv_gym.env:make_discrete",
        "vector_entry_point": "asv_gym.vector:make_discrete_vector",
    },
}


def register(gymnasium: Any) -> None:
    """Registers the ids not yet in ``gymnasium``'s registry (so a second call warns of nothing)."""
    for env_id, entry_points in IDS.items():
        if env_id not in gymnasium.envs.registry:
            gymnasium.register(id=env_id, **entry_points)


class _RegisterAfterImport(importlib.abc.MetaPathFinder):
    """Finds nothing itself: on each lookup of ``gymnasium`` it wraps the loader that would run
    the module, so that :func:`register` runs right after it; once that has happened it leaves
    ``sys.meta_path``. A lookup that only probes (``importlib.util.find_spec("gymnasium")``) and
    runs nothing leaves it in place for the real import."""

    def __init__(self) -> None:
        self._looking = False

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname != "gymnasium" or self._looking:
            return None
        self._looking = True
        try:
            spec = importlib.util.find_spec(fullname)
        finally:
            self._looking = False
        loader = spec.loader if spec is not None else None
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        run = loader.exec_module
        finder = self

        def exec_module(module: ModuleType) -> None:
            run(module)
            if finder in sys.meta_path:
                sys.meta_path.remove(finder)
            try:
                register(module)
            except Exception as e:  # never break the import of Gymnasium itself
                warnings.warn(f"asv-gym could not register its Gymnasium ids: {e!r}", stacklevel=2)

        loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


def install() -> None:
    """Called by ``asv_gym_ids.pth`` at interpreter start-up."""
    if os.environ.get("ASV_GYM_NO_IMPORT_HOOK", "0").strip().lower() not in ("", "0", "false", "no"):
        return
    if "gymnasium" in sys.modules:
        register(sys.modules["gymnasium"])
    elif not any(isinstance(f, _RegisterAfterImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _RegisterAfterImport())
