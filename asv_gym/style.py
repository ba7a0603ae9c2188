"""The project's figure style, one source for every figure and page it draws: the scene colours
are the core's (``_core.palette()``, the frames' own), and the policies take the Okabe–Ito
colour-blind-safe colours in the order they are listed (M. Okabe and K. Ito, *Color Universal
Design (CUD): how to make figures and presentations that are friendly to colorblind people*,
J*Fly, 2008)."""

from __future__ import annotations

from asv_gym import _core

#: Each scene colour by name, as ``#rrggbb``.
PALETTE: dict[str, str] = {s["name"]: "#{:02x}{:02x}{:02x}".format(*s["rgb"]) for s in _core.palette()}
#: What each scene colour marks.
MARKS: dict[str, str] = {s["name"]: s["marks"] for s in _core.palette()}

#: Colours for policies, in order (cycled beyond eight).
POLICY_COLOURS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#000000", "#F0E442")


def policy_colour(k: int) -> str:
    """The colour of the ``k``-th policy of a figure."""
    return POLICY_COLOURS[k % len(POLICY_COLOURS)]
