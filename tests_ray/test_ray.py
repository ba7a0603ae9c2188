"""Ray and RLlib: run by .ci/run in a virtual environment of its own (the ``ray`` extra pins
gymnasium 1.2.2), against a local Ray cluster started with ``ray start --head``."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import ray

from asv_gym import rllib
from asv_gym.vector import RiverVectorEnv

ROOT = Path(__file__).resolve().parents[1]
HEAD_ON = {
    "asv": {"station": 100.0},
    "targets": [{"station": 500.0, "direction": "upstream", "speed": 2.0, "conduct": "agent"}],
}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """A local Ray cluster (a head node with 4 logical CPUs, token authentication from
    conftest.py) and the driver connected to it."""
    ray_cli = shutil.which("ray", path=os.path.dirname(sys.executable))
    assert ray_cli is not None
    port = _free_port()
    subprocess.run(
        [
            ray_cli,
            "start",
            "--head",
            f"--port={port}",
            "--num-cpus=4",
            "--include-dashboard=false",
            "--disable-usage-stats",
        ],
        check=True,
        capture_output=True,
    )
    address = f"127.0.0.1:{port}"
    try:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
        yield address
    finally:
        ray.shutdown()
        subprocess.run([ray_cli, "stop", "--force"], check=False, capture_output=True)


def _benchmark(*args: str) -> dict[str, Any]:
    out = subprocess.run(
        [sys.executable, "-m", "asv_gym", "benchmark", "--json", *args],
        check=True,
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    doc: dict[str, Any] = json.loads(out.stdout)
    return doc


def _first_episodes(config: Any) -> list[tuple[list[int], np.ndarray]]:
    """Per remote EnvRunner: the seeds its environments were reset with, and their first
    observations."""
    algo = config.build_algo()

    def first(runner: Any) -> tuple[list[int], np.ndarray]:
        episodes = runner.sample(num_timesteps=4, explore=False)  # the seeded reset happens here
        return runner.env.env.seeds, np.stack([e.get_observations(0) for e in episodes])

    try:
        runners: list[tuple[list[int], np.ndarray]] = algo.env_runner_group.foreach_env_runner(
            first, local_env_runner=False
        )
        return runners
    finally:
        algo.stop()


def test_rllib_ppo_trains_on_the_native_vector_env_and_its_checkpoint_is_a_benchmark_policy(
    cluster: str, tmp_path: Path
) -> None:
    config = rllib.ppo_config(env_runners=2, envs_per_runner=4, rollout_steps=32, seed=1)
    algo = config.build_algo()
    try:
        kinds = algo.env_runner_group.foreach_env_runner(
            lambda r: (type(r.env.unwrapped).__name__, r.env.num_envs), local_env_runner=False
        )
        assert kinds == [("RiverVectorEnv", 4), ("RiverVectorEnv", 4)]
        for _ in range(2):
            result = algo.train()
        assert result["env_runners"]["num_env_steps_sampled_lifetime"] >= 2 * 2 * 4 * 32
        path = algo.save(str(tmp_path / "checkpoint")).checkpoint.path
    finally:
        algo.stop()
    policy = rllib.load_policy(path)
    venv = RiverVectorEnv(3)
    obs, _ = venv.reset(seed=0)
    actions = policy(obs)
    assert actions.shape == (3, 1) and actions.dtype == np.float32 and np.all(np.abs(actions) <= 1.0)
    doc = _benchmark("--suite", "quick", "--episodes", "2", "--policy", f"rllib:{path}")
    rows = [r for r in doc["results"] if r["policy"] == f"rllib:{path}"]
    assert len(rows) == 4 and all(r["episodes"] == 2 for r in rows), rows


def test_the_training_script_runs_seeds_as_parallel_ray_jobs_and_a_discrete_policy_benchmarks(
    cluster: str, tmp_path: Path
) -> None:
    out = tmp_path / "runs"
    subprocess.run(
        [
            sys.executable,
            str(ROOT / "baselines" / "train_rllib.py"),
            "--address",
            cluster,
            "--steps",
            "500",
            "--env-runners",
            "1",
            "--envs-per-runner",
            "4",
            "--rollout-steps",
            "32",
            "--discrete",
            "5",
            "--seeds",
            "0",
            "1",
            "--out",
            str(out),
        ],
        check=True,
        capture_output=True,
        cwd=ROOT,
    )
    for seed in (0, 1):
        checkpoint = out / f"seed_{seed}" / "checkpoint"
        policy = rllib.load_policy(checkpoint)
        obs, _ = RiverVectorEnv(2).reset(seed=3)
        levels = np.linspace(-1.0, 1.0, 5).astype(np.float32)
        assert np.isin(policy(obs), levels).all()
    doc = _benchmark(
        "--suite", "quick", "--episodes", "1", "--policy", f"rllib:{out / 'seed_0' / 'checkpoint'}"
    )
    assert len(doc["results"]) == 4


def test_rllib_seeding_is_deterministic_per_env_runner_and_distinct_across_runners(cluster: str) -> None:
    make = lambda: rllib.ppo_config(env_runners=2, envs_per_runner=4, rollout_steps=8, seed=7)  # noqa: E731
    first, again = _first_episodes(make()), _first_episodes(make())
    # Runner w's environment i starts from seed + w * num_envs + i: no episode stream is shared.
    assert [seeds for seeds, _ in first] == [[11, 12, 13, 14], [15, 16, 17, 18]]
    for (seeds, obs), (seeds_again, obs_again) in zip(first, again, strict=True):
        assert seeds == seeds_again and np.array_equal(obs, obs_again)
        expected, _ = RiverVectorEnv(4).reset(seed=seeds)
        assert np.array_equal(obs, expected)


def test_benchmark_on_ray_equals_the_local_run_on_the_quick_suite(cluster: str) -> None:
    policies = [
        "--policy",
        "colreg-apf",
        "--policy",
        "random",
        "--policy",
        "sb3:baselines/models/dagger/seed_0/model.zip",
    ]
    local = _benchmark("--suite", "quick", *policies)
    on_ray = _benchmark("--suite", "quick", *policies, "--ray", cluster)
    assert on_ray == local


def test_benchmark_ray_errors_name_the_argument() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "asv_gym", "benchmark", "--ray", "127.0.0.1:1", "--episodes", "1"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert out.returncode == 2 and "argument --ray" in out.stderr, out.stderr


def test_rllib_trains_one_policy_shared_by_every_agent_of_the_pettingzoo_env() -> None:
    """RLlib's multi-agent API on asv_gym.multi through its ParallelPettingZooEnv wrapper, the
    agents mapped to one shared policy (sampled in the driver: no cluster needed). The wrapper
    takes the agents of its first reset for all agents, so the scenario is a fixed one: the ASV
    and a ship bound upstream, head-on, both agents."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.tune.registry import register_env

    from asv_gym.multi import MultiRiverEnv

    register_env("asv_gym_multi", lambda cfg: ParallelPettingZooEnv(MultiRiverEnv(**cfg)))
    config = (
        PPOConfig()
        .environment("asv_gym_multi", env_config={"scenario": HEAD_ON, "max_steps": 60})
        .env_runners(num_env_runners=0, rollout_fragment_length=64)
        .multi_agent(policies={"shared"}, policy_mapping_fn=lambda agent_id, *args, **kwargs: "shared")
        .training(train_batch_size=256, minibatch_size=64, num_epochs=1)
        .debugging(seed=0)
    )
    algo = config.build_algo()
    try:
        result = algo.train()
        sampled = result["env_runners"]["num_agent_steps_sampled_lifetime"]
        assert set(sampled) == {"ship_0", "ship_1"}
        assert result["env_runners"]["num_module_steps_sampled_lifetime"]["shared"] == sum(sampled.values())
    finally:
        algo.stop()
