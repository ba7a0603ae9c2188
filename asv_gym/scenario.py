"""Scenarios as plain data: built-in names, TOML files and dicts all become a checked dict."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from asv_gym import _core

Scenario = dict[str, Any]

#: Largest scenario file read, bytes.
MAX_SCENARIO_BYTES = 16 << 20


def load_scenario(source: str | os.PathLike[str] | Mapping[str, Any]) -> Scenario:
    """Returns the full scenario dict (every default filled in) for ``source``.

    ``source`` is a built-in scenario name (see :func:`asv_gym.builtin_scenarios`), the path of a
    TOML scenario file, or a mapping with the scenario's fields. Unknown keys and bad values
    raise ``ValueError`` naming the field, wrong types ``TypeError``; a missing file raises
    ``FileNotFoundError``. Placements that need the river (a station past its end) are checked
    when a world or environment is built from the scenario.
    """
    if isinstance(source, Mapping):
        # Checks every field's type and the values that need no river, and fills in defaults;
        # the river is built (once) by whatever is made from the scenario.
        scenario: Scenario = _core.normalize_scenario(dict(source))
        return scenario
    if not isinstance(source, str | os.PathLike):
        raise TypeError(f"invalid scenario {source!r}: expected a built-in name, a TOML file path or a dict")
    text = os.fspath(source)
    if not text:
        raise ValueError("invalid scenario '': expected a built-in name, a TOML file path or a dict")
    if text in _core.builtin_scenarios():
        builtin: Scenario = _core.builtin_scenario(text)
        return builtin
    if not os.path.exists(text):
        known = ", ".join(_core.builtin_scenarios())
        raise FileNotFoundError(f"no scenario file {text!r} (built-in scenarios: {known})")
    with open(text, "rb") as f:
        raw = f.read(MAX_SCENARIO_BYTES + 1)
    if len(raw) > MAX_SCENARIO_BYTES:
        raise ValueError(f"invalid scenario file {text!r}: larger than {MAX_SCENARIO_BYTES} bytes")
    try:
        content = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"invalid scenario file {text!r}: not UTF-8 text ({e})") from None
    parsed: Scenario = _core.parse_scenario_toml(content)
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
