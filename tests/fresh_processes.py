"""The Gymnasium ids in processes that never import asv_gym: run as a script (``python
tests/fresh_processes.py``, by the wheel stage of ``.ci/run`` and by ``tests/test_processes.py``),
so that its main module imports Gymnasium alone and each worker starts fresh."""

from __future__ import annotations

import sys

import gymnasium as gym
import numpy as np


def main() -> None:
    # The workers import only this file's imports; AsyncVectorEnv then makes one env here too.
    assert "asv_gym" not in sys.modules
    for context in ("spawn", "forkserver"):
        venv = gym.vector.AsyncVectorEnv([lambda: gym.make("asv_gym/River-v0", rays=0)] * 2, context=context)
        try:
            obs, _ = venv.reset(seed=0)
            obs, *_ = venv.step(np.zeros((2, 1), dtype=np.float32))
            assert obs.shape == (2, 15 + 6 * 4) and np.isfinite(obs).all()
        finally:
            venv.close()
    print("fresh processes: AsyncVectorEnv with spawn and forkserver made asv_gym/River-v0")


if __name__ == "__main__":
    main()
