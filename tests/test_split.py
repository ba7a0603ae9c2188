"""The train / test split: no river a benchmark suite evaluates on is a river training sees, and
intervals treat the episodes on one river as one cluster."""

from __future__ import annotations

import hashlib
import json
from dataclasses import replace

import numpy as np
import pytest

from asv_gym import River, RiverEnv, bench, gate, policies, suites
from asv_gym.vector import RiverVectorEnv

TEST_SEED_BASE = 2**62


def geometry_key(river: River) -> str:
    """A fingerprint of a river's bank geometry."""
    h = hashlib.sha256()
    for bank in (river.left_bank, river.right_bank):
        h.update(np.ascontiguousarray(bank, dtype=np.float64).tobytes())
    return h.hexdigest()


def rivers_seen(venv: RiverVectorEnv, seeds: list[int]) -> tuple[set[str], set[object]]:
    """The bank geometries and river seeds of the episodes ``venv`` starts with ``seeds`` (built
    with ``max_steps=1``, so that each episode reports its metrics on its first step)."""
    venv.reset(seed=seeds)
    keys = {geometry_key(venv.river_of(i)) for i in range(venv.num_envs)}
    _, _, _, truncated, infos = venv.step(np.zeros((venv.num_envs, 1), dtype=np.float32))
    assert truncated.all()
    return keys, set(infos["episode_metrics"]["river_seed"].tolist())


def training_rivers() -> tuple[set[str], set[object]]:
    """Every river of the environment's default (training) pool: enough episodes to meet all."""
    venv = RiverVectorEnv(256, rays=0, max_steps=1)
    return rivers_seen(venv, list(range(256)))


@pytest.mark.parametrize("suite_id", ["standard", "quick"])
def test_no_test_suite_river_is_a_training_river(suite_id: str) -> None:
    train_keys, train_seeds = training_rivers()
    assert len(train_keys) == 16 and all(isinstance(s, int) and s < TEST_SEED_BASE for s in train_seeds)
    suite = suites.get_suite(suite_id)
    assert suite.split == "test"
    for family in suite.families:
        if family.scenario != "random":
            continue
        seeds = suite.seeds(family)
        venv = RiverVectorEnv(len(seeds), rays=0, max_steps=1, **family.env_params(suite.split))
        keys, river_seeds = rivers_seen(venv, seeds)
        assert not keys & train_keys, f"{suite_id}/{family.name} evaluates on a training river"
        if family.params.get("fixed_river") is None:
            assert all(isinstance(s, int) and s >= TEST_SEED_BASE for s in river_seeds), family.name
        else:
            assert river_seeds == {None}


def test_the_training_suite_runs_on_training_rivers_only() -> None:
    train_keys, _ = training_rivers()
    suite = suites.get_suite("standard-train")
    assert suite.split == "train"
    names = {f.name for f in suite.families}
    standard = suites.get_suite("standard").families
    assert names == {f.name for f in standard if not f.generalisation}
    assert set(suites.OTHER_RIVERS) <= {f.name for f in standard if f.generalisation}
    for family in suite.families:
        seeds = suite.seeds(family, 20)
        venv = RiverVectorEnv(len(seeds), rays=0, max_steps=1, **family.env_params(suite.split))
        keys, _ = rivers_seen(venv, seeds)
        assert keys <= train_keys, f"standard-train/{family.name} leaves the training pool"
    # Its episodes are not the test suite's.
    family = suite.families[0]
    assert not set(suite.seeds(family)) & set(suites.get_suite("standard").seeds(family))


def test_a_training_pool_cannot_reach_the_test_seeds() -> None:
    with pytest.raises(ValueError, match=r"river\.seed"):
        RiverEnv(river={"seed": TEST_SEED_BASE - 3}, river_pool=16)
    with pytest.raises(ValueError, match=r"river\.seed"):
        RiverEnv(split="test", river={"seed": TEST_SEED_BASE - 3}, river_pool=16)
    # The same parameters on the two splits give different rivers.
    a = RiverEnv(rays=0)
    b = RiverEnv(rays=0, split="test")
    a.reset(seed=0)
    b.reset(seed=0)
    assert geometry_key(a.river) != geometry_key(b.river)


def test_the_shipped_geojson_river_loads() -> None:
    river = River.from_geojson(suites.MEANDER)
    assert 1500.0 < river.length < 1700.0


def episodes_on(rivers: list[int], collided: set[int]) -> list[dict[str, object]]:
    """Ten episodes on each river, every one on the rivers in ``collided`` colliding."""
    out: list[dict[str, object]] = []
    for r in rivers:
        for _ in range(10):
            out.append(
                {
                    "collision": r in collided,
                    "grounding": False,
                    "near_miss_steps": 0,
                    "rms_offset_m": 1.0 + r,
                    "progress": 1.0,
                    "time_s": 100.0,
                    "return": 10.0 * r,
                    "encounters": [],
                    "river_seed": r,
                }
            )
    return out


def test_intervals_widen_when_outcomes_cluster_by_river() -> None:
    clustered = bench.FamilyResult("p", "f", list(range(40)), episodes_on([1, 2, 3, 4], {1, 2})).summary()
    independent = episodes_on([1, 2, 3, 4], {1, 2})
    for k, ep in enumerate(independent):
        ep["river_seed"] = k  # every episode its own river
    spread = bench.FamilyResult("p", "f", list(range(40)), independent).summary()
    rate, rate_iid = clustered["collision_rate"], spread["collision_rate"]
    assert isinstance(rate, bench.Interval) and isinstance(rate_iid, bench.Interval)
    assert rate.value == rate_iid.value == 0.5
    assert rate.lo is not None and rate.hi is not None and rate_iid.lo is not None and rate_iid.hi is not None
    assert rate.hi - rate.lo > 1.5 * (rate_iid.hi - rate_iid.lo)
    rms, rms_iid = clustered["rms_offset_m"], spread["rms_offset_m"]
    assert isinstance(rms, bench.Interval) and isinstance(rms_iid, bench.Interval)
    assert rms.lo is not None and rms.hi is not None and rms_iid.lo is not None and rms_iid.hi is not None
    assert rms.hi - rms.lo > 1.5 * (rms_iid.hi - rms_iid.lo)


def test_pooled_clusters_keep_fixed_and_generated_rivers_apart() -> None:
    standard = suites.get_suite("standard")
    fam = {f.name: f for f in standard.families}
    seed = TEST_SEED_BASE + 3
    labels = {
        "kerian": bench.river_label(fam["kerian"], None),
        "geojson": bench.river_label(fam["geojson"], None),
        "mixed": bench.river_label(fam["mixed"], seed),
        "narrow": bench.river_label(fam["narrow"], seed),
    }
    # Two fixed rivers, and one seed under two generator settings: four rivers.
    assert len(set(labels.values())) == 4, labels
    # One seed under the same settings in two families is one river.
    assert bench.river_label(fam["mixed+current"], seed) == labels["mixed"]
    # Pooled over families, every episode's cluster is its family's river label.
    sub = replace(standard, families=(fam["kerian"], fam["geojson"], fam["mixed"], fam["narrow"]))
    results = bench.run_suite([policies.make_policy("balance")], sub, episodes=2, progress=False)
    (pool,) = bench.pooled(results)
    clusters = pool.data()["collision_rate"]["clusters"]
    expected = [
        bench.cluster_label(fam[r.family], ep.get("river_seed"), seed)
        for r in results
        for ep, seed in zip(r.episodes, r.seeds, strict=True)
    ]
    assert clusters == expected
    # On a fixed river each episode is its own cluster.
    fixed = [c for c in clusters if json.loads(c).get("river") in (labels["kerian"], labels["geojson"])]
    assert len(fixed) == 4 and len(set(fixed)) == 4
    assert [r.episodes[0]["river"] for r in results[:2]] == [labels["kerian"], labels["geojson"]]


def test_the_generalisation_families_draw_what_the_default_family_never_does() -> None:
    d = suites.RANDOM_DEFAULTS
    general = {f.name: {**d, **f.params} for f in suites.get_suite("standard").families if f.generalisation}
    assert set(general) == {*suites.OTHER_RIVERS, "dense", "dense+current", "dense+yielding"} | {
        "fast-current",
        "long-bendy",
    }
    for name in ("dense", "dense+current", "dense+yielding"):
        assert general[name]["targets"][0] > d["targets"][1], name
    assert general["dense+yielding"]["rule_keeping"] == 1.0
    assert general["fast-current"]["max_current"] > d["max_current"]
    for name in ("narrow", "long-bendy"):
        assert general[name]["river"]["max_curvature"] > d["river"]["max_curvature"], name
    assert general["long-bendy"]["river"]["length"] > d["river"]["length"]
    for name in ("kerian", "geojson"):
        assert general[name]["fixed_river"] is not None, name


@pytest.mark.parametrize("name", ["dense", "dense+yielding"])
def test_dense_episodes_place_more_ships_than_training_draws(name: str) -> None:
    suite = suites.get_suite("standard")
    family = next(f for f in suite.families if f.name == name)
    seeds = suite.seeds(family)
    venv = RiverVectorEnv(len(seeds), rays=0, max_steps=1, **family.env_params(suite.split))
    venv.reset(seed=seeds)
    _, _, _, truncated, infos = venv.step(np.zeros((venv.num_envs, 1), dtype=np.float32))
    assert truncated.all()
    ships = [sum(e["kind"] == "target" for e in es) for es in infos["episode_metrics"]["encounters"]]
    # A placement that finds no room is left out, so a few episodes may hold fewer than 3.
    assert np.mean(ships) >= 3.5 and sum(n >= 3 for n in ships) >= 0.9 * len(ships), ships
    assert max(ships) == 5


def test_the_generalisation_families_are_pooled_apart() -> None:
    standard = suites.get_suite("standard")
    fam = {f.name: f for f in standard.families}
    sub = replace(standard, families=(fam["head-on"], fam["tight"], fam["dense"], fam["narrow"]))
    balance = [policies.make_policy("balance")]
    results = bench.run_suite(balance, sub, episodes=2, max_steps=20, progress=False)
    doc = bench.to_json(sub, results)
    ((pool,), (general,)) = doc["pooled"], doc["generalisation"]
    assert (pool["family"], pool["episodes"]) == ("pooled", 2)
    assert (general["family"], general["episodes"]) == ("generalisation", 4)
    head_on = next(r for r in doc["results"] if r["family"] == "head-on")
    assert pool["data"] == head_on["data"]
    # The gate compares the generalisation pool with a stored run's too.
    checks = gate.check_regressions(doc, doc)
    assert any(c.family == "generalisation" and c.status == "pass" for c in checks)
    assert not any(c.failed for c in checks)
    # A suite without generalisation families has no such pool.
    assert "generalisation" not in bench.to_json(replace(sub, families=sub.families[:2]), results[:2])
