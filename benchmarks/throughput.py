"""Throughput of asv-gym, measured in one run on one machine, reported as ratios.

    python -m benchmarks.throughput [--seconds 3] [--quick]    (from the checkout)

Measures env-steps per second (one env-step = one 1 s control period = ten 0.1 s physics steps)
of:
- at N = 1, 64, 1024 and 4096, the Rust batch alone (``asv_gym._core.Batch.step`` into
  preallocated buffers) with zero actions and with the COLREGs-APF expert's
  (``Batch.expert_actions`` each step), and ``RiverVectorEnv`` (the Gymnasium API, default
  ``copy=True``) with zero actions;
- ``gymnasium.vector.SyncVectorEnv`` of ``River-v0`` at N = 16;
for the default random scenario with and without rangefinder rays; then the Rust batch with the
COLREGs-APF expert steering against a vectorised NumPy implementation of the same model (every
environment in arrays: ``benchmarks/numpy_model.py``), the baseline a competent NumPy user
writes, at N = 1024 and 4096; then the share of wall time
that SB3 PPO spends in the environment when training on ``RiverVecEnv(16)``. Prints Markdown.

The figures of one row (the batch and the vector env at one N; the core and NumPy at one N) are
measured in turn, five slices each, and each is the median of its slices, so their ratios hold
while the host's other tenants come and go.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import asv_gym
from asv_gym import _core
from asv_gym.env import EXPERTS, REWARD_DEFAULTS, REWARD_TERMS, TASK_DEFAULTS
from asv_gym.vector import RiverVectorEnv
from benchmarks import numpy_model


def rate(step: Callable[[], object], per_call: int, seconds: float) -> float:
    """Env-steps per second of calling ``step`` (which advances ``per_call`` env-steps)."""
    step()  # warm up
    calls, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        step()
        calls += 1
    return calls * per_call / elapsed


#: Something to measure: a call that advances some environments, and how many it advances.
Stepper = tuple[Callable[[], object], int]


def alternated(steppers: list[Stepper], seconds: float, slices: int = 5) -> list[float]:
    """Env-steps per second of each of ``steppers``, measured in turn in ``slices`` slices of
    ``seconds / slices`` each so that the host's load, which moves a single figure on a shared
    machine by up to a quarter, moves them alike; the median of each one's slices."""
    samples: list[list[float]] = [[] for _ in steppers]
    for _ in range(slices):
        for k, (step, per_call) in enumerate(steppers):
            samples[k].append(rate(step, per_call, seconds / slices))
    return [float(np.median(s)) for s in samples]


def core_batch(n: int, rays: int, random: dict[str, Any] | None = None, expert: str | None = None) -> Stepper:
    """The Rust batch alone into preallocated buffers, on the random family (``random``
    overriding its defaults), with zero actions or, when ``expert`` names a planner, its batched
    actions computed each step."""
    config = {**TASK_DEFAULTS, "rays": rays, "reward": dict(REWARD_DEFAULTS)}
    batch = _core.Batch(config, "random", n, autoreset="SameStep", random=random)
    d = batch.observation_size
    obs, final_obs = np.zeros((n, d), np.float32), np.zeros((n, d), np.float32)
    rewards, terms = np.zeros(n), np.zeros((n, len(REWARD_TERMS)))
    term, trunc = np.zeros(n, np.bool_), np.zeros(n, np.bool_)
    batch.reset(list(range(n)), obs)
    actions = np.zeros(n)

    def step() -> None:
        if expert is not None:
            batch.expert_actions(expert, actions)
        batch.step(actions, obs, rewards, term, trunc, final_obs, terms)

    return step, n


def vector_env(n: int, rays: int) -> Stepper:
    env = RiverVectorEnv(n, rays=rays)
    env.reset(seed=0)
    actions = np.zeros((n, 1), np.float32)
    return (lambda: env.step(actions)), n


def sync_vector_env(n: int, rays: int) -> Stepper:
    env = gym.vector.SyncVectorEnv([lambda: gym.make("asv_gym/River-v0", rays=rays) for _ in range(n)])
    env.reset(seed=0)
    actions = np.zeros((n, 1), np.float32)
    return (lambda: env.step(actions)), n


#: The random family of the comparison with the NumPy model: one static obstacle and one target
#: ship (overtaking or head-on), still water, the COLREGs-APF expert steering.
SAME_MODEL = {
    "static_obstacles": [1, 1],
    "targets": [1, 1],
    "max_current": 0.0,
    "encounter_weights": [1, 1, 0, 0],
}


def expert_cost(name: str, n: int, seconds: float) -> float:
    """Microseconds per environment of one batched call of the planner ``name`` (the decision
    alone, no step), on the default random family."""
    config = {**TASK_DEFAULTS, "rays": 0, "reward": dict(REWARD_DEFAULTS)}
    batch = _core.Batch(config, "random", n, autoreset="SameStep")
    batch.reset(list(range(n)), np.zeros((n, batch.observation_size), np.float32))
    actions = np.zeros(n)
    return 1e6 / rate(lambda: batch.expert_actions(name, actions), n, seconds)


def numpy_batch(n: int) -> Stepper:
    """The vectorised NumPy model (``benchmarks/numpy_model.py``) on one river of the default
    random family's kind, with placements drawn as :data:`SAME_MODEL` draws them."""
    river = _core.River.generate(length=1500.0, width_min=70.0, width_max=150.0)
    rng = np.random.default_rng(0)
    at = lambda s, o: np.array([river.point_at(a, b) for a, b in zip(s, o, strict=True)])  # noqa: E731
    asv_xy = at(np.full(n, 100.0), np.zeros(n))
    psi = numpy_model.tangent_heading(river, asv_xy)
    asv = numpy_model.Vessels(river, asv_xy, psi, np.full(n, 2.5), np.zeros(n), np.ones(n, np.bool_))
    head_on = rng.random(n) < 0.5
    station = np.where(head_on, rng.uniform(450.0, 1450.0, n), rng.uniform(180.0, 400.0, n))
    lane = rng.uniform(-6.0, 6.0, n)
    t_xy = at(station, np.where(head_on, -lane, lane))
    psi = numpy_model.tangent_heading(river, t_xy) + np.where(head_on, np.pi, 0.0)
    speed = np.where(head_on, rng.uniform(0.8, 2.0, n), rng.uniform(0.4, 1.5, n))
    target = numpy_model.Vessels(river, t_xy, psi, speed, lane, ~head_on)
    o_xy = at(rng.uniform(250.0, 1300.0, n), rng.uniform(-10.0, 10.0, n))
    obstacle = np.column_stack([o_xy, rng.uniform(2.0, 6.0, n)])
    batch = numpy_model.NumpyBatch(asv, target, obstacle)
    return batch.step, n


def ppo_env_share(steps: int) -> tuple[float, float]:
    """Trains SB3 PPO on ``RiverVecEnv(16)`` for ``steps`` steps; returns (steps/s, share of the
    wall time spent inside the environment's step)."""
    import torch
    from stable_baselines3 import PPO

    from asv_gym.sb3 import RiverVecEnv

    class Timed(RiverVecEnv):
        spent = 0.0

        def step_wait(self):
            t0 = time.perf_counter()
            out = super().step_wait()
            Timed.spent += time.perf_counter() - t0
            return out

    torch.set_num_threads(1)
    env = Timed(16)
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=1024, n_epochs=5, device="cpu", seed=0)
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - start
    return steps / wall, Timed.spent / wall


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seconds", type=float, default=3.0, help="measuring time per figure")
    parser.add_argument("--quick", action="store_true", help="skip N = 4096")
    parser.add_argument(
        "--ppo-steps", type=int, default=65536, help="PPO steps for the training share (0: skip)"
    )
    args = parser.parse_args()
    t = args.seconds
    sizes = (1, 64, 1024) + (() if args.quick else (4096,))
    rows: list[tuple[int, int, float, float, float]] = []
    for rays in (0, 9):
        for n in sizes:
            steppers = [core_batch(n, rays), core_batch(n, rays, expert="colreg-apf"), vector_env(n, rays)]
            zero, expert, vec = alternated(steppers, t)
            rows.append((rays, n, zero, expert, vec))
    sync = [(rays, rate(*sync_vector_env(16, rays), t)) for rays in (0, 9)]
    threads = os.environ.get("RAYON_NUM_THREADS", str(os.cpu_count()))
    print(
        f"asv-gym {asv_gym.__version__}, {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores, RAYON_NUM_THREADS={threads}, {t:g} s per figure, in five slices "
        "taken in turn with the other figures of its row (medians)\n"
    )
    print(
        "| rays | N | Rust batch alone, zero actions | Rust batch + COLREGs-APF expert "
        "| `RiverVectorEnv`, zero actions | `RiverVectorEnv` / batch |"
    )
    print("|---|---|---|---|---|---|")
    for rays, n, zero, expert, vec in rows:
        print(f"| {rays} | {n} | {zero:,.0f} | {expert:,.0f} | {vec:,.0f} | {vec / zero:.2f} |")
    for rays, r in sync:
        print(f"\n`SyncVectorEnv` of 16 `River-v0`, {rays} rays, zero actions: {r:,.0f} env-steps/s.")
    print(
        "\nThe same model (the COLREGs-APF expert steering, one static obstacle, one target ship, "
        f"still water); the Rust batch on RAYON_NUM_THREADS={threads}, NumPy on one thread:\n"
    )
    print("| N | Rust batch + expert, env-steps/s | vectorised NumPy, env-steps/s | Rust / NumPy |")
    print("|---|---|---|---|")
    for n in (1024,) + (() if args.quick else (4096,)):
        rust, numpy = alternated([core_batch(n, 0, SAME_MODEL, "colreg-apf"), numpy_batch(n)], t)
        print(f"| {n} | {rust:,.0f} | {numpy:,.0f} | {rust / numpy:.2f}× |")
    print(f"\nCost of one decision per environment, N = 1024, RAYON_NUM_THREADS={threads}:\n")
    print("| planner | µs per decision |")
    print("|---|---|")
    for name in EXPERTS:
        print(f"| `{name}` | {expert_cost(name, 1024, t):.2f} |")
    if args.ppo_steps > 0:
        sps, share = ppo_env_share(args.ppo_steps)
        print(
            f"\nSB3 PPO on `RiverVecEnv(16)`, {args.ppo_steps} steps: {sps:,.0f} steps/s, "
            f"{100 * share:.1f} % of the wall time in the environment."
        )


if __name__ == "__main__":
    main()
