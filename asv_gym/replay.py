"""Replays: rerun one benchmark episode, deterministically, and watch it.

An episode is identified by what reruns it — the suite and its version, the family, the policy
and the episode's seed, with the run's settings (``run`` in ``results.json``) — not by a stored
trajectory. :func:`watch` steps the episode's whole family again exactly as the benchmark did
(:func:`asv_gym.bench.run.family_steps`: the policy sees the same batches, so even a learned
policy acts bit for bit as it did), drawing only the watched episodes' frames; :func:`write_video`
writes them as a GIF (Pillow) or an MP4 (imageio-ffmpeg, the ``video`` extra).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asv_gym.bench.metrics import moment
from asv_gym.bench.run import family_env, family_steps
from asv_gym.env import TASK_DEFAULTS
from asv_gym.policies import Policy
from asv_gym.suites import Family, Suite

__all__ = ["AFTER_S", "BEFORE_S", "Watched", "moment", "watch", "write_still", "write_video"]

#: Seconds of an episode a replay shows before its moment and after it, by default.
BEFORE_S = 90.0
AFTER_S = 30.0


@dataclass
class Watched:
    """One rerun episode: its metrics, the steps drawn and their frames, and the still."""

    seed: int
    metrics: dict[str, Any] = field(default_factory=dict)
    steps: list[int] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    #: The frame of the episode's moment (see :func:`asv_gym.bench.metrics.moment`).
    still: np.ndarray | None = None


def watch(
    policy: Policy,
    suite: Suite,
    family: Family,
    seeds: Sequence[int],
    *,
    episodes: int | None = None,
    max_steps: int = TASK_DEFAULTS["max_steps"],
    windows: dict[int, tuple[float, float] | None] | None = None,
    stills: dict[int, float] | None = None,
    render_size: tuple[int, int] = (640, 480),
    render_view_m: float = 200.0,
) -> dict[int, Watched]:
    """Reruns ``family`` of ``suite`` under ``policy`` as the benchmark ran it (``episodes`` and
    ``max_steps`` as there) and watches the episodes seeded ``seeds``: the frames of each step
    inside its window (``windows[seed]``: from, to in s; ``None`` or absent: no frames) and its
    still, the frame of the first step at or after ``stills[seed]`` s, or of its last (absent:
    none). Raises
    ``ValueError`` for a seed that is not one of the family's episodes."""
    all_seeds = suite.seeds(family, episodes)
    if not all_seeds:
        raise ValueError(f"invalid `episodes` = {episodes!r}: {suite.id}/{family.name} would run none")
    index = {s: i for i, s in enumerate(all_seeds)}
    for s in seeds:
        if s not in index:
            raise ValueError(
                f"invalid `seed` = {s}: not an episode of {suite.id}/{family.name} with "
                f"{len(all_seeds)} episodes (its seeds run from {all_seeds[0]} to {all_seeds[-1]})"
            )
    windows, stills = windows or {}, stills or {}
    venv = family_env(
        suite, family, all_seeds, max_steps, render_size=render_size, render_view_m=render_view_m
    )
    dt = 1.0 / float(venv.metadata["render_fps"])
    out = {s: Watched(s) for s in seeds}
    live = {index[s]: out[s] for s in seeds}

    def look(i: int, w: Watched, step: int, last: bool) -> None:
        t = step * dt
        window = windows.get(w.seed)
        # A step is shown when its control period, up to its time t, reaches into the window.
        if window is not None and window[0] - 1e-6 <= t and t - dt < window[1] - 1e-6:
            w.steps.append(step)
            w.frames.append(venv.frame(i))
        at = stills.get(w.seed)
        # The still: the first step at or after the moment (a collision ends its step's period).
        if at is not None and w.still is None and (t >= at - 1e-6 or last):
            w.still = venv.frame(i)

    # Step 0 is the family just reset; each later one, the state after that control step.
    for step, ended in enumerate(family_steps(policy, venv, all_seeds, family)):
        finished = set(int(i) for i in ended)
        for i, w in list(live.items()):
            look(i, w, step, i in finished)
            if i in finished:
                w.metrics = venv._final_metrics(i) or {}
                del live[i]
        if not live:
            break
    return out


def write_video(frames: Sequence[np.ndarray], path: str, fps: float) -> None:
    """Writes ``frames`` to ``path``: a GIF (``.gif``) or an MP4 (``.mp4``, needs the ``video``
    extra: imageio with imageio-ffmpeg)."""
    if not frames:
        raise ValueError("no frames to write: the episode has no step in the window asked for")
    ext = os.path.splitext(path)[1].lower()
    if ext == ".gif":
        from PIL import Image

        images = [Image.fromarray(f).quantize(colors=128, method=Image.Quantize.MEDIANCUT) for f in frames]
        images[0].save(
            path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0, optimize=True
        )
    elif ext == ".mp4":
        try:
            import imageio.v2 as imageio
        except ImportError as e:
            raise ValueError("writing an .mp4 needs the `video` extra: pip install 'asv-gym[video]'") from e
        with imageio.get_writer(path, fps=fps, codec="libx264", quality=7, macro_block_size=8) as writer:
            for f in frames:
                writer.append_data(f)  # type: ignore[attr-defined]
    else:
        raise ValueError(f"invalid output {path!r}: expected a .gif or .mp4 file")


def write_still(frame: np.ndarray, path: str) -> None:
    """Writes one frame as a PNG."""
    from PIL import Image

    Image.fromarray(frame).save(path)
