"""Scenarios as plain data: built-in names, TOML files and dicts all become a checked dict."""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping
from typing import Any

from asv_gym import _core

Scenario = dict[str, Any]


def load_scenario(source: str | os.PathLike[str] | Mapping[str, Any]) -> Scenario:
    """Returns the full scenario dict (every default filled in) for ``source``.

    ``source`` is a built-in scenario name (see :func:`asv_gym.builtin_scenarios`), the path of a
    TOML scenario file, or a mapping with the scenario's fields. Unknown keys, wrong types and
    bad values raise ``ValueError`` naming the field; a missing file raises ``FileNotFoundError``.
    """
    if isinstance(source, Mapping):
        # Building validates every field; the world's scenario has the defaults filled in.
        world = _core.World(dict(copy.deepcopy(source)))
        scenario: Scenario = world.scenario
        return scenario
    text = os.fspath(source)
    if text in _core.builtin_scenarios():
        builtin: Scenario = _core.builtin_scenario(text)
        return builtin
    if not os.path.exists(text):
        known = ", ".join(_core.builtin_scenarios())
        raise FileNotFoundError(f"no scenario file {text!r} (built-in scenarios: {known})")
    with open(text, encoding="utf-8") as f:
        parsed: Scenario = _core.parse_scenario_toml(f.read())
    return parsed


def make_world(source: str | os.PathLike[str] | Mapping[str, Any], **overrides: Any) -> _core.World:
    """Builds a :class:`asv_gym.World` from ``source`` (as for :func:`load_scenario`).

    Keyword arguments replace top-level sections or nested fields with ``section__field`` names,
    e.g. ``make_world("paper-head-on", sim__record=True)``.
    """
    scenario = load_scenario(source)
    for key, value in overrides.items():
        section, _, field = key.partition("__")
        if field:
            if not isinstance(scenario.get(section), dict):
                raise ValueError(f"invalid override `{key}`: scenario has no section {section!r}")
            scenario[section][field] = value
        else:
            scenario[section] = value
    return _core.World(scenario)
