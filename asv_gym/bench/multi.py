"""The ``multi`` suite: several agent vessels on one river, each steered by a policy, judged
from every side.

Each family is a random-family draw of 2 to 6 agents bound both ways or crossing as ferries, in
still water or in current, on the test split's rivers. A *pairing* ``A/B`` steers the ASV
(``ship_0``) by policy ``A`` and every other agent by ``B``; ``A/A`` is one policy on every
vessel. Each episode runs once to its end. Reported per
pairing and family, with 95 % intervals over episodes:

- ``collision episodes``: the share of episodes in which some agent collided (Wilson);
- the fault split of the collisions between two agents, from the two sides' own verdicts:
  both at fault, ``A``'s side only, ``B``'s side only (a side is at fault when its verdict is
  ``own`` or ``shared``; that neither is never happens, tested in rust/sim/tests/multi.rs);
- per side (``A`` the ASV, ``B`` the others): the share of its parts ending in a collision of its
  own fault, arriving (at the end of the reach, or a ferry at its landing), and the Rules 14, 15
  and 17 verdicts kept (share of those judged).

``python -m asv_gym.bench.multi --policy colreg-apf --policy vo --episodes 40 --out R.json`` runs
every pairing of the policies given; ``--summary R.json`` prints the tables pooled over families
and over the training seeds of a learned method.
"""

from __future__ import annotations

import argparse
import itertools
import json
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asv_gym.bench.stats import Interval, wilson
from asv_gym.multi_vector import MultiVectorEnv
from asv_gym.policies import Policy, make_policy

#: The suite's version: a new one whenever a change to the simulator moves stored results (5: the
#: current read at each physics step's middle; 4: a vessel's position integrated from each
#: autopilot segment's two ends; the episodes stay seeded 0, 1, ...).
SUITE_VERSION = 5

#: The suite's families: random-family settings (the test split's rivers).
FAMILIES: dict[str, dict[str, Any]] = {
    "two-head-on": {"targets": [1, 1], "encounter_weights": [0.0, 1.0, 0.0, 0.0], "max_current": 0.0},
    "two-overtaking": {"targets": [1, 1], "encounter_weights": [1.0, 0.0, 1.0, 0.0], "max_current": 0.0},
    "four-mixed": {"targets": [3, 3], "encounter_weights": [1.0, 1.0, 1.0, 0.0], "max_current": 0.0},
    "four-current": {"targets": [3, 3], "encounter_weights": [1.0, 1.0, 1.0, 0.0], "max_current": 1.0},
    "six-ferries": {"targets": [6, 6], "encounter_weights": [1.0, 1.0, 1.0, 1.0], "max_current": 0.5},
}
COMMON: dict[str, Any] = {"split": "test", "static_obstacles": [0, 2], "rule_keeping": 0.5}
RULES = ("rule_14", "rule_15", "rule_17")


@dataclass
class Side:
    """One side's counts: its agents' parts."""

    parts: int = 0
    own_collisions: int = 0
    successes: int = 0
    kept: dict[str, list[bool]] = field(default_factory=lambda: {r: [] for r in RULES})

    def add(self, metrics: dict[str, Any]) -> None:
        self.parts += 1
        self.successes += bool(metrics["is_success"])
        own = [e for e in metrics["encounters"] if e["fault"] in ("own", "shared")]
        self.own_collisions += bool(metrics["collision"] and own)
        for e in metrics["encounters"]:
            for r in RULES:
                if e[r] is not None:
                    self.kept[r].append(bool(e[r]))

    def row(self) -> dict[str, Any]:
        return {
            "parts": self.parts,
            "own_fault_collisions": wilson(self.own_collisions, self.parts).as_dict(),
            "arrived": wilson(self.successes, self.parts).as_dict(),
            **{r: wilson(sum(v), len(v)).as_dict() for r, v in self.kept.items()},
            "counts": {
                "own_fault_collisions": self.own_collisions,
                "arrived": self.successes,
                **{f"{r}_kept": sum(v) for r, v in self.kept.items()},
                **{f"{r}_judged": len(v) for r, v in self.kept.items()},
            },
        }


@dataclass
class Outcome:
    """One pairing on one family."""

    episodes: int = 0
    collision_episodes: int = 0
    split: dict[str, int] = field(default_factory=lambda: {"both": 0, "a": 0, "b": 0, "neither": 0})
    sides: dict[str, Side] = field(default_factory=lambda: {"a": Side(), "b": Side()})

    def add_episode(self, parts: dict[int, dict[str, Any]]) -> None:
        """``parts``: each agent vessel's final metrics, by vessel (0 the ASV)."""
        self.episodes += 1
        self.collision_episodes += any(m["collision"] for m in parts.values())
        for k, m in parts.items():
            self.sides["a" if k == 0 else "b"].add(m)
        at_fault = {k: _faults(m) for k, m in parts.items()}
        for ka, kb in itertools.combinations(sorted(parts), 2):
            fa, fb = at_fault[ka].get(kb), at_fault[kb].get(ka)
            if fa is None or fb is None:
                continue
            if fa and fb:
                key = "both"
            elif fa or fb:
                # The side of the one at fault; kb is never the ASV.
                key = "a" if fa and ka == 0 else "b"
            else:
                key = "neither"
            self.split[key] += 1

    def row(self) -> dict[str, Any]:
        return {
            "episodes": self.episodes,
            "collision_episodes": wilson(self.collision_episodes, self.episodes).as_dict(),
            "agent_collisions": dict(self.split),
            "a": self.sides["a"].row(),
            "b": self.sides["b"].row(),
        }


def _vessel_of(label: str) -> int | None:
    """The vessel an encounter's ``obstacle`` label names (``asv`` → 0, ``target i`` → i + 1)."""
    if label == "asv":
        return 0
    kind, _, index = label.partition(" ")
    return int(index) + 1 if kind == "target" else None


def _faults(metrics: dict[str, Any]) -> dict[int, bool]:
    """For each vessel this side collided with: whether this side is at fault, by its verdict."""
    out: dict[int, bool] = {}
    for e in metrics["encounters"]:
        v = _vessel_of(e["obstacle"])
        if v is not None and e["fault"] is not None:
            out[v] = e["fault"] in ("own", "shared")
    return out


def run_pairing(a: Policy, b: Policy, family: str, episodes: int, seed: int = 0, **settings: Any) -> Outcome:
    """``episodes`` episodes of ``family`` with the ASV steered by ``a`` and every other agent
    by ``b``, one world per episode (world ``w`` reset with seed ``seed + w``)."""
    venv = MultiVectorEnv(episodes, seed=seed, **COMMON, **FAMILIES[family], **settings)
    k = venv.agent_slots
    for p in (a, b):
        p.start(family)
    obs = venv.reset([seed + w for w in range(episodes)])
    agents = [venv.batch.agents(w) for w in range(episodes)]
    running = venv.alive.copy()
    finals: list[dict[int, dict[str, Any]]] = [{} for _ in range(episodes)]
    is_asv = np.zeros((venv.num_slots, 1), bool)
    is_asv[::k] = True
    outcome = Outcome()
    while running.any():
        act_a = a.act(obs, venv)  # type: ignore[arg-type]
        act_b = act_a if b is a else b.act(obs, venv)  # type: ignore[arg-type]
        obs, _, terminated, truncated = venv.step(np.where(is_asv, act_a, act_b))
        for i in np.flatnonzero(running & (terminated | truncated)):
            w, j = divmod(int(i), k)
            metrics = venv.final_metrics(int(i))
            assert metrics is not None
            finals[w][agents[w][j]] = metrics
            running[i] = False
    for parts in finals:
        outcome.add_episode(parts)
    return outcome


def run_suite(
    policies: Sequence[str], episodes: int, families: Sequence[str] | None = None, seed: int = 0
) -> dict[str, Any]:
    """Every pairing of ``policies`` (each with itself and each other way round) on every
    family: the results document."""
    made = {p: make_policy(p, seed) for p in policies}
    results = []
    for family in families or FAMILIES:
        for pa, pb in itertools.product(policies, repeat=2):
            out = run_pairing(made[pa], made[pb], family, episodes, seed)
            results.append({"family": family, "policy_a": pa, "policy_b": pb, **out.row()})
            print(f"{family:14s} {pa}/{pb}: {format_row(results[-1])}", file=sys.stderr)
    return {"suite": "multi", "version": SUITE_VERSION, "episodes": episodes, "results": results}


def _pct(d: dict[str, Any]) -> str:
    return Interval(**{k: None if v is None else 100 * v for k, v in d.items()}).fmt(".0f")


def format_row(r: dict[str, Any]) -> str:
    s = r["agent_collisions"]
    sides = "; ".join(
        f"{name} own {_pct(r[name]['own_fault_collisions'])} R14 {_pct(r[name]['rule_14'])} "
        f"R15 {_pct(r[name]['rule_15'])} R17 {_pct(r[name]['rule_17'])}"
        for name in ("a", "b")
    )
    return (
        f"collision episodes {_pct(r['collision_episodes'])} %, agent collisions both/A/B "
        f"{s['both']}/{s['a']}/{s['b']}; {sides}"
    )


def markdown(doc: dict[str, Any]) -> str:
    """The results as a Markdown table, percentages with 95 % intervals."""
    lines = [
        "| family | A (ASV) / B (others) | collision episodes % | agent collisions: both / A / B at fault "
        "| own-fault collisions % A · B | Rule 14 kept % A · B | Rule 15 kept % A · B "
        "| Rule 17 kept % A · B |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in doc["results"]:
        s = r["agent_collisions"]

        def both(key: str, r: dict[str, Any] = r) -> str:
            return f"{_pct(r['a'][key])} · {_pct(r['b'][key])}"

        lines.append(
            f"| {r['family']} | {r['policy_a']} / {r['policy_b']} | {_pct(r['collision_episodes'])} | "
            f"{s['both']} / {s['a']} / {s['b']} | {both('own_fault_collisions')} | {both('rule_14')} | "
            f"{both('rule_15')} | {both('rule_17')} |"
        )
    return "\n".join(lines)


def pooled(doc: dict[str, Any], method: Callable[[str], str] = lambda p: p) -> list[dict[str, Any]]:
    """The results pooled over every family, per pairing of *methods* (``method`` names the
    method of a policy: the seeds of one learned method pool into one row): counts summed,
    Wilson intervals over the pooled episodes and parts."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in doc["results"]:
        groups.setdefault((method(r["policy_a"]), method(r["policy_b"])), []).append(r)
    out = []
    for (ma, mb), rows in groups.items():
        episodes = sum(r["episodes"] for r in rows)
        hit = sum(round(r["collision_episodes"]["value"] * r["episodes"]) for r in rows)
        split = {k: sum(r["agent_collisions"][k] for r in rows) for k in ("both", "a", "b", "neither")}
        sides = {}
        for side in ("a", "b"):
            parts = sum(r[side]["parts"] for r in rows)
            c = {k: sum(r[side]["counts"][k] for r in rows) for k in rows[0][side]["counts"]}
            sides[side] = {
                "parts": parts,
                "own_fault_collisions": wilson(c["own_fault_collisions"], parts).as_dict(),
                "arrived": wilson(c["arrived"], parts).as_dict(),
                **{r: wilson(c[f"{r}_kept"], c[f"{r}_judged"]).as_dict() for r in RULES},
            }
        out.append(
            {
                "family": "all",
                "policy_a": ma,
                "policy_b": mb,
                "episodes": episodes,
                "collision_episodes": wilson(hit, episodes).as_dict(),
                "agent_collisions": split,
                **sides,
            }
        )
    return out


def seed_pooling(doc: dict[str, Any]) -> Callable[[str], str]:
    """The method of a policy, the seeds of a learned method pooled: ``sb3:…/NAME/seed_K/…``
    is ``sb3: NAME (N seeds)``, N the seeds of NAME in ``doc``; any other policy is itself."""
    pattern = re.compile(r"sb3:(?:.*/)?([^/]+)/seed_(\d+)/[^/]+$")
    seeds: dict[str, set[str]] = {}
    for r in doc["results"]:
        if m := pattern.match(r["policy_a"]):
            seeds.setdefault(m.group(1), set()).add(m.group(2))

    def method(policy: str) -> str:
        m = pattern.match(policy)
        if m is None:
            return policy
        n = len(seeds[m.group(1)])
        return f"sb3: {m.group(1)} ({n} seed{'s' if n > 1 else ''})"

    return method


def summary(doc: dict[str, Any]) -> str:
    """Three Markdown tables of a results document, pooled over families and over the seeds of a
    learned method (:func:`seed_pooling`): one policy on every vessel; each learned method
    against each planner, both ways; and one policy on every vessel per family (the share of
    episodes with a collision)."""
    method = seed_pooling(doc)
    rows = pooled(doc, method)
    learned = {r["policy_a"] for r in rows if r["policy_a"].startswith("sb3:")}
    same = [r for r in rows if r["policy_a"] == r["policy_b"]]
    mixed = [r for r in rows if (r["policy_a"] in learned) != (r["policy_b"] in learned)]
    families = list(dict.fromkeys(r["family"] for r in doc["results"]))
    hits: dict[str, dict[str, list[int]]] = {}
    for r in doc["results"]:
        if r["policy_a"] == r["policy_b"] or (
            method(r["policy_a"]) == method(r["policy_b"]) and r["policy_a"].startswith("sb3:")
        ):
            cell = hits.setdefault(method(r["policy_a"]), {}).setdefault(r["family"], [0, 0])
            cell[0] += round(r["collision_episodes"]["value"] * r["episodes"])
            cell[1] += r["episodes"]
    per_family = [
        "| one policy on every vessel | " + " | ".join(families) + " |",
        "|---|" + "---|" * len(families),
        *(
            f"| {m} | " + " | ".join(_pct(wilson(*by[f]).as_dict()) for f in families) + " |"
            for m, by in hits.items()
        ),
    ]
    return "\n\n".join([markdown({"results": same}), markdown({"results": mixed}), "\n".join(per_family)])


def to_json(doc: dict[str, Any]) -> str:
    """The results document as JSON, one result per line, rates to four decimals."""

    def rounded(x: Any) -> Any:
        if isinstance(x, float):
            return round(x, 4)
        if isinstance(x, dict):
            return {k: rounded(v) for k, v in x.items()}
        return x

    head = {k: v for k, v in doc.items() if k != "results"}
    rows = ",\n".join(json.dumps(rounded(r), separators=(",", ":")) for r in doc["results"])
    return json.dumps(head)[:-1] + (", " if head else "") + '"results": [\n' + rows + "\n]}\n"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--policy", action="append", help="a policy (as asv-gym benchmark's)")
    parser.add_argument(
        "--summary", metavar="RESULTS", help="print the pooled tables of a results file instead of running"
    )
    parser.add_argument("--episodes", type=int, default=40, help="episodes per family and pairing")
    parser.add_argument("--family", action="append", choices=sorted(FAMILIES), help="families (default all)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", help="write the results as JSON here")
    args = parser.parse_args(argv)
    if args.summary:
        with open(args.summary, encoding="utf-8") as f:
            print(summary(json.load(f)))
        return
    if not args.policy:
        parser.error("give at least one --policy (or --summary RESULTS)")
    if args.episodes < 1:
        parser.error(f"invalid --episodes {args.episodes}: expected at least 1")
    doc = run_suite(args.policy, args.episodes, args.family, args.seed)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(to_json(doc))
    print(markdown(doc))


if __name__ == "__main__":
    main()
