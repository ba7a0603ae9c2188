"""The environment's contract is declared once, in the core (``_core.schema()``): the task's
observation names, reward terms, metrics' keys and end reasons all match it, and the README's
tables are what ``python -m asv_gym.schema`` generates from it, so a slot or a term added to the
core alone fails here."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from asv_gym import RiverEnv, _core, schema
from asv_gym.env import EXPERTS, REWARD_DEFAULTS, REWARD_TERMS

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_documents_tables_are_generated_from_the_schema() -> None:
    for name, table in schema.tables().items():
        document = README.parent / schema.DOCUMENTS[name]
        assert schema.marked(name, table) in document.read_text(encoding="utf-8"), (
            f"{schema.DOCUMENTS[name]}'s {schema.MARKERS[name]} table differs from the core's schema: "
            "paste the output of `python -m asv_gym.schema`"
        )


def test_a_slot_or_term_added_to_the_schema_changes_the_tables() -> None:
    s = _core.schema()
    before = schema.observation_table(s), schema.reward_table(s)
    s["observation"]["own"].append({"name": "new_slot", "meaning": "m", "scale": "as is"})
    s["reward"].append({"name": "new_term", "default_weight": 1.0, "doc": "d"})
    after = schema.observation_table(s), schema.reward_table(s)
    assert "new_slot" in after[0] and "new_term" in after[1] and after != before


def test_the_task_and_the_python_layer_read_the_schema() -> None:
    for settings in ({}, {"rays": 0, "nearest": 2}, {"rays": 5, "nearest": 7}):
        s = _core.schema(settings)
        env = RiverEnv(**settings)
        assert env.observation_names() == s["observation"]["names"]
        assert env.observation_space.shape == (len(s["observation"]["names"]),)
        own = [slot["name"] for slot in s["observation"]["own"]]
        assert s["observation"]["names"][: len(own)] == own
    s = _core.schema()
    assert list(REWARD_TERMS) == [t["name"] for t in s["reward"]]
    assert REWARD_DEFAULTS == {t["name"]: t["default_weight"] for t in s["reward"]}
    assert list(EXPERTS) == s["planners"] and list(_core.END_REASONS) == s["end_reasons"]
    assert float(_core.OBS_BOUND) == s["observation"]["bound"]
    env = RiverEnv("paper-free")
    env.reset(seed=0)
    done, info = False, dict[str, Any]()
    while not done:
        _, _, term, trunc, info = env.step(np.zeros(1, dtype=np.float32))
        done = term or trunc
    assert set(info["episode_metrics"]) == set(s["episode_metrics"])
    assert info["episode_metrics"]["end_reason"] in s["end_reasons"]
    assert set(info["reward_terms"]) == set(REWARD_TERMS)


def test_the_env_docstring_is_written_from_the_schema() -> None:
    doc = RiverEnv.__doc__ or ""
    s = _core.schema()
    for section in (
        "Description",
        "Action Space",
        "Observation Space",
        "Rewards",
        "Starting State",
        "Episode End",
        "Arguments",
        "Vector Environment",
        "Version History",
    ):
        assert f"## {section}" in doc, section
    for table in (schema.observation_table(s), schema.reward_table(s)):
        assert all(line.strip() in doc for line in table.splitlines())
    assert all(f"``{r}``" in doc for r in s["end_reasons"])
    assert all(f"``{k}``" in doc for k in s["episode_metrics"])


def test_the_metrics_table_of_the_docs_names_every_key_the_core_writes() -> None:
    doc = (Path(__file__).resolve().parents[1] / "docs" / "environment.md").read_text(encoding="utf-8")
    section = doc.split("## Endings and episode metrics", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| `")]
    documented = {key for row in rows for key in re.findall(r"`([a-z_0-9]+)`", row.split("|")[1])}
    assert documented == set(_core.schema()["episode_metrics"])


def test_encounter_records_have_the_keys_the_schema_and_the_docs_give() -> None:
    from asv_gym import World

    keys = set(_core.schema()["encounter"])
    world = World("paper-head-on")
    world.run("colreg-apf")
    assert all(set(e) == keys for e in world.encounters())
    doc = (Path(__file__).resolve().parents[1] / "docs" / "environment.md").read_text(encoding="utf-8")
    row = next(line for line in doc.splitlines() if line.startswith("| `encounters` |"))
    tokens = set(re.findall(r"`([a-z_0-9]+)`", row.split("|", 2)[2]))
    values = {"static", "target", "true", "false", "null", "own", "shared", "other"}
    assert keys <= tokens and tokens - keys <= values, (keys - tokens, tokens - keys - values)
