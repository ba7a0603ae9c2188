"""The multi-agent environment: PettingZoo's API and seed tests, one agent is River-v0, two-sided
verdicts, planners as vessels, bad input."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from pettingzoo.test import parallel_api_test, parallel_seed_test

from asv_gym import RiverEnv
from asv_gym.multi import MultiRiverEnv

STRAIGHT = {
    "kind": "generated",
    "seed": 4,
    "length": 1500.0,
    "width_min": 120.0,
    "width_max": 150.0,
    "max_curvature": 0.0002,
}
HEAD_ON: dict[str, Any] = {
    "river": STRAIGHT,
    "asv": {"station": 100.0},
    "targets": [{"station": 700.0, "direction": "upstream", "speed": 2.0, "conduct": "agent"}],
    "sim": {"max_time": 600.0},
}


def test_pettingzoo_api_test_passes() -> None:
    with warnings.catch_warnings():
        # Warned whenever an episode ends with agents that never were in it (possible_agents
        # holds every ship the random family may draw).
        warnings.filterwarnings("ignore", "No agents present")
        parallel_api_test(MultiRiverEnv(targets=[1, 3]), num_cycles=400)


def test_pettingzoo_seed_test_passes_and_a_seed_fixes_every_step() -> None:
    parallel_seed_test(lambda: MultiRiverEnv(targets=[1, 3]), num_cycles=50)
    # The seed test of PettingZoo 1.25-1.28 compares only the first step: compare whole episodes.
    runs = []
    for _ in range(2):
        env = MultiRiverEnv(targets=[2, 3], rays=3)
        obs, _ = env.reset(seed=12)
        trace: list[Any] = [sorted((a, o.tobytes()) for a, o in obs.items())]
        rng = np.random.default_rng(0)
        while env.agents:
            acts = {a: rng.uniform(-1, 1, 1).astype(np.float32) for a in env.agents}
            obs, rew, te, tr, _ = env.step(acts)
            trace.append(sorted((a, o.tobytes(), rew[a], te[a], tr[a]) for a, o in obs.items()))
        runs.append(trace)
    assert runs[0] == runs[1] and len(runs[0]) > 50


def test_one_agent_is_river_v0() -> None:
    single, multi = RiverEnv(rays=5), MultiRiverEnv(rays=5, agents=0.0)
    for seed in (0, 1, 2):
        o1, _ = single.reset(seed=seed)
        o2, _ = multi.reset(seed=seed)
        assert multi.agents == ["ship_0"]
        np.testing.assert_array_equal(o1, o2["ship_0"])
        done = False
        while not done:
            a = single.expert_action("vo")
            np.testing.assert_array_equal(a, multi.expert_action("ship_0", "vo"))
            o1, r1, te1, tr1, i1 = single.step(a)
            o2, r2, te2, tr2, i2 = multi.step({"ship_0": a})
            np.testing.assert_array_equal(o1, o2["ship_0"])
            assert (r1, te1, tr1) == (r2["ship_0"], te2["ship_0"], tr2["ship_0"])
            done = te1 or tr1
        assert i1["episode_metrics"] == i2["ship_0"]["episode_metrics"]
        assert multi.agents == []


def test_a_head_on_pair_is_judged_from_both_sides() -> None:
    env = MultiRiverEnv(HEAD_ON)
    env.reset(seed=0)
    assert env.agents == ["ship_0", "ship_1"]
    ends: dict[str, dict[str, Any]] = {}
    while env.agents:
        _, _, te, tr, infos = env.step({a: env.expert_action(a, "colreg-apf") for a in env.agents})
        ends.update({a: infos[a]["episode_metrics"] for a in infos if te[a] or tr[a]})
    for agent, other in (("ship_0", "target 0"), ("ship_1", "asv")):
        m = ends[agent]
        assert m["end_reason"] == "end-of-reach" and m["is_success"]
        (e,) = m["encounters"]
        assert (e["obstacle"], e["encounter"], e["rule_14"], e["fault"]) == (other, "head-on", True, None)


def test_a_collision_between_agents_ends_both_and_both_are_at_fault() -> None:
    # Both hold their lanes: neither gives way as Rule 14 asks of each.
    env = MultiRiverEnv(HEAD_ON)
    env.reset(seed=0)
    ends: dict[str, dict[str, Any]] = {}
    while env.agents:
        _, _, te, _, infos = env.step({a: env.expert_action(a, "balance") for a in env.agents})
        for a in te:
            if te[a]:
                ends[a] = infos[a]["episode_metrics"]
                assert infos[a]["reward_terms"]["collision"] < 0
    assert set(ends) == {"ship_0", "ship_1"}
    for m in ends.values():
        assert m["end_reason"] == "collision" and m["collision"]
        (e,) = m["encounters"]
        assert (e["encounter"], e["rule_14"], e["fault"]) == ("head-on", False, "own")


def test_a_planner_steers_a_vessel_that_is_judged_but_not_an_agent() -> None:
    env = MultiRiverEnv(HEAD_ON, planners={"ship_1": "sbmpc"}, render_mode="rgb_array")
    env.reset(seed=0)
    assert env.agents == ["ship_0"]
    while env.agents:
        env.step({"ship_0": env.expert_action("ship_0", "colreg-apf")})
    m = env.planner_metrics()["ship_1"]
    assert m["encounters"][0]["obstacle"] == "asv" and m["encounters"][0]["encounter"] == "head-on"
    # Sailed on to its own end after the ASV's part ended.
    assert m["end_reason"] is not None
    frame = env.render()
    assert frame is not None and frame.shape == (480, 640, 3)
    assert env.render_agent("ship_1").shape == (480, 640, 3)


def test_a_ship_the_scenario_pilots_is_judged_but_not_an_agent() -> None:
    from asv_gym.multi_vector import MultiVectorEnv

    piloted = {**HEAD_ON, "targets": [{**HEAD_ON["targets"][0], "avoidance": "vo"}]}
    env = MultiRiverEnv(piloted)
    env.reset(seed=0)
    assert env.agents == ["ship_0"] and env._task.pilots == [None, "vo"]
    while env.agents:
        env.step({"ship_0": env.expert_action("ship_0", "colreg-apf")})
    assert env.planner_metrics()["ship_1"]["end_reason"] is not None
    # In the batch its slot is padding: never alive, zero observation and reward.
    venv = MultiVectorEnv(2, piloted)
    venv.reset([0, 1])
    assert venv.alive.tolist() == [True, False, True, False]
    for _ in range(20):
        obs, rewards, _, _ = venv.step(np.zeros(4))
        assert not obs[1].any() and rewards[1] == 0.0 and not venv.alive[1]


def test_a_ferry_agent_crosses_to_its_landing_and_lands() -> None:
    # From the right bank to the left, far from the ASV; steered by each planner from its side.
    ferry = {"station": 900.0, "offset": -50.0, "landing_offset": 50.0, "speed": 1.5, "conduct": "agent"}
    for method in ("colreg-apf", "vo", "sbmpc"):
        env = MultiRiverEnv({**HEAD_ON, "targets": [ferry]}, render_mode="rgb_array")
        obs, _ = env.reset(seed=0)
        progress = env.observation_names().index("progress")
        assert env.agents == ["ship_0", "ship_1"] and obs["ship_1"][progress] == pytest.approx(0.0, abs=1e-6)
        ends: dict[str, dict[str, Any]] = {}
        while env.agents:
            _, rewards, te, tr, infos = env.step({a: env.expert_action(a, method) for a in env.agents})
            ends.update({a: infos[a]["episode_metrics"] for a in infos if te[a] or tr[a]})
            if "ship_1" in ends and "ship_1" in rewards and te["ship_1"]:
                # Landing is the ferry's success: no collision term.
                assert infos["ship_1"]["reward_terms"]["collision"] == 0.0
        m = ends["ship_1"]
        assert (m["end_reason"], m["is_success"], m["rule_9"]) == ("landed", True, None), (method, m)
        assert m["progress"] > 0.85
        assert env.render_agent("ship_1").shape == (480, 640, 3)


def test_bad_input_is_named() -> None:
    with pytest.raises(ValueError, match="planners"):
        MultiRiverEnv(HEAD_ON, planners={"ship_9": "vo"})
    with pytest.raises(ValueError, match="planners"):
        MultiRiverEnv(HEAD_ON, planners={"ship_1": "autopilot"})
    with pytest.raises(ValueError, match="agents"):
        MultiRiverEnv(agents=1.5)
    # A ferry is piloted only as an agent; a scripted one steers for its landing.
    scripted_ferry: dict[str, Any] = {"station": 700.0, "offset": -50.0, "landing_offset": 50.0}
    scripted_ferry.update(speed=1.5, avoidance="vo")
    with pytest.raises(ValueError, match=r"targets\[0\]\.avoidance.*not an agent"):
        MultiRiverEnv({**HEAD_ON, "targets": [scripted_ferry]})
    with pytest.raises(ValueError, match=r"targets\[0\]\.conduct.*MultiTask"):
        RiverEnv(HEAD_ON)
    with pytest.raises(ValueError, match=r"`agents` = 0\.5.*MultiTask"):
        RiverEnv(agents=0.5)
    env = MultiRiverEnv(HEAD_ON)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="missing action for agent 'ship_1'"):
        env.step({"ship_0": np.zeros(1, np.float32)})
    with pytest.raises(ValueError, match="ship_7"):
        env.step({"ship_0": np.zeros(1), "ship_1": np.zeros(1), "ship_7": np.zeros(1)})
    with pytest.raises(ValueError, match=r"agent 'ship_1'.*finite"):
        env.step({"ship_0": np.zeros(1), "ship_1": np.array([np.nan])})
    with pytest.raises(ValueError, match="shape"):
        env.step({"ship_0": np.zeros(1), "ship_1": np.zeros(3)})
    # Nothing was stepped by the refused calls.
    assert env._task.agents_done == [False, False] and env.vessel_states.shape == (2, 6)


def test_the_shared_policy_vec_env_is_each_world_stepped_alone() -> None:
    from asv_gym.sb3 import MultiAgentVecEnv

    venv = MultiAgentVecEnv(3, targets=[1, 3], rays=3, max_steps=80)
    k = venv.agent_slots
    assert venv.num_envs == 3 * k == 12
    venv.seed(100)
    obs = venv.reset()
    alone = [MultiRiverEnv(targets=[1, 3], rays=3, max_steps=80) for _ in range(3)]
    env_obs = [env.reset(seed=100 + w * k)[0] for w, env in enumerate(alone)]
    ended = 0
    for t in range(200):
        actions = np.sin(np.arange(12) * 0.7 + t * 0.3).astype(np.float32).reshape(-1, 1)
        for w, env in enumerate(alone):
            names = list(env._names)
            for j in range(k):
                slot = obs[w * k + j]
                if j < len(names) and names[j] in env_obs[w]:
                    np.testing.assert_array_equal(slot, env_obs[w][names[j]], err_msg=f"step {t} world {w}")
                else:
                    assert not slot.any()
        obs, rewards, dones, infos = venv.step(actions)
        for w, env in enumerate(alone):
            names = list(env._names)
            acts = {a: actions[w * k + names.index(a)] for a in env.agents}
            env_obs[w], r, te, tr, inf = env.step(acts)
            for a in acts:
                i = w * k + names.index(a)
                assert rewards[i] == np.float32(r[a]) and dones[i] == (te[a] or tr[a])
                if dones[i]:
                    assert infos[i]["episode_metrics"] == inf[a]["episode_metrics"]
                    np.testing.assert_array_equal(infos[i]["terminal_observation"], env_obs[w][a])
            # A slot whose agent's part has ended reads zeros.
            env_obs[w] = {a: o for a, o in env_obs[w].items() if a in env.agents}
            if not env.agents:
                env_obs[w], _ = env.reset()
                ended += 1
    assert ended >= 3


def test_ppo_trains_one_policy_shared_by_every_agent() -> None:
    from stable_baselines3 import PPO

    from asv_gym.sb3 import MultiAgentVecEnv

    venv = MultiAgentVecEnv(2, targets=[1, 2], max_steps=50)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(2 * venv.num_envs * 32)
    assert model.num_timesteps >= 2 * venv.num_envs * 32


def _part(collided_with: str | None, fault: str | None, success: bool = False) -> dict[str, Any]:
    encounter = {"obstacle": collided_with or "obstacle 0", "fault": fault, "rule_14": None}
    encounter.update(rule_15=None, rule_17=None)
    return {"is_success": success, "collision": fault is not None, "encounters": [encounter]}


def test_the_multi_suite_splits_fault_by_the_two_sides_verdicts() -> None:
    from asv_gym.bench.multi import Outcome

    out = Outcome()
    # The ASV at fault, the other stood on lawfully: the ASV's side only.
    out.add_episode({0: _part("target 0", "own"), 1: _part("asv", "other")})
    # Both at fault (a shared fault counts), between two ships of side B.
    out.add_episode({0: _part(None, None, True), 1: _part("target 1", "shared"), 2: _part("target 0", "own")})
    # The other ship at fault.
    out.add_episode({0: _part("target 0", "other"), 1: _part("asv", "own")})
    assert out.split == {"both": 1, "a": 1, "b": 1, "neither": 0}
    assert out.episodes == 3 and out.collision_episodes == 3
    assert (out.sides["a"].parts, out.sides["a"].own_collisions, out.sides["a"].successes) == (3, 1, 1)
    assert (out.sides["b"].parts, out.sides["b"].own_collisions) == (4, 3)


def test_the_multi_suite_runs_a_pairing() -> None:
    from asv_gym.bench.multi import markdown, pooled, run_pairing, summary
    from asv_gym.policies import make_policy

    apf = make_policy("colreg-apf")
    row = run_pairing(apf, apf, "two-head-on", 4).row()
    assert row["episodes"] == 4 and row["a"]["parts"] == row["b"]["parts"] == 4
    assert row["a"]["rule_14"]["value"] is not None
    table = markdown({"results": [{"family": "two-head-on", "policy_a": "x", "policy_b": "y", **row}]})
    assert "| two-head-on | x / y |" in table
    # Pooled over families (and seeds named as one method): counts add up.
    other = run_pairing(apf, apf, "two-overtaking", 3).row()
    doc = {
        "results": [
            {"family": "two-head-on", "policy_a": "m/seed_0", "policy_b": "m/seed_0", **row},
            {"family": "two-overtaking", "policy_a": "m/seed_1", "policy_b": "m/seed_1", **other},
        ]
    }
    (all_,) = pooled(doc, lambda p: p.split("/")[0])
    assert (all_["policy_a"], all_["episodes"], all_["a"]["parts"]) == ("m", 7, 7)
    judged = row["a"]["counts"]["rule_14_judged"] + other["a"]["counts"]["rule_14_judged"]
    kept = row["a"]["counts"]["rule_14_kept"] + other["a"]["counts"]["rule_14_kept"]
    assert all_["a"]["rule_14"]["value"] == pytest.approx(kept / judged)
    # The seeds of a learned method pool into one row of the summary.
    for r, seed in zip(doc["results"], (0, 1), strict=True):
        r["policy_a"] = r["policy_b"] = f"sb3:runs/m/seed_{seed}/model.zip"
    text = summary(doc)
    assert "| all | sb3: m (2 seeds) / sb3: m (2 seeds) |" in text and "| sb3: m (2 seeds) |" in text


def mirrored_pair(asv_station: float) -> dict[str, Any]:
    """A straight, even reach 100 m wide in still water: the ASV at ``asv_station``, 10 m to
    port, and an agent 300 m from the downstream end, bound upstream, 10 m to its own port."""
    river = {"kind": "banks", "left": [[0, 50], [1500, 50]], "right": [[0, -50], [1500, -50]]}
    ship = {"lane_offset": 5.0, "speed": 2.5}
    return {
        "river": river,
        "asv": {"station": asv_station, "offset": 10.0, **ship},
        "targets": [
            {"station": 1200.0, "offset": -10.0, "direction": "upstream", "conduct": "agent", **ship}
        ],
        "current": {"max_speed": 0.0},
    }


def test_a_ship_bound_upstream_sees_its_mirror_image_as_the_asv_does() -> None:
    # A straight, even reach in still water: the ASV 300 m from the upstream end, 10 m to port;
    # an agent 300 m from the downstream end, bound upstream, 10 m to its own port. Every slot
    # (offset, banks, heading, station, the other ship ahead) and every reward must agree.
    env = MultiRiverEnv(mirrored_pair(asv_station=300.0), rays=5)
    obs, _ = env.reset(seed=0)
    for t in range(40):
        np.testing.assert_allclose(obs["ship_0"], obs["ship_1"], atol=1e-5, err_msg=f"step {t}")
        turn = np.array([0.4 * np.sin(t / 5)], np.float32)
        obs, rewards, _, _, _ = env.step({"ship_0": turn, "ship_1": turn})
        assert rewards["ship_0"] == pytest.approx(rewards["ship_1"], abs=1e-9)


def test_the_stored_multi_suite_results_reproduce() -> None:
    import json
    from pathlib import Path

    from asv_gym.bench.multi import run_pairing, to_json
    from asv_gym.policies import make_policy

    stored = json.loads((Path(__file__).parents[1] / "baselines" / "results" / "multi.json").read_text())
    episodes = stored["episodes"]
    for a, b, family in (("vo", "sbmpc", "four-current"), ("sbmpc", "sbmpc", "six-ferries")):
        (want,) = [
            r for r in stored["results"] if (r["policy_a"], r["policy_b"], r["family"]) == (a, b, family)
        ]
        row = run_pairing(make_policy(a), make_policy(b), family, episodes).row()
        got = {"family": family, "policy_a": a, "policy_b": b, **row}
        assert json.loads(to_json({"results": [got]}))["results"][0] == want


ACTIONS: st.SearchStrategy[Any] = st.one_of(
    hnp.arrays(
        st.sampled_from([np.float16, np.float32, np.float64, np.int8, np.int64, np.bool_, np.complex64]),
        st.sampled_from([(), (1,), (2,), (1, 1), (0,)]),
    ),
    st.floats(allow_nan=True, allow_infinity=True),
    st.none(),
    st.text(max_size=3),
)


@settings(max_examples=60, deadline=None)
@given(
    steps=st.lists(
        st.dictionaries(st.sampled_from(["ship_0", "ship_1", "ship_2", "asv", ""]), ACTIONS, max_size=3),
        min_size=1,
        max_size=8,
    )
)
def test_any_action_dict_steps_or_is_refused_losing_nothing(steps: list[dict[str, Any]]) -> None:
    env = MultiRiverEnv(HEAD_ON)
    env.reset(seed=0)
    for actions in steps:
        before = env.vessel_states.copy()
        try:
            obs, rewards, _, _, _ = env.step(actions)
        except (ValueError, TypeError) as e:
            assert "action" in str(e) or "agent" in str(e), e
            np.testing.assert_array_equal(env.vessel_states, before)
            continue
        assert set(obs) == set(actions) and all(np.isfinite(r) for r in rewards.values())
        if not env.agents:
            env.reset(seed=1)


def test_an_agent_ending_among_others_reads_its_own_motion_and_the_physics_steps_time() -> None:
    # The mirrored pair of the mirror test, the ASV given 100 m less to go: it reaches its end
    # while the ship bound upstream sails on. Its final observation still reads its own motion
    # (still water: no current), as the ASV's final step does alone. (A 0.1 s physics step, so
    # that the period's end and a physics step's seldom coincide.)
    env = MultiRiverEnv({**mirrored_pair(asv_station=400.0), "sim": {"dt": 0.1}})
    names = env.observation_names()
    env.reset(seed=0)
    while "ship_0" in env.agents:
        obs, _, te, _, infos = env.step({a: np.zeros(1, np.float32) for a in env.agents})
    assert te["ship_0"] and env.agents == ["ship_1"]
    final = dict(zip(names, obs["ship_0"], strict=True))
    assert final["current_surge"] == 0.0 and final["current_sway"] == 0.0
    assert final["surge"] > 0.4
    # Its part ended at a physics step, not at the control period's end.
    assert infos["ship_0"]["episode_metrics"]["time_s"] % 1.0 != 0.0


def test_the_vector_env_reads_no_padding_and_checks_seeds() -> None:
    from asv_gym.multi_vector import MultiVectorEnv

    piloted = {**HEAD_ON, "targets": [{**HEAD_ON["targets"][0], "avoidance": "vo"}]}
    venv = MultiVectorEnv(2, piloted)
    venv.reset([0, 1])
    actions = np.where(venv.alive, 0.0, np.nan)
    assert np.isnan(actions).sum() == 2
    venv.step(actions)  # the piloted ships' slots hold NaN: not read
    with pytest.raises(ValueError, match=r"seeds\[1\]"):
        venv.reset([0, -1])
    with pytest.raises(TypeError, match=r"seeds\[0\]"):
        venv.reset([True, 1])
    with pytest.raises(ValueError, match="one per world"):
        venv.reset([0])
