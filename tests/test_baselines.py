"""The learned baselines' tooling: PPO fine-tuning starts from the DAgger policy it is given, the
shoal guidance imitates exactly where it says, and the seed tables compute what they say."""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

BASELINES = Path(__file__).resolve().parent.parent / "baselines"


def script(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, BASELINES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_seed_statistics_on_hand_made_values() -> None:
    report = script("report")
    # A quarter cut from each end of 8 values: the middle four.
    assert report.iqm([6, 1, 100, 3, -100, 2, 5, 4]) == 3.5
    assert report.iqm([7.0]) == 7.0
    m, lo, hi = report.across([0.1, 0.2, 0.3])
    half = 4.303 * 0.1 / math.sqrt(3)
    assert m == pytest.approx(0.2) and lo == pytest.approx(0.2 - half) and hi == pytest.approx(0.2 + half)
    # A rate's or a graded score's interval stays within [0, 1] (the seeds' spread must not put
    # Rule 9 below 0 or the progress above 1); seeds without a value are left out.
    assert report.across([0.1, 0.2, 0.3], unit=True)[1] == 0.0
    assert report.across([0.7, 0.8, 0.99], unit=True)[2] == 1.0
    bounded = {m for m, metric in report.METRIC.items() if metric.unit}
    assert {"collision_rate", "rule_17", "rule_9", "rule_8_score", "progress"} <= bounded
    assert not bounded & {"cpa_p5_m", "mean_return", "rule_8_lead_s", "rms_offset_m"}
    assert report.across([None, 0.5]) == (0.5, 0.5, 0.5)
    assert report.across([None]) is None
    assert report.method_of("sb3:baselines/models/ppo-dagger/seed_2/model.zip") == "sb3: ppo-dagger"
    assert report.method_of("colreg-apf") == "colreg-apf"


def test_the_targets_table_judges_each_method_against_the_best_planner() -> None:
    report = script("report")

    def row(policy: str, family: str, **values: float) -> dict[str, object]:
        metrics = {m: {"value": v, "lo": v / 2, "hi": 2 * v} for m, v in values.items()}
        # 1 collision in 500 episodes (what the bound on vo's rate is computed from).
        data = {"collision_rate": {"successes": 1, "n": 500}}
        return {"policy": policy, "family": family, **metrics, "data": data}

    common = {"grounding_rate": 0.0, "rule_8_score": 0.3, "rule_9": 0.1, "rule_15": 0.9, "rule_17": 0.7}
    seed = lambda k: f"sb3:m/x/seed_{k}/model.zip"  # noqa: E731
    doc = {
        "pooled": [
            row("vo", "pooled", collision_rate=0.004, collision_own_fault_rate=0.004, rule_14=0.95, **common),
            row("sbmpc", "pooled", collision_rate=0.01, collision_own_fault_rate=0.01, rule_14=0.9, **common),
            *(
                row(seed(k), "pooled", collision_rate=c, collision_own_fault_rate=c, rule_14=0.96, **common)
                for k, c in ((0, 0.004), (1, 0.006))
            ),
        ],
        "results": [row(seed(k), "tight", rule_2b=v) for k, v in ((0, 0.96), (1, 0.9))],
    }
    lines = report.targets_table(doc).splitlines()
    assert len(lines) == 3
    cells = [c.strip() for c in lines[2].strip("|").split("|")]
    assert cells[:2] == ["sb3: x", "pooled"]
    # The mean of the seeds, 0.5 %: under 1 %, and not above vo's Wilson bound for 1 in 500 (1.1 %).
    assert cells[2].startswith("yes (0.005") and cells[3] == "yes (0.005 [0.000, 0.018]; vo ≤ 0.011)"
    # Rule 14 above the best planner's (vo, 0.95); the rest level with it, which meets the target.
    assert cells[7] == "yes (0.96; vo 0.95)" and all(c.startswith("yes") for c in cells[4:10])
    # The worse seed decides `tight`.
    assert cells[10] == "no (0.90)"
    # 1.5 %: over both bounds.
    doc["pooled"] = [
        *doc["pooled"][:2],
        row(
            "sb3:m/y/seed_0/model.zip",
            "pooled",
            collision_rate=0.015,
            collision_own_fault_rate=0.015,
            rule_14=0.9,
            **common,
        ),
    ]
    cells = [c.strip() for c in report.targets_table(doc).splitlines()[2].strip("|").split("|")]
    assert cells[0] == "sb3: y" and cells[2].startswith("no (") and cells[3].startswith("no (")
    assert cells[7] == "no (0.90; vo 0.95)" and cells[10] == ""


def test_fine_tuning_starts_from_the_dagger_policy(tmp_path: Path) -> None:
    from asv_gym.bench.models import load_model

    dagger, ppo = tmp_path / "dagger", tmp_path / "ppo"
    run = [
        sys.executable,
        str(BASELINES / "bc_dagger.py"),
        "--iterations",
        "0",
        "--envs",
        "4",
        "--dense-envs",
        "1",
        "--tight-envs",
        "1",
    ]
    subprocess.run([*run, "--steps", "20", "--epochs", "1", "--out", str(dagger)], check=True)
    # Two rollouts of 4 × 256 steps, all of them value-only warm-up.
    tune = [
        sys.executable,
        str(BASELINES / "train_ppo.py"),
        "--init",
        str(dagger),
        "--envs",
        "4",
        "--dense-envs",
        "1",
        "--river-envs",
        "1",
        "--tight-envs",
        "0",
        "--randomise-dynamics",
    ]
    subprocess.run(
        [*tune, "--steps", "2048", "--critic-warmup", "2048", "--init-std", "0.3", "--out", str(ppo)],
        check=True,
    )
    before = load_model(str(dagger / "model.zip")).policy.state_dict()
    after = load_model(str(ppo / "model.zip")).policy.state_dict()
    actor = [k for k in before if k.startswith(("mlp_extractor.policy_net", "action_net"))]
    critic = [k for k in before if k.startswith(("mlp_extractor.value_net", "value_net"))]
    assert actor and critic
    for k in actor:
        assert np.array_equal(before[k].numpy(), after[k].numpy()), f"{k} moved during the warm-up"
    assert any(not np.array_equal(before[k].numpy(), after[k].numpy()) for k in critic)
    assert np.allclose(after["log_std"].numpy(), math.log(0.3))
    # The statistics PPO saves start from DAgger's: its observation count and more.
    d = json.loads((dagger / "normalization.json").read_text())
    p = json.loads((ppo / "normalization.json").read_text())
    assert p["count"] > d["count"] == 80


def test_the_training_mixture_labels_each_part_with_its_expert() -> None:
    from baselines.mixture import training_mixture

    venv = training_mixture(7, tight_envs=1, dense_envs=2, river_envs=1, randomise_dynamics=True)
    assert [p.num_envs for p in venv.parts] == [3, 2, 1, 1]
    venv.seed(5)
    venv.reset()
    names = ["vo", "sbmpc", "vo", "colreg-apf-r2"]
    mixed = venv.expert_actions(names)
    parts = [p.expert_actions(n) for p, n in zip(venv.parts, names, strict=True)]
    assert np.array_equal(mixed, np.concatenate(parts))
    one = np.concatenate([p.expert_actions("vo") for p in venv.parts])
    assert np.array_equal(venv.expert_actions("vo"), one)
    with pytest.raises(ValueError, match="2 planner names for 4 parts"):
        venv.expert_actions(["vo", "vo"])
    with pytest.raises(ValueError, match="tight_envs \\+ dense_envs \\+ river_envs"):
        training_mixture(4, tight_envs=1, dense_envs=3)
    # Settings reach every part: 6 obstacle slots of 6 values after the 15 own slots and 9 rays.
    wide = training_mixture(4, tight_envs=1, dense_envs=1, river_envs=1, nearest=6)
    assert {p.observation_space.shape for p in wide.parts} == {(15 + 9 + 6 * 6,)}


def test_shoal_guidance_imitates_the_teacher_only_on_shoals_in_range() -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from baselines.guidance import TEACHER, ShoalGuidance
    from baselines.mixture import training_mixture

    # Short episodes, so that the same-step autoreset is crossed.
    venv = training_mixture(5, tight_envs=2, dense_envs=1, max_steps=40)
    venv.seed(3)
    env = VecNormalize(VecMonitor(venv))
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=16, seed=0, device="cpu")
    model.set_logger(Logger(None, []))
    guidance = ShoalGuidance(venv, env, epochs=30, lr=1e-3)
    near = ShoalGuidance(venv, env, epochs=1, lr=1e-3, reach=0.6)
    stopping = ShoalGuidance(venv, env, epochs=1, lr=1e-3, until=5 * 60)
    obs = np.asarray(env.reset())
    # The hooks in the order SB3's learn() calls them: nothing is fitted before a rollout.
    for g in (guidance, near, stopping):
        g.init_callback(model)
        g.on_training_start({}, {})
        g.on_rollout_start()
    # (A reset puts no shoal in range; a state held from it waits for the first rollout's.)
    early = ShoalGuidance(venv, env, epochs=1, lr=1e-3)
    early.init_callback(model)
    early.on_training_start({}, {})
    early.states, early.labels = [obs[3:4]], [np.zeros((1, 1), np.float32)]
    early.on_rollout_start()
    assert early.fitted == 0 and len(early.states) == 1
    names = venv.parts[-1].venv.observation_names()
    slot = [[names.index(f"obstacle_{k}_{f}") for k in range(4)] for f in ("present", "x", "y")]
    states, labels, near_count, seen_elsewhere, ended = [], [], 0, 0, 0
    before_stop = 0
    for step in range(120):
        raw = env.get_original_obs()
        teacher = venv.expert_actions(TEACHER)
        present = raw[:, slot[0]] > 0.5
        within = np.hypot(raw[:, slot[1]], raw[:, slot[2]]) < 0.6
        mask = present[3:].any(axis=1)
        states.append(obs[3:][mask])
        labels.append(teacher[3:][mask])
        before_stop += int(mask.sum()) if step < 60 else 0
        near_count += int((present & within)[3:].any(axis=1).sum())
        seen_elsewhere += int(present[:3].any(axis=1).sum())
        if step == 119:
            break
        result = env.step(teacher)
        obs = np.asarray(result[0])
        ended += int(result[2][3:].sum())
        model.num_timesteps += 5  # as PPO counts, before its callbacks' on_step
        assert guidance.on_step() and near.on_step() and stopping.on_step()
    # Exactly the states of the two shoal environments with an obstacle in a slot, as the
    # policy sees them (normalised), each with the teacher's action for it, across episode
    # ends; none of the others' (the dense part sees ships in its slots too); with a reach,
    # only the nearer.
    assert ended > 0 and seen_elsewhere > 0
    assert np.array_equal(np.concatenate(guidance.states), np.concatenate(states))
    assert np.array_equal(np.concatenate(guidance.labels), np.concatenate(labels))
    assert 0 < sum(len(x) for x in near.states) == near_count < len(np.concatenate(states))
    # From step `until` on, nothing more.
    assert 0 < sum(len(x) for x in stopping.states) == before_stop < len(np.concatenate(states))
    x = torch_tensor(np.concatenate(guidance.states))
    y = np.concatenate(guidance.labels)

    def error() -> float:
        mean = model.policy.get_distribution(x).distribution.mean.detach().numpy()
        return float(np.mean((mean - y) ** 2))

    before = error()
    guidance.on_rollout_start()
    assert guidance.fitted == len(x) and not guidance.states
    assert error() < 0.5 * before


def test_shoal_guidance_refuses_discrete_actions() -> None:
    from stable_baselines3.common.vec_env import VecNormalize

    from baselines.guidance import ShoalGuidance
    from baselines.mixture import training_mixture

    discrete = training_mixture(2, tight_envs=1, discrete_actions=5)
    with pytest.raises(ValueError, match="imitates continuous actions"):
        ShoalGuidance(discrete, VecNormalize(discrete), epochs=1, lr=1e-3)


def torch_tensor(x: np.ndarray) -> Any:
    import torch

    return torch.as_tensor(x, dtype=torch.float32)


def test_shoal_guidance_needs_shoals_to_imitate_on(tmp_path: Path) -> None:
    run = [sys.executable, str(BASELINES / "train_ppo.py"), "--out", str(tmp_path), "--steps", "16"]
    for extra, message in (
        (["--shoal-guidance", "2", "--tight-envs", "0"], "--shoal-guidance needs --tight-envs"),
        (["--shoal-guidance", "-1"], "--shoal-guidance must be 0 or more, got -1"),
        (["--guidance-until", "1.5"], "--guidance-until must be in [0, 1], got 1.5"),
        (["--guidance-reach", "0"], "--guidance-reach must be in (0, 1], got 0.0"),
        (["--guidance-teacher", "autopilot"], "invalid choice: 'autopilot'"),
    ):
        bad = subprocess.run([*run, *extra], capture_output=True, text=True)
        assert bad.returncode == 2 and message in bad.stderr


def test_dagger_takes_the_observation_slots_and_a_teacher_for_dense_traffic(tmp_path: Path) -> None:
    from asv_gym.bench.models import load_model

    run = [sys.executable, str(BASELINES / "bc_dagger.py"), "--iterations", "0", "--envs", "3"]
    run += ["--dense-envs", "1", "--tight-envs", "1", "--steps", "5", "--epochs", "1"]
    subprocess.run([*run, "--nearest", "6", "--dense-expert", "sbmpc", "--out", str(tmp_path)], check=True)
    assert load_model(str(tmp_path / "model.zip")).observation_space.shape == (60,)
    assert len(json.loads((tmp_path / "normalization.json").read_text())["mean"]) == 60
    bad = subprocess.run(
        [*run[:2], "--dense-envs", "0", "--dense-expert", "vo"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and "--dense-expert vo needs --dense-envs above 0" in bad.stderr


MODELS = BASELINES / "models"
METHODS = ("ppo", "dagger", "ppo-dagger")


def test_five_training_seeds_of_each_learned_baseline_are_committed() -> None:
    for method in METHODS:
        assert len(list((MODELS / method).glob("seed_*"))) == 5, method
        for seed in range(5):
            folder = MODELS / method / f"seed_{seed}"
            assert (folder / "model.zip").is_file(), folder
            assert (folder / "normalization.json").is_file(), folder


#: How far a learned model's continuous results may move between machines, relative. The
#: simulator is bit for bit the same everywhere, but torch's float32 matrix products take
#: CPU-specific paths (MKL's AVX2 and AVX-512 kernels sum in different orders), so a policy's
#: actions differ in their last float32 bits from one CPU to another, and the episodes'
#: distances and returns by about 1e-7 of their size (7.4e-8 at most, seen). A change to the
#: simulator's numerics can move them by as little (the Nomoto step in closed form instead of
#: RK4 moved them by 4.9e-7 at most and no outcome), so the stored results are refreshed with
#: every change to the simulator or the models; the outcomes are compared exactly.
CROSS_CPU_REL = 1e-6


def _same_results(old: object, new: object) -> bool:
    """``old`` and ``new`` equal, floats to :data:`CROSS_CPU_REL`, everything else exactly."""
    if isinstance(old, float) and isinstance(new, float):
        return math.isclose(old, new, rel_tol=CROSS_CPU_REL, abs_tol=1e-12)
    if isinstance(old, dict) and isinstance(new, dict):
        return old.keys() == new.keys() and all(_same_results(old[k], new[k]) for k in old)
    if isinstance(old, list) and isinstance(new, list):
        return len(old) == len(new) and all(_same_results(a, b) for a, b in zip(old, new, strict=True))
    return type(old) is type(new) and old == new


def test_cross_cpu_comparison_tolerates_rounding_only() -> None:
    row = {"hits": [True, False], "values": [11.545267207042897, 0.0], "n": 2}
    moved = {"hits": [True, False], "values": [11.545268063101815, 0.0], "n": 2}
    assert _same_results(row, moved)
    assert not _same_results(row, {**moved, "values": [11.5454, 0.0]})
    assert not _same_results(row, {**moved, "hits": [False, False]})
    assert not _same_results(row, {**moved, "n": 3})
    assert not _same_results(row, {**moved, "values": [11.545267207042897]})
    assert not _same_results(row, {"hits": [True, False], "values": [11.545267207042897, 0.0]})


def test_the_stored_quick_results_of_the_committed_models_reproduce() -> None:
    """``baselines/results/quick.json`` (the CI gate's baseline) is what the committed models
    score now, episode for episode: every outcome exactly, every distance and return to
    float32 rounding (exactly on the CPU that stored it; see :data:`CROSS_CPU_REL`)."""
    from asv_gym import bench, policies, suites

    stored = json.loads((BASELINES / "results" / "quick.json").read_text())
    learned = [p for p in dict.fromkeys(r["policy"] for r in stored["results"]) if p.startswith("sb3:")]
    assert learned
    root = BASELINES.parent
    suite = suites.get_suite(stored["suite"])
    chosen = [policies.make_policy("sb3:" + str(root / p.removeprefix("sb3:"))) for p in learned]
    fresh = bench.to_json(suite, bench.run_suite(chosen, suite, progress=False))
    for old, new in zip(
        (r for r in stored["results"] if r["policy"] in learned), fresh["results"], strict=True
    ):
        assert (old["policy"], old["family"]) == (new["policy"].replace(str(root) + "/", ""), new["family"])
        assert _same_results(old["data"], new["data"]), (old["policy"], old["family"])


def test_self_play_starts_from_a_single_agent_model(tmp_path: Path) -> None:
    from asv_gym.bench.models import load_model

    init = MODELS / "ppo-dagger" / "seed_2"
    out = tmp_path / "selfplay"
    # One rollout of 2 worlds × their agent slots × 128 steps, all of it value-only warm-up.
    subprocess.run(
        [
            sys.executable,
            str(BASELINES / "train_selfplay.py"),
            "--init",
            str(init),
            "--worlds",
            "2",
            "--steps",
            "512",
            "--critic-warmup",
            "512",
            "--out",
            str(out),
        ],
        check=True,
    )
    before = load_model(str(init / "model.zip")).policy.state_dict()
    after = load_model(str(out / "model.zip")).policy.state_dict()
    for k in before:
        if k.startswith(("mlp_extractor.policy_net", "action_net")):
            assert np.array_equal(before[k].numpy(), after[k].numpy()), f"{k} moved during the warm-up"
    assert np.allclose(after["log_std"].numpy(), math.log(0.3))
    assert (
        json.loads((out / "normalization.json").read_text())["count"]
        > json.loads((init / "normalization.json").read_text())["count"]
    )


def test_three_self_play_seeds_are_committed() -> None:
    for seed in range(3):
        folder = MODELS / "selfplay" / f"seed_{seed}"
        assert (folder / "model.zip").is_file(), folder
        assert (folder / "normalization.json").is_file(), folder
