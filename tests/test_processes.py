"""The plain ids in fresh worker processes (``asv_gym_ids.pth``, installed with the package):
SB3's ``make_vec_env`` with ``SubprocVecEnv`` under forkserver (SB3's default) and spawn trains, and
Gymnasium's ``AsyncVectorEnv`` makes the env, from a main module that never imports asv_gym."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent

TRAIN = """
import sys
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv

if __name__ == "__main__":
    venv = make_vec_env(
        "asv_gym/River-v0", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv,
        vec_env_kwargs={"start_method": sys.argv[1]},
    )
    assert "asv_gym" not in sys.modules
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=128, n_epochs=1, device="cpu", seed=0)
    model.learn(total_timesteps=2048)
    assert model.num_timesteps >= 2048
    venv.close()
    print("trained", model.num_timesteps)
"""


def run(args: list[str], tmp_path: Path, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *args],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, **env},
    )


@pytest.mark.parametrize("start_method", ["forkserver", "spawn"])
def test_sb3_subprocvecenv_trains_on_the_plain_id(start_method: str, tmp_path: Path) -> None:
    script = tmp_path / "train.py"
    script.write_text(TRAIN)
    done = run([str(script), start_method], tmp_path)
    assert done.returncode == 0 and "trained" in done.stdout, done.stderr[-3000:]


def test_async_vector_env_makes_the_plain_id_and_needs_the_hook_for_it(tmp_path: Path) -> None:
    done = run([str(HERE / "fresh_processes.py")], tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    # Without the hook the workers do not know the namespace: the hook is what the test measures.
    off = run([str(HERE / "fresh_processes.py")], tmp_path, ASV_GYM_NO_IMPORT_HOOK="1")
    assert off.returncode != 0 and "NamespaceNotFound" in off.stderr, off.stderr[-3000:]


def test_a_probe_for_gymnasium_before_importing_it_leaves_the_hook_in_place(tmp_path: Path) -> None:
    # Libraries test for optional dependencies with find_spec; the ids must survive that.
    probe = (
        "import importlib.util; importlib.util.find_spec('gymnasium'); import gymnasium; "
        "assert 'asv_gym/River-v0' in gymnasium.envs.registry"
    )
    done = run(["-c", probe], tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    off = run(["-c", probe], tmp_path, ASV_GYM_NO_IMPORT_HOOK="1")
    assert off.returncode != 0
