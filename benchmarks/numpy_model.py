"""The simulator's model written as a competent NumPy user would: every environment in arrays.

One ASV steered by the COLREGs-APF planner (balance control on closest-point bank distances plus
Ge & Cui's repulsion with eq. 10's starboard offset, or without it for ``gecui-apf``), one static
obstacle and one target ship keeping its lane by balance control, in still water. Each control
period (1 s) holds the commanded headings over ten 0.1 s autopilot samples: PD autopilot,
first-order Nomoto yaw (K = 1, T = 1 s, 10°/s) in closed form, the kinematics from each
sample's two ends (as the core integrates them); the collision checks swept along the chord of each of
the core's two 0.5 s physics steps, as the core sweeps them; the bank probes and the grounding
check once per control period (the core makes its grounding check every physics step). The
nearest bank points are found as the core finds them: a window of segments about each vessel's
last nearest segment. The equations and parameters are those of ``rust/sim/src/planner.rs`` and
``rust/sim/src/vessel`` (the source paper: Mei Jian Hong and Mohd Rizal Arshad, "A modified
artificial potential field method for riverine obstacles avoidance", Jurnal Teknologi, about
2016; S. S. Ge and Y. J. Cui, "Dynamic motion planning for mobile robots using potential field
method", Autonomous Robots 13(3), 2002).

It does less than the core's env-step: no current, no COLREGs bookkeeping, no observation or
reward, so a ratio against it understates the core. ``python -m benchmarks.numpy_model`` checks
it against the core on the paper scenarios (the side each obstacle is passed on).
"""

from __future__ import annotations

import numpy as np

from asv_gym import _core

DT, SUBSTEPS = 0.1, 10
#: Autopilot samples per physics step of the core (0.5 s): the collision checks' interval.
CHECK_EVERY = 5
KP, KD, R_MAX = 3.0, 1.5, np.radians(10.0)
K_OTT, K_DOTT, K_A = np.radians(0.3), np.radians(4.0), 1.0
ETA, A_MAX, RHO_0, MAX_TURN = 20.0, 0.3, 20.0, np.radians(10.0)
WINDOW = 4
# e^(−dt/T) − 1 of the Nomoto yaw (T = 1 s), the same every step.
DECAY = float(np.expm1(-DT))


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (−π, π]."""
    wrapped: np.ndarray = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    return wrapped


class Bank:
    """One polyline and, per environment, the segment nearest each vessel last time."""

    def __init__(self, points: np.ndarray, p: np.ndarray) -> None:
        self.a, self.ab = points[:-1], points[1:] - points[:-1]
        self.len2 = (self.ab**2).sum(1)
        self.offsets = np.arange(-WINDOW, WINDOW + 1)
        # A global search once, then local windows.
        t = np.clip(((p[:, None] - self.a) * self.ab).sum(2) / self.len2, 0.0, 1.0)
        q = self.a + self.ab * t[..., None]
        self.idx = np.argmin(((p[:, None] - q) ** 2).sum(2), axis=1)

    def nearest(self, p: np.ndarray) -> np.ndarray:
        """The nearest point of the bank to each row of ``p`` (updating the windows)."""
        seg = np.clip(self.idx[:, None] + self.offsets, 0, len(self.a) - 1)
        a, ab = self.a[seg], self.ab[seg]
        t = np.clip(((p[:, None] - a) * ab).sum(2) / self.len2[seg], 0.0, 1.0)
        q = a + ab * t[..., None]
        k = np.argmin(((p[:, None] - q) ** 2).sum(2), axis=1)
        rows = np.arange(len(p))
        self.idx = seg[rows, k]
        nearest: np.ndarray = q[rows, k]
        return nearest


class Vessels:
    """N vessels: positions, headings and yaw rates as separate arrays, speeds, lanes, and the
    nearest bank points, probed once per control period."""

    def __init__(
        self,
        river: _core.River,
        xy: np.ndarray,
        psi: np.ndarray,
        speed: np.ndarray,
        lane: np.ndarray,
        downstream: np.ndarray,
    ) -> None:
        self.x, self.y = xy[:, 0].copy(), xy[:, 1].copy()
        self.psi, self.r = psi.astype(np.float64), np.zeros(len(xy))
        self.cos, self.sin = np.cos(self.psi), np.sin(self.psi)
        self.speed, self.lane, self.downstream = speed, lane, downstream
        self.radius = 2.0
        self.left, self.right = Bank(river.left_bank, xy), Bank(river.right_bank, xy)
        self.probe_banks()
        self.command = self.psi.copy()

    @property
    def xy(self) -> np.ndarray:
        return np.column_stack([self.x, self.y])

    def velocity(self) -> np.ndarray:
        return np.column_stack([self.speed * self.cos, self.speed * self.sin])

    def probe_banks(self) -> None:
        xy = self.xy
        self.ql, self.qr = self.left.nearest(xy), self.right.nearest(xy)

    def balance(self) -> np.ndarray:
        """Balance control's heading change about each vessel's lane (its own port positive)."""
        p, v = self.xy, self.velocity()
        dl, dr = np.linalg.norm(p - self.ql, axis=1), np.linalg.norm(p - self.qr, axis=1)
        ul, ur = (p - self.ql) / dl[:, None], (p - self.qr) / dr[:, None]
        rate = (v * (ul - ur)).sum(1)
        left = np.where(self.downstream, dl, dr)
        right = np.where(self.downstream, dr, dl)
        rate = np.where(self.downstream, rate, -rate)
        turn: np.ndarray = K_OTT * (left - right + 2.0 * self.lane) + K_DOTT * rate
        return turn

    def physics_step(self) -> None:
        """One physics step as the core takes a Nomoto vessel's, the autopilot's demand held over
        it: the yaw in closed form, the position from the headings and yaw rates at the step's
        two ends (the trapezoidal rule with its end correction, as the core takes it)."""
        psi, r, h = self.psi, self.r, DT
        delta = np.clip(KP * wrap(self.command - psi) - KD * r, -R_MAX, R_MAX)
        # K = 1, T = 1 s: r(t) = δ + (r₀ − δ) e^(−t), ψ(t) = ψ₀ + δ t + (r₀ − δ)(1 − e^(−t)).
        d = r - delta
        psi_end = psi + (h * delta - d * DECAY)
        r_end = delta + d * (1.0 + DECAY)
        cos_end, sin_end = np.cos(psi_end), np.sin(psi_end)
        w = h * h / 12.0
        self.x = self.x + self.speed * (0.5 * h * (self.cos + cos_end) + w * (r_end * sin_end - r * self.sin))
        self.y = self.y + self.speed * (0.5 * h * (self.sin + sin_end) - w * (r_end * cos_end - r * self.cos))
        self.psi, self.r = psi_end, r_end
        self.cos, self.sin = cos_end, sin_end

    def aground(self) -> np.ndarray:
        p = self.xy
        d = np.minimum(np.linalg.norm(p - self.ql, axis=1), np.linalg.norm(p - self.qr, axis=1))
        touching: np.ndarray = d <= self.radius
        return touching


def repulsion(
    own: Vessels, ob_xy: np.ndarray, ob_v: np.ndarray, ob_r: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Ge & Cui's repulsion on each ASV from one obstacle, and whether a collision is unavoidable."""
    rel = ob_xy - own.xy
    dist = np.linalg.norm(rel, axis=1)
    rho_s = dist - own.radius - ob_r
    n = rel / np.maximum(dist, 1e-12)[:, None]
    v_rel = own.velocity() - ob_v
    v_ro = (v_rel * n).sum(1)
    rho_m = v_ro**2 / (2.0 * A_MAX)
    margin = rho_s - rho_m
    unavoidable = (rho_s <= 0.0) | ((v_ro > 0.0) & (margin <= 0.0))
    acts = (v_ro > 0.0) & (margin > 0.0) & (margin < RHO_0)
    m2 = np.where(acts, margin, 1.0) ** 2
    side = v_rel - n * v_ro[:, None]
    v_perp = np.linalg.norm(side, axis=1)
    f1 = -n * (ETA / m2 * (1.0 + v_ro / A_MAX))[:, None]
    f2_size = ETA * v_ro * v_perp / (np.maximum(rho_s, 1e-12) * A_MAX * m2)
    f2 = side / np.maximum(v_perp, 1e-12)[:, None] * f2_size[:, None]
    force = np.where(acts[:, None], f1 + f2, 0.0)
    return force, unavoidable


class NumpyBatch:
    """N environments: the ASV, one static obstacle and one target ship each."""

    def __init__(
        self, asv: Vessels, target: Vessels, obstacle: np.ndarray, method: str = "colreg-apf"
    ) -> None:
        self.asv, self.target, self.obstacle = asv, target, obstacle  # obstacle rows: x, y, radius
        self.colregs = method == "colreg-apf"
        self.done = np.zeros(len(obstacle), np.bool_)

    def plan(self) -> None:
        a = self.asv
        bal = a.balance()
        psi_b = a.psi + bal
        f_s, u_s = repulsion(a, self.obstacle[:, :2], np.zeros_like(a.xy), self.obstacle[:, 2])
        t_radius = np.full(len(a.xy), self.target.radius)
        f_t, u_t = repulsion(a, self.target.xy, self.target.velocity(), t_radius)
        force = f_s + f_t
        ahead = np.column_stack([np.cos(psi_b), np.sin(psi_b)])
        total = K_A * ahead + force
        c = ahead[:, 0] * total[:, 1] - ahead[:, 1] * total[:, 0]
        d = (ahead * total).sum(1)
        astern = (d < 0.0) & (np.abs(c) <= 1e-9 * np.linalg.norm(total, axis=1))
        alpha = np.where(astern, -np.pi, np.arctan2(c, d))
        alpha = np.where((force == 0.0).all(1), 0.0, alpha)
        offset = -np.abs(alpha) if self.colregs else alpha
        raw = np.where(u_s | u_t, -MAX_TURN, bal + offset)
        a.command = a.psi + np.clip(raw, -MAX_TURN, MAX_TURN)
        t = self.target
        t.command = t.psi + np.clip(t.balance(), -MAX_TURN, MAX_TURN)

    def step(self) -> None:
        """One control period for every environment: the plan, ten autopilot samples with the
        collision checks swept every five, then the bank probes with the grounding check."""
        self.plan()
        a, t = self.asv, self.target
        o_xy, reach = self.obstacle[:, :2], self.obstacle[:, 2] + a.radius
        rel_s, rel_t = o_xy - a.xy, t.xy - a.xy
        for k in range(SUBSTEPS):
            a.physics_step()
            t.physics_step()
            if (k + 1) % CHECK_EVERY == 0:
                now_s, now_t = o_xy - a.xy, t.xy - a.xy
                hit_s = swept_distance(rel_s, now_s) <= reach
                hit_t = swept_distance(rel_t, now_t) <= a.radius + t.radius
                self.done |= hit_s | hit_t
                rel_s, rel_t = now_s, now_t
        a.probe_banks()
        t.probe_banks()
        self.done |= a.aground() | t.aground()


def swept_distance(r0: np.ndarray, r1: np.ndarray) -> np.ndarray:
    """The smallest distance from the origin to each straight segment from a row of ``r0`` to
    the same row of ``r1`` (the core's ``swept_distance``)."""
    d = r1 - r0
    dd = (d**2).sum(1)
    tau = np.clip(-(r0 * d).sum(1) / np.where(dd > 0.0, dd, 1.0), 0.0, 1.0)
    near: np.ndarray = np.linalg.norm(r0 + d * tau[:, None], axis=1)
    return near


def tangent_heading(river: _core.River, p: np.ndarray) -> np.ndarray:
    """Heading of the centreline segment nearest each row of ``p``."""
    c = river.centreline
    a, ab = c[:-1], c[1:] - c[:-1]
    t = np.clip(((p[:, None] - a) * ab).sum(2) / (ab**2).sum(1), 0.0, 1.0)
    k = np.argmin(((p[:, None] - (a + ab * t[..., None])) ** 2).sum(2), axis=1)
    heading: np.ndarray = np.arctan2(ab[k, 1], ab[k, 0])
    return heading


def paper_batch(scenario: str, method: str) -> NumpyBatch:
    """One environment of a paper scenario (the core's ``paper-overtaking`` or ``paper-head-on``)."""
    spec = _core.builtin_scenario(scenario)
    river = _core.River.kerian()
    asv_spec, (t_spec,), (o_spec,) = spec["asv"], spec["targets"], spec["obstacles"]
    one = lambda v: np.array([float(v)])  # noqa: E731
    asv = Vessels(
        river,
        np.array([asv_spec["position"]]),
        one(np.radians(asv_spec["heading_deg"])),
        one(asv_spec["speed"]),
        one(asv_spec["lane_offset"]),
        np.array([True]),
    )
    t_xy = np.array([t_spec["position"]])
    downstream = t_spec["direction"] == "downstream"
    psi = tangent_heading(river, t_xy) + (0.0 if downstream else np.pi)
    speed, lane = one(t_spec["speed"]), one(t_spec["lane_offset"])
    target = Vessels(river, t_xy, psi, speed, lane, np.array([downstream]))
    obstacle = np.array([[*o_spec["position"], o_spec["radius"]]])
    return NumpyBatch(asv, target, obstacle, method)


def passing_sides(batch: NumpyBatch, max_steps: int) -> tuple[tuple[str, str], list[float]]:
    """Runs one environment until it ends or passes ``max_steps``; the side the ASV evaded the
    static obstacle and the target ship to, judged at each one's closest approach, and the gaps
    between the hulls there."""
    best = [np.inf, np.inf]
    sides = ["", ""]
    for _ in range(max_steps):
        if batch.done[0]:
            break
        batch.plan()
        for _ in range(SUBSTEPS):
            batch.asv.physics_step()
            batch.target.physics_step()
            p, psi = batch.asv.xy[0], batch.asv.psi[0]
            ahead = np.array([np.cos(psi), np.sin(psi)])
            things = ((batch.obstacle[0, :2], batch.obstacle[0, 2]), (batch.target.xy[0], 2.0))
            for k, (q, r) in enumerate(things):
                rel = q - p
                gap = np.linalg.norm(rel) - r - batch.asv.radius
                if gap < best[k]:
                    best[k] = gap
                    sides[k] = "starboard" if ahead[0] * rel[1] - ahead[1] * rel[0] > 0.0 else "port"
            if best[0] <= 0.0 or best[1] <= 0.0:
                batch.done[0] = True
                break
        batch.asv.probe_banks()
        batch.target.probe_banks()
    return (sides[0], sides[1]), best


def main() -> None:
    """Checks the NumPy model against the core on the paper scenarios."""
    failures = 0
    for scenario in ("paper-overtaking", "paper-head-on"):
        for method in ("gecui-apf", "colreg-apf"):
            world = _core.World(_core.builtin_scenario(scenario))
            world.run(method)
            core = tuple(e["evaded_to"] for e in world.encounters())
            core_gaps = [e["min_distance_m"] for e in world.encounters()]
            mine, gaps = passing_sides(paper_batch(scenario, method), int(world.time) + 1)
            ok = mine == core
            failures += not ok
            print(
                f"{scenario:17s} {method:11s} core {core} {core_gaps[0]:.2f} m, {core_gaps[1]:.2f} m; "
                f"numpy {mine} {gaps[0]:.2f} m, {gaps[1]:.2f} m: {'same sides' if ok else 'DIFFERENT'}"
            )
    raise SystemExit(1 if failures else 0)


if __name__ == "__main__":
    main()
