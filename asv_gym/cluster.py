"""Benchmark sweeps on a Ray cluster: ``asv-gym benchmark --ray ADDRESS``.

Each (policy, family) pair is one Ray task that builds the policy from its name and runs the
family in one :class:`asv_gym.vector.RiverVectorEnv` (:func:`asv_gym.bench.run_family`), so the
results are those of the local run, bit for bit: episode seeds come from the suite, the random
policy restarts its generator for each family, and the planners and models are deterministic.
Needs the ``ray`` extra on the driver and on every node, and model files (``sb3:``/``rllib:``
paths) readable at the same absolute path on every node.
"""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Sequence
from typing import Any

from asv_gym import bench, policies
from asv_gym.env import TASK_DEFAULTS
from asv_gym.suites import Suite

#: ``--ray local`` starts a Ray instance on this machine instead of joining a cluster.
LOCAL = "local"


def _absolute(spec: str) -> str:
    """``spec`` with a model path made absolute, so that a worker in another folder finds it."""
    for prefix in ("sb3:", "rllib:"):
        if spec.startswith(prefix):
            return prefix + os.path.abspath(spec[len(prefix) :])
    return spec


def _job(
    spec: str, name: str, seed: int, suite: Suite, family: int, episodes: int | None, max_steps: int
) -> bench.FamilyResult:
    policy = policies.make_policy(spec, seed=seed)
    policy.name = name
    return bench.run_family(policy, suite, suite.families[family], episodes=episodes, max_steps=max_steps)


def _probe(address: str, timeout: float = 10.0) -> None:
    """Raises ``ConnectionError`` within ``timeout`` seconds when nothing listens at a
    ``HOST:PORT`` address (Ray itself retries for minutes)."""
    if address in (LOCAL, "auto") or "://" in address:
        return
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit():
        raise ValueError(f"invalid address {address!r}: expected auto, local, HOST:PORT or ray://HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as e:
        raise ConnectionError(f"no Ray cluster at {address!r}: {e}") from None


def connect(address: str) -> Any:
    """Joins the Ray cluster at ``address`` (``auto``, ``HOST:PORT`` or ``ray://HOST:PORT``), or
    starts a local instance for :data:`LOCAL`; returns the ``ray`` module. Raises ``ValueError``
    when the ``ray`` extra is missing, ``ConnectionError`` when no cluster answers."""
    try:
        import ray
    except ImportError as e:
        raise ValueError(f"needs the ray extra (pip install 'asv-gym[ray]'): {e}") from None
    if not ray.is_initialized():
        _probe(address)
        try:
            ray.init(
                address=None if address == LOCAL else address,
                include_dashboard=False,
                log_to_driver=False,
                configure_logging=False,
            )
        except (ConnectionError, RuntimeError, ValueError) as e:
            raise ConnectionError(f"no Ray cluster at {address!r}: {e}") from None
    return ray


def run_suite(
    specs: Sequence[str],
    suite: Suite,
    *,
    address: str,
    seed: int = 0,
    episodes: int | None = None,
    max_steps: int = TASK_DEFAULTS["max_steps"],
    progress: bool = True,
) -> list[bench.FamilyResult]:
    """:func:`asv_gym.bench.run_suite` for the policies named ``specs``, one Ray task per
    policy and family on the cluster at ``address``; the results in the local run's order."""
    for spec in specs:
        if not isinstance(spec, str):
            raise TypeError(f"invalid policy {spec!r}: a sweep on Ray takes policy names, not callables")
        policies.make_policy(spec, seed=seed)  # a bad name fails here, before any task starts
    ray = connect(address)
    job = ray.remote(num_cpus=1)(_job)
    refs = [
        job.remote(_absolute(spec), spec, seed, suite, k, episodes, max_steps)
        for spec in specs
        for k in range(len(suite.families))
    ]
    pending = list(refs)
    started = time.monotonic()
    while pending:
        _, pending = ray.wait(pending, num_returns=1)
        if progress:
            done = len(refs) - len(pending)
            bench.print_progress(done, len(refs), f"tasks on Ray ({time.monotonic() - started:.0f} s)")
    results: list[bench.FamilyResult] = ray.get(refs)
    return results
