"""Fixed, versioned scenario suites for benchmarking heading policies.

A suite's id and version fix every episode: family ``f`` of suite ``s`` version ``v`` runs episodes
seeded ``base + k`` with ``base = crc32("s/v/f")``, so results compare across releases. Changing a
family's parameters means a new suite version, and so does a change to the simulator that moves
stored results: ``standard`` 9, ``standard-train`` and ``quick`` 8 since a ferry that keeps the
rules reads whether it is still to cross the ASV's track in the river frame and holds off the
track until the ASV is past (8, 7, 7 and ``paper`` 5 since a physics step reads the current at
its middle; 7, 6, 6 and 4 since a vessel's position is
integrated from each autopilot segment's two ends; 6 for ``standard`` when it gained the
generalisation families below; 5, 5 and 3 since the physics step is 0.5 s and a
vessel stopped by a contact lies where the contact began; 4 and 2 since the core tracks its
vessels on the river and decides the encounters once per control period, with swept contacts
and CPAs; docs/design.md §8).

Every suite names its split. The environment's default random family (what training sees) draws
its rivers from the ``train`` split; ``standard`` and ``quick`` evaluate on the ``test`` split,
whose generator seeds (2^62 and up) no training pool can reach, and on rivers of other kinds: the
Kerian reach, a reach loaded from a GeoJSON file shipped with the package, and narrower, more
curved generated rivers.

- ``paper`` — the source paper's two scenarios, one episode each.
- ``standard`` — random rivers with: static obstacle fields, overtaking, head-on, being
  overtaken, a ferry crossing bank to bank, mixed traffic, each in still water and with a
  current; every obstacle leaves a passage to starboard. The target ships of these families
  ignore the rules (they hold their lanes and crossings), but in ``mixed``, where half of them
  keep the rules; ``head-on+yielding``, ``overtaken+yielding`` and ``crossing+yielding`` have
  ships that give way where the COLREGs make them the give-way vessel and stand on otherwise
  (:attr:`Family.traffic` says which). Plus ``tight``: shoals that block the track from 2–6 m off
  the starboard bank to 3 m past the centreline, so only a port passage exists and the COLREGs
  rule cannot be kept, to show what each policy does then.
  And the **generalisation** families (:attr:`Family.generalisation`), whose traffic, current
  or river the environment's default random family never draws, pooled apart from the rest:
  ``kerian``, ``geojson`` and ``narrow`` place mixed traffic on those other rivers; ``dense``,
  ``dense+current`` and ``dense+yielding`` have 3–5 target ships of every kind (the default
  family at most 2), half or all of them keeping the rules; ``fast-current`` a current of up to
  1 m/s (the default: 0.5); ``long-bendy`` a 2.2 km reach with bends down to 90 m radius.
- ``standard-train`` — ``standard``'s families on the training split's rivers (the generalisation
  families left out), other episodes: how much a learned policy overfits its rivers is its
  ``standard-train`` score less its ``standard`` one.
- ``quick`` — four small families of ``standard``, for CI.
"""

from __future__ import annotations

import importlib.resources
import zlib
from dataclasses import dataclass, field, replace
from typing import Any

from asv_gym import _core


@dataclass(frozen=True)
class Family:
    """One family of seeded episodes."""

    name: str
    #: ``"random"`` (with ``params``) or a built-in scenario name.
    scenario: str = "random"
    #: Parameters of the random family.
    params: dict[str, Any] = field(default_factory=dict)
    episodes: int = 50
    #: Whether the family tests generalisation: traffic, currents or rivers of kinds the
    #: environment's default (training) family does not draw. Results pool these families apart
    #: (``generalisation``) from the rest (``pooled``).
    generalisation: bool = False

    @property
    def traffic(self) -> str:
        """Which traffic the family has, in words (for tables and results)."""
        if self.scenario != "random":
            return f"the {self.scenario} scenario"
        p = {**RANDOM_DEFAULTS, **self.params}

        def count(r: list[int], what: str) -> str:
            n = f"{r[0]}" if r[0] == r[1] else f"{r[0]}-{r[1]}"
            return f"{n} {what}" + ("" if r == [1, 1] else "s")

        parts = []
        if p["static_obstacles"][1] > 0:
            parts.append(count(p["static_obstacles"], "static obstacle"))
        if p["targets"][1] > 0:
            kinds = [k for k, w in zip(TARGET_KINDS, p["encounter_weights"], strict=True) if w > 0]
            share = p["rule_keeping"]
            conduct = {0.0: "ignoring the rules", 1.0: "keeping the rules"}.get(
                share, f"{share:.0%} keeping the rules"
            )
            parts.append(f"{count(p['targets'], 'target ship')} ({', '.join(kinds)}), {conduct}")
        return "; ".join(parts) or "no traffic"

    def env_params(self, split: str) -> dict[str, Any]:
        """The random family's parameters for an environment, drawing generated rivers from
        ``split`` (a family on one fixed river has no split)."""
        if self.scenario != "random":
            return {}
        if self.params.get("fixed_river") is not None:
            return dict(self.params)
        return {**self.params, "split": split}


@dataclass(frozen=True)
class Suite:
    id: str
    version: int
    families: tuple[Family, ...]
    #: Where the generated rivers come from: ``"test"`` for evaluation, ``"train"`` for the rivers
    #: training sees.
    split: str = "test"

    def seeds(self, family: Family, episodes: int | None = None) -> list[int]:
        """The episode seeds of ``family`` in this suite."""
        base = zlib.crc32(f"{self.id}/{self.version}/{family.name}".encode())
        return [base + k for k in range(episodes if episodes is not None else family.episodes)]


#: The random family's defaults, read from the core.
RANDOM_DEFAULTS: dict[str, Any] = _core.random_defaults()
#: What each entry of ``encounter_weights`` weighs, read from the core.
TARGET_KINDS: tuple[str, ...] = tuple(_core.schema()["target_kinds"])

STILL = {"max_current": 0.0}
CURRENT = {"max_current": 0.6}
IGNORING = {"rule_keeping": 0.0}
YIELDING = {"rule_keeping": 1.0}


def _one(kind: str) -> dict[str, Any]:
    """One target ship of ``kind``."""
    weights = [float(k == kind) for k in TARGET_KINDS]
    return {"static_obstacles": [0, 0], "targets": [1, 1], "encounter_weights": weights}


ENCOUNTERS: dict[str, dict[str, Any]] = {
    "static": {"static_obstacles": [1, 3], "targets": [0, 0]},
    **{kind: {**_one(kind), **IGNORING} for kind in TARGET_KINDS},
    "mixed": {
        "static_obstacles": [1, 2],
        "targets": [1, 2],
        "encounter_weights": [1.0] * len(TARGET_KINDS),
        "rule_keeping": 0.5,
    },
}
#: The encounters where a target that keeps the rules must give way or stand on differently
#: from one that ignores them.
YIELDING_FAMILIES = ("head-on", "overtaken", "crossing")


#: Denser traffic than the training family's 0–2 ships: 3–5 of every kind, more than the
#: observation's 4 nearest slots at times.
DENSE: dict[str, Any] = {
    "static_obstacles": [0, 2],
    "targets": [3, 5],
    "encounter_weights": [1.0] * len(TARGET_KINDS),
    "rule_keeping": 0.5,
}
#: A faster current than any training draws (at most 0.5 m/s there).
FAST_CURRENT = {"max_current": 1.0}
#: A longer reach with tighter bends than any training river (1500 m, bends of 150 m radius and
#: more), still sailable within the step limit at the ASV's speed.
LONG_BENDY = {"river": {"length": 2200.0, "width_min": 70.0, "width_max": 120.0, "max_curvature": 1.0 / 90.0}}

#: The reach the ``geojson`` family loads (shipped with the package).
MEANDER = str(importlib.resources.files("asv_gym") / "data" / "rivers" / "meander.geojson")
#: Rivers of other kinds than the training pool's, for the families that test generalisation.
OTHER_RIVERS: dict[str, dict[str, Any]] = {
    "kerian": {"fixed_river": {"kind": "kerian"}},
    "geojson": {"fixed_river": {"kind": "geojson", "path": MEANDER}},
    "narrow": {
        "river": {"length": 1500.0, "width_min": 55.0, "width_max": 90.0, "max_curvature": 1.0 / 110.0}
    },
}


#: Shoals that block the track from 2–6 m off the starboard bank past the centreline: only a port
#: passage exists (the ``tight`` family; a Rule 2(b) case).
TIGHT: dict[str, Any] = {"static_obstacles": [1, 2], "targets": [0, 0], "starboard_gap": [2.0, 6.0]}


def _standard() -> tuple[Family, ...]:
    families = []
    for name, params in ENCOUNTERS.items():
        families.append(Family(name, params={**params, **STILL}))
        families.append(Family(f"{name}+current", params={**params, **CURRENT}))
    for name in YIELDING_FAMILIES:
        families.append(Family(f"{name}+yielding", params={**_one(name), **YIELDING, **STILL}))
    families.append(Family("tight", params={**TIGHT, **STILL}))
    families += _generalisation()
    return tuple(families)


def _generalisation() -> list[Family]:
    """The families of :attr:`Family.generalisation`: mixed traffic on rivers of other kinds,
    denser traffic of both conducts, a faster current, a longer and bendier reach."""
    mixed = ENCOUNTERS["mixed"]
    families = [Family(name, params={**mixed, **STILL, **river}) for name, river in OTHER_RIVERS.items()]
    families += [
        Family("dense", params={**DENSE, **STILL}),
        Family("dense+current", params={**DENSE, **CURRENT}),
        Family("dense+yielding", params={**DENSE, **YIELDING, **STILL}),
        Family("fast-current", params={**mixed, **FAST_CURRENT}),
        Family("long-bendy", params={**mixed, **STILL, **LONG_BENDY}),
    ]
    return [replace(f, generalisation=True) for f in families]


SUITES: dict[str, Suite] = {
    "paper": Suite(
        "paper",
        5,
        (
            Family("paper-overtaking", "paper-overtaking", episodes=1),
            Family("paper-head-on", "paper-head-on", episodes=1),
        ),
    ),
    "standard": Suite("standard", 9, _standard()),
    # The same families on the rivers training sees (the default pool of the train split), for
    # the train-test gap of a learned policy; the generalisation families are left out.
    "standard-train": Suite(
        "standard-train",
        8,
        tuple(f for f in _standard() if not f.generalisation),
        split="train",
    ),
    "quick": Suite(
        "quick",
        8,
        (
            Family("static", params={**ENCOUNTERS["static"], **STILL}, episodes=6),
            Family("head-on", params={**ENCOUNTERS["head-on"], **STILL}, episodes=6),
            Family("crossing+yielding", params={**_one("crossing"), **YIELDING, **STILL}, episodes=6),
            Family("mixed+current", params={**ENCOUNTERS["mixed"], **CURRENT}, episodes=6),
        ),
    ),
}


def get_suite(name: str) -> Suite:
    try:
        return SUITES[name]
    except KeyError:
        raise ValueError(f"unknown suite {name!r}: known suites are {', '.join(SUITES)}") from None
