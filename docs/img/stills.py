"""Draws the stills of docs/environment.md: one episode of four of ``standard``'s families under
the COLREGs-APF expert, each at its moment (:func:`asv_gym.replay.moment`), with nine rays on.

    python docs/img/stills.py        # writes docs/img/still-<family>.png
"""

from __future__ import annotations

from pathlib import Path

from asv_gym import policies, replay, suites

FAMILIES = ("head-on", "crossing+yielding", "overtaken+yielding", "tight")


def main() -> None:
    suite = suites.get_suite("standard")
    here = Path(__file__).resolve().parent
    for name in FAMILIES:
        family = next(f for f in suite.families if f.name == name)
        seed = suite.seeds(family)[0]
        # Every family of the suite observes with nine rays; the first pass finds the moment.
        first = replay.watch(policies.make_policy("colreg-apf"), suite, family, [seed])[seed]
        at = replay.moment(first.metrics)
        seen = replay.watch(
            policies.make_policy("colreg-apf"),
            suite,
            family,
            [seed],
            stills={seed: at},
            render_size=(640, 480),
        )[seed]
        assert seen.still is not None
        replay.write_still(seen.still, str(here / f"still-{name}.png"))
        print(f"{name}: seed {seed}, moment {at:.0f} s, {seen.metrics['end_reason']}")


if __name__ == "__main__":
    main()
