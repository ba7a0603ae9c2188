"""The benchmark harness: run policies over a suite's families and aggregate the metrics.

Each family runs all its episodes at once in a :class:`asv_gym.vector.RiverVectorEnv` (one
environment per episode, seeded by the suite), and each environment's first episode is kept.
Per policy and family the harness reports, with 95 % intervals clustered by river (episodes on
one river are not independent): Wilson intervals with the cluster design's effective sample size
for rates, a seeded bootstrap over whole rivers for means and quantiles:

- safety: collision rate (split by fault: own, shared, other's; the own-fault rate counts a
  shared fault too), grounding rate, near-miss rate (episodes with a gap
  under ``d_0``), CPA distance (median and 5th percentile over encounters without a collision);
- COLREGs: the per-rule scores (Rules 14, 13, 17, 15, 2(b): shares of the encounters where the
  rule applies whose verdict is kept; Rule 9: the mean graded score of the free steps; Rule 8:
  the mean graded score, and the median lead time of the first evasive action), and apart from
  the rules the paper's eq. 10 convention, the share of encounters evaded to starboard;
- tracking and efficiency: RMS lane offset, progress, time, episode return.

"Encounters" are the obstacles and ships whose encounter was decided: they came within the
planner's influence range, or would have met the ASV within two minutes on overlapping tracks.

The package: :mod:`~asv_gym.bench.stats` (clustered intervals), :mod:`~asv_gym.bench.metrics`
(the metric table and a family's result), :mod:`~asv_gym.bench.run` (running a suite) and
:mod:`~asv_gym.bench.report` (tables, JSON, CSV).
"""

from asv_gym.bench.metrics import (
    METRIC,
    METRICS,
    FamilyResult,
    Metric,
    Sample,
    cluster_label,
    cluster_of,
    interval,
    river_label,
)
from asv_gym.bench.report import COLUMNS, POOLS, format_table, pooled, pools, to_csv_rows, to_json
from asv_gym.bench.run import check_policies, print_progress, run_family, run_suite
from asv_gym.bench.stats import Interval, bootstrap, clustered_bootstrap, clustered_rate, wilson

__all__ = [
    "COLUMNS",
    "METRIC",
    "METRICS",
    "POOLS",
    "FamilyResult",
    "Interval",
    "Metric",
    "Sample",
    "bootstrap",
    "check_policies",
    "cluster_label",
    "cluster_of",
    "clustered_bootstrap",
    "clustered_rate",
    "format_table",
    "interval",
    "pooled",
    "pools",
    "print_progress",
    "river_label",
    "run_family",
    "run_suite",
    "to_csv_rows",
    "to_json",
    "wilson",
]
