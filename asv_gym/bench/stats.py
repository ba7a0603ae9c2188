"""Intervals for rates and statistics over episodes clustered by river: Wilson intervals with
the cluster design's effective sample size, and seeded bootstraps over whole clusters."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

Z95 = 1.959963984540054


@dataclass
class Interval:
    value: float | None
    lo: float | None
    hi: float | None

    def as_dict(self) -> dict[str, float | None]:
        return {"value": self.value, "lo": self.lo, "hi": self.hi}

    def fmt(self, spec: str = ".2f") -> str:
        if self.value is None:
            return "-"
        if self.lo is None or self.hi is None:
            return format(self.value, spec)
        return f"{format(self.value, spec)} [{format(self.lo, spec)}, {format(self.hi, spec)}]"


def wilson(successes: int, n: float, p: float | None = None) -> Interval:
    """Wilson score interval of a rate of ``successes`` in ``n`` (``n`` may be an effective sample
    size below the count, with the rate ``p`` given)."""
    if n == 0:
        return Interval(None, None, None)
    p = successes / n if p is None else p
    denom = 1 + Z95**2 / n
    centre = (p + Z95**2 / (2 * n)) / denom
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / denom
    return Interval(p, min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)))


def bootstrap(
    values: Sequence[float], stat: Callable[[np.ndarray], float], resamples: int = 1000
) -> Interval:
    """Seeded percentile bootstrap of ``stat`` (the same data give the same interval)."""
    x = np.asarray(values, dtype=np.float64)
    if len(x) == 0:
        return Interval(None, None, None)
    value = float(stat(x))
    if len(x) == 1:
        return Interval(value, None, None)
    rng = np.random.default_rng(0)
    stats = [float(stat(x[rng.integers(0, len(x), len(x))])) for _ in range(resamples)]
    lo, hi = np.percentile(stats, [2.5, 97.5])
    return Interval(value, float(lo), float(hi))


def _cluster_index(clusters: Sequence[Any]) -> list[np.ndarray] | None:
    """Indices of the units of each cluster, or ``None`` when there are fewer than two clusters
    (or the units carry no cluster)."""
    if not clusters or any(c is None for c in clusters):
        return None
    groups: dict[Any, list[int]] = {}
    for i, c in enumerate(clusters):
        groups.setdefault(c, []).append(i)
    return [np.asarray(g) for g in groups.values()] if len(groups) > 1 else None


def _cluster_picks(groups: list[np.ndarray], resamples: int) -> np.ndarray:
    """The clusters of each of ``resamples`` seeded bootstrap resamples of whole clusters:
    ``(resamples, clusters)`` indices into ``groups``."""
    rng = np.random.default_rng(0)
    return rng.integers(0, len(groups), (resamples, len(groups)))


def _cluster_means(x: np.ndarray, groups: list[np.ndarray], picks: np.ndarray) -> np.ndarray:
    """The mean of ``x`` over each resample's units, from per-cluster sums and counts."""
    sums = np.array([x[g].sum() for g in groups])
    counts = np.array([len(g) for g in groups], dtype=np.float64)
    means: np.ndarray = sums[picks].sum(axis=1) / counts[picks].sum(axis=1)
    return means


def clustered_rate(hits: Sequence[bool], clusters: Sequence[Any], resamples: int = 1000) -> Interval:
    """A rate's Wilson interval with the effective sample size of a cluster design: episodes on
    one river are not independent, so the count is divided by the design effect, the variance of
    a seeded bootstrap over whole clusters (rivers) over the variance of independent units (at
    least 1). For a rate of 0 or 1 the effective size is the number of clusters; without two
    clusters it is the plain Wilson interval."""
    x = np.asarray(hits, dtype=np.float64)
    n, k = len(x), int(x.sum())
    groups = _cluster_index(clusters)
    if groups is None:
        return wilson(k, n)
    if k in (0, n):
        # No variance to estimate a design effect from: take the conservative effective sample
        # size, one unit per cluster.
        return wilson(k, len(groups), k / n)
    p = k / n
    boot = _cluster_means(x, groups, _cluster_picks(groups, resamples))
    deff = max(1.0, float(boot.var()) / (p * (1 - p) / n))
    return wilson(k, n / deff, p)


def clustered_bootstrap(
    values: Sequence[float],
    clusters: Sequence[Any],
    stat: Callable[[np.ndarray], float],
    resamples: int = 1000,
) -> Interval:
    """Seeded percentile bootstrap of ``stat`` resampling whole clusters (rivers); the plain
    bootstrap over units when there are not two clusters. The mean is resampled from the
    clusters' sums, any other statistic from each resample's units."""
    groups = _cluster_index(clusters)
    if groups is None:
        return bootstrap(values, stat, resamples)
    x = np.asarray(values, dtype=np.float64)
    picks = _cluster_picks(groups, resamples)
    if stat is mean:
        stats = _cluster_means(x, groups, picks)
    else:
        stats = np.array([float(stat(x[np.concatenate([groups[k] for k in row])])) for row in picks])
    lo, hi = np.percentile(stats, [2.5, 97.5])
    return Interval(float(stat(x)), float(lo), float(hi))


def mean(x: np.ndarray) -> float:
    return float(np.mean(x))


def p5(x: np.ndarray) -> float:
    return float(np.percentile(x, 5))


def median(x: np.ndarray) -> float:
    return float(np.median(x))
