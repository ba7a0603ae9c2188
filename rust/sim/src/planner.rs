//! The source paper's planners: balance control, the static repulsion of eq. 1 (Khatib-style),
//! Ge & Cui's velocity-aware repulsion (eqs. 4–6), the combined heading law (eq. 9) and the
//! COLREGs-compliant law (eq. 10), with the corrections of docs/design.md §2.
//!
//! All planners are stateless functions of the present state, so an expert policy built on them
//! gives the same action whether it runs in one world or a batch.
//!
//! [`plan`] also dispatches to the two planners that are not potential fields: the
//! COLREGs-constrained velocity obstacles of [`crate::vo`] and the scenario-based MPC of
//! [`crate::sbmpc`].
//!
//! The heading law, every control step:
//! 1. balance control, a PD law on the bank distances:
//!    `Δψ_bal = K_ott (D_L − D_R + 2 o) + K_dott d(D_L − D_R)/dt`, with `o` the lane offset
//!    (positive to port), so `D_L > D_R` turns left, back towards the lane;
//! 2. the balance heading `ψ_b = ψ + Δψ_bal` and the resultant force
//!    `F = K_a (cos ψ_b, sin ψ_b) + Σ F_rep` (eq. 3 with balance control as the attraction);
//! 3. the offset `α = angle(F) − ψ_b` in (−π, π] is the paper's `angle(F_rep)` (eq. 9);
//! 4. the heading change is `Δψ_bal + α` (Khatib, Ge & Cui) or `Δψ_bal − |α|` (COLREGs, eq. 10:
//!    every evasion to starboard), never wrapped, then saturated to `max_turn` per step;
//!    `colreg-apf-r2` takes `Δψ_bal + |α|` instead where the obstacle pushing hardest is a static
//!    one whose starboard passage is blocked (COLREGs Rule 2(b): depart from the rules when
//!    following them would cause the danger; [`ObstacleView::starboard_blocked`]), and turns hardest
//!    to port if the collision with it is unavoidable;
//! 5. the commanded heading is `ψ + Δ`.
//!
//! Ties: an obstacle exactly dead ahead with `|F_rep| > K_a` makes `F` point astern and `α = ±π`
//! with its sign left to round-off; here a resultant within 1e-9 rad of astern always resolves to
//! starboard (`α = −π`), the seamanlike choice of Rule 14. When Ge & Cui's stopping distance
//! exceeds the gap (`ρ_s ≤ ρ_m`, collision unavoidable by braking), the planner commands the
//! hardest starboard turn, `Δ = −max_turn`.
//!
//! Sources: Mei Jian Hong and Mohd Rizal Arshad, "A modified artificial potential field method
//! for riverine obstacles avoidance", Jurnal Teknologi (Sciences & Engineering), about 2016 (the
//! source paper: balance control and eqs. 1, 9, 10); O. Khatib, "Real-time obstacle avoidance for
//! manipulators and mobile robots", The International Journal of Robotics Research 5(1): 90–98,
//! 1986 (the static field eq. 1 varies); S. S. Ge and Y. J. Cui, "Dynamic motion planning for
//! mobile robots using potential field method", Autonomous Robots 13(3): 207–222, 2002 (eqs.
//! 4–6). docs/design.md lists them with the attribution's caveats.

use crate::error::{Result, within};
use crate::geom::{Vec2, cross, deg, unit};
use serde::{Deserialize, Serialize};

/// Which heading law a planner applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Balance control only: keep the lane, ignore obstacles.
    Balance,
    /// Balance control plus the static repulsion of the paper's eq. 1.
    KhatibApf,
    /// Balance control plus Ge & Cui's dynamic repulsion (eq. 9).
    GecuiApf,
    /// Ge & Cui's repulsion with the offset forced to starboard (eq. 10).
    ColregApf,
    /// Eq. 10 with the Rule 2(b) exception: to port where the starboard passage is blocked.
    ColregApfR2,
    /// COLREGs-constrained velocity obstacles ([`crate::vo`]).
    Vo,
    /// Scenario-based model predictive control ([`crate::sbmpc`]).
    Sbmpc,
}

impl Method {
    /// All methods, in a fixed order.
    pub const ALL: [Method; 7] = [
        Method::Balance,
        Method::KhatibApf,
        Method::GecuiApf,
        Method::ColregApf,
        Method::ColregApfR2,
        Method::Vo,
        Method::Sbmpc,
    ];

    /// The name used in scenario files and on the Python side.
    pub fn name(self) -> &'static str {
        match self {
            Method::Balance => "balance",
            Method::KhatibApf => "khatib-apf",
            Method::GecuiApf => "gecui-apf",
            Method::ColregApf => "colreg-apf",
            Method::ColregApfR2 => "colreg-apf-r2",
            Method::Vo => "vo",
            Method::Sbmpc => "sbmpc",
        }
    }

    /// Parses a name (see [`Method::name`]).
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Planner parameters, in one place. The paper gives no values; these reproduce its outcomes
/// (docs/design.md §2 and the `paper` command), and each of their one-step neighbours does too in the
/// independent spike.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApfParams {
    /// Balance gain `K_ott`, rad per metre of `D_L − D_R` (0.3°/m).
    pub k_ott: f64,
    /// Balance derivative gain `K_dott`, rad·s/m (4°·s/m).
    pub k_dott: f64,
    /// Magnitude `K_a` of the attractive unit vector along the balance heading.
    pub k_a: f64,
    /// Ge & Cui's repulsion gain `η`, m².
    pub eta: f64,
    /// Ge & Cui's largest deceleration `a_max`, m/s².
    pub a_max: f64,
    /// Ge & Cui's influence range `ρ_0` beyond the stopping distance, m.
    pub rho_0: f64,
    /// Eq. 1's gain `K_r`, m².
    pub k_r: f64,
    /// Eq. 1's influence range `d_m` (gap between hulls), m.
    pub d_m: f64,
    /// Eq. 1's minimum safety distance `d_0` (gap between hulls), m; also the near-miss distance.
    pub d_0: f64,
    /// Largest heading change per control step, rad (10°: the full yaw rate over a 1 s step).
    pub max_turn: f64,
}

impl Default for ApfParams {
    fn default() -> Self {
        ApfParams {
            k_ott: deg(0.3),
            k_dott: deg(4.0),
            k_a: 1.0,
            eta: 20.0,
            a_max: 0.3,
            rho_0: 20.0,
            k_r: 100.0,
            d_m: 30.0,
            d_0: 5.0,
            max_turn: deg(10.0),
        }
    }
}

impl ApfParams {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let f = |n: &'static str| crate::error::Field(prefix, n);
        within(f("k_ott"), self.k_ott, 0.0, 1e3)?;
        within(f("k_dott"), self.k_dott, 0.0, 1e3)?;
        within(f("k_a"), self.k_a, 1e-6, 1e6)?;
        within(f("eta"), self.eta, 0.0, 1e6)?;
        within(f("a_max"), self.a_max, 1e-3, 100.0)?;
        within(f("rho_0"), self.rho_0, 1e-3, 1e4)?;
        within(f("k_r"), self.k_r, 0.0, 1e6)?;
        within(f("d_0"), self.d_0, 0.0, 1e3)?;
        within(f("max_turn"), self.max_turn, 1e-6, 1e3)?;
        if !(self.d_m.is_finite() && self.d_m > self.d_0 && self.d_m <= 1e4) {
            return Err(crate::Error::invalid(
                f("d_m"),
                self.d_m,
                format!("must be finite, greater than d_0 ({}) and at most 10000", self.d_0),
            ));
        }
        Ok(())
    }
}

/// What the planner knows of one obstacle (static or moving).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleView {
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius: f64,
    /// A static obstacle that leaves too little water between it and the starboard bank, for
    /// the ASV's direction of travel, for its hull plus `d_0`: the starboard passage is blocked
    /// (read from the river frame by the world; false for ships, whose water changes).
    pub starboard_blocked: bool,
}

/// The planning vessel's own state as the planner sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnShip {
    pub position: Vec2,
    /// Velocity over ground, m/s.
    pub velocity: Vec2,
    /// Heading, rad.
    pub heading: f64,
    pub radius: f64,
    /// Bank distance on the port side, m.
    pub d_left: f64,
    /// Bank distance on the starboard side, m.
    pub d_right: f64,
    /// Rate of `d_left − d_right`, m/s.
    pub d_rate: f64,
    /// Lane offset, m, positive to port.
    pub lane_offset: f64,
    /// Heading of the channel in the vessel's direction of travel, rad.
    pub channel_heading: f64,
}

/// A repulsive force, or the verdict that a collision can no longer be avoided by braking.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Repulsion {
    Force(Vec2),
    Unavoidable,
}

/// The paper's eq. 1: `|F| = K_r (1/(d − d_0)² − 1/(d_m − d_0)²)` for a hull gap `d ≤ d_m`,
/// directed away from the obstacle; zero beyond `d_m`. Inside `d_0` the gap is clamped to
/// `d_0 + 0.1 m`, so the force is large but finite.
pub fn static_repulsion(p: &ApfParams, own: &OwnShip, ob: &ObstacleView) -> Vec2 {
    let rel = ob.position - own.position;
    let centre_dist = rel.length();
    let gap = centre_dist - own.radius - ob.radius;
    if gap > p.d_m || centre_dist == 0.0 {
        return Vec2::ZERO;
    }
    let n = rel / centre_dist;
    let d = (gap - p.d_0).max(0.1);
    let mag = p.k_r * (1.0 / (d * d) - 1.0 / (p.d_m - p.d_0).powi(2));
    -n * mag.max(0.0)
}

/// Whether Ge & Cui's field acts: closing (`v_RO > 0`) and `ρ_s − ρ_m < ρ_0`. Also used by the
/// COLREGs analysis to decide when an encounter begins.
pub fn in_dynamic_influence(p: &ApfParams, position: Vec2, velocity: Vec2, radius: f64, ob: &ObstacleView) -> bool {
    let rel = ob.position - position;
    let dist = rel.length();
    if dist == 0.0 {
        return true;
    }
    let v_ro = (velocity - ob.velocity).dot(rel / dist);
    let rho_s = dist - radius - ob.radius;
    v_ro > 0.0 && rho_s - v_ro * v_ro / (2.0 * p.a_max) < p.rho_0
}

/// Ge & Cui's repulsion (docs/design.md §2):
/// `v_RO = (v − v_o)·n`, `ρ_m = v_RO² / (2 a_max)`, and inside `0 < ρ_s − ρ_m < ρ_0` with
/// `v_RO > 0`: `F_rep1 = −η/(ρ_s − ρ_m)² (1 + v_RO/a_max) n`,
/// `F_rep2 = η v_RO v_RO⊥ / (ρ_s a_max (ρ_s − ρ_m)²) n_⊥`.
pub fn dynamic_repulsion(p: &ApfParams, own: &OwnShip, ob: &ObstacleView) -> Repulsion {
    let rel = ob.position - own.position;
    let dist = rel.length();
    let rho_s = dist - own.radius - ob.radius;
    if dist == 0.0 || rho_s <= 0.0 {
        return Repulsion::Unavoidable;
    }
    let n = rel / dist;
    let v_rel = own.velocity - ob.velocity;
    let v_ro = v_rel.dot(n);
    if v_ro <= 0.0 {
        return Repulsion::Force(Vec2::ZERO);
    }
    let rho_m = v_ro * v_ro / (2.0 * p.a_max);
    let margin = rho_s - rho_m;
    if margin <= 0.0 {
        return Repulsion::Unavoidable;
    }
    if margin >= p.rho_0 {
        return Repulsion::Force(Vec2::ZERO);
    }
    let side = v_rel - n * v_ro;
    let v_perp = side.length();
    let f1 = -n * (p.eta / (margin * margin) * (1.0 + v_ro / p.a_max));
    let f2 = if v_perp > 0.0 {
        (side / v_perp) * (p.eta * v_ro * v_perp / (rho_s * p.a_max * margin * margin))
    } else {
        Vec2::ZERO
    };
    Repulsion::Force(f1 + f2)
}

/// The outcome of one planning step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Decision {
    /// Commanded heading for the autopilot, rad.
    pub heading_command: f64,
    /// Heading change applied, rad (after saturation).
    pub turn: f64,
    /// Balance-control part `Δψ_bal`, rad.
    pub balance_turn: f64,
    /// Repulsion offset `α` (eq. 9), rad; after eq. 10's `−|α|` for the COLREGs law.
    pub offset: f64,
    /// Whether some obstacle made the collision unavoidable (hardest starboard turn).
    pub unavoidable: bool,
}

/// Balance-control heading change `Δψ_bal` (PD on `D_L − D_R`, about the lane).
pub fn balance_turn(p: &ApfParams, own: &OwnShip) -> f64 {
    p.k_ott * (own.d_left - own.d_right + 2.0 * own.lane_offset) + p.k_dott * own.d_rate
}

/// Offset `α = angle(F) − ψ_b` of the resultant `F = K_a û(ψ_b) + f_rep`, in (−π, π], with the
/// dead-astern tie resolved to starboard.
pub fn repulsion_offset(k_a: f64, psi_b: f64, f_rep: Vec2) -> f64 {
    if f_rep == Vec2::ZERO {
        return 0.0;
    }
    let ahead = unit(psi_b);
    let total = ahead * k_a + f_rep;
    let (c, d) = (cross(ahead, total), ahead.dot(total));
    if d < 0.0 && c.abs() <= 1e-9 * total.length() {
        return -std::f64::consts::PI;
    }
    c.atan2(d)
}

/// One planning step of `method` for `own` among `obstacles`.
pub fn plan(p: &ApfParams, method: Method, own: &OwnShip, obstacles: &[ObstacleView]) -> Decision {
    match method {
        Method::Vo => return crate::vo::plan_vo(p, own, own.channel_heading, obstacles),
        Method::Sbmpc => return crate::sbmpc::plan_sbmpc(p, own, own.channel_heading, obstacles),
        _ => {}
    }
    let bal = balance_turn(p, own);
    let psi_b = own.heading + bal;
    let mut force = Vec2::ZERO;
    let mut unavoidable = false;
    let mut port = false;
    match method {
        Method::Balance | Method::Vo | Method::Sbmpc => {}
        Method::KhatibApf => {
            for ob in obstacles {
                force += static_repulsion(p, own, ob);
            }
        }
        Method::GecuiApf | Method::ColregApf | Method::ColregApfR2 => {
            // The obstacle pushing hardest decides the side for the Rule 2(b) exception.
            let mut strongest = -1.0;
            for ob in obstacles {
                let (push, f) = match dynamic_repulsion(p, own, ob) {
                    Repulsion::Force(f) => (f.length(), f),
                    Repulsion::Unavoidable => {
                        unavoidable = true;
                        (f64::INFINITY, Vec2::ZERO)
                    }
                };
                force += f;
                if push > 0.0 && push > strongest {
                    strongest = push;
                    port = ob.starboard_blocked;
                }
            }
        }
    }
    let port = port && method == Method::ColregApfR2;
    let alpha = repulsion_offset(p.k_a, psi_b, force);
    let offset = match method {
        Method::ColregApf | Method::ColregApfR2 if port => alpha.abs(),
        Method::ColregApf | Method::ColregApfR2 => -alpha.abs(),
        _ => alpha,
    };
    let hardest = if port { p.max_turn } else { -p.max_turn };
    let raw = if unavoidable { hardest } else { bal + offset };
    let turn = raw.clamp(-p.max_turn, p.max_turn);
    Decision {
        heading_command: own.heading + turn,
        turn,
        balance_turn: bal,
        offset,
        unavoidable,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn own_at_origin(speed: f64) -> OwnShip {
        OwnShip {
            position: Vec2::ZERO,
            velocity: Vec2::new(speed, 0.0),
            heading: 0.0,
            radius: 2.0,
            d_left: 50.0,
            d_right: 50.0,
            d_rate: 0.0,
            lane_offset: 0.0,
            channel_heading: 0.0,
        }
    }

    fn obstacle(x: f64, y: f64) -> ObstacleView {
        ObstacleView {
            position: Vec2::new(x, y),
            velocity: Vec2::ZERO,
            radius: 5.0,
            starboard_blocked: false,
        }
    }

    #[test]
    fn no_force_outside_influence_range() {
        let p = ApfParams::default();
        let own = own_at_origin(2.5);
        // ρ_m = 2.5²/0.6 ≈ 10.4 m; influence ends at ρ_s = 30.4 m, i.e. centre distance 37.4 m.
        assert_eq!(
            dynamic_repulsion(&p, &own, &obstacle(38.0, 0.0)),
            Repulsion::Force(Vec2::ZERO)
        );
        assert_ne!(
            dynamic_repulsion(&p, &own, &obstacle(36.0, 0.0)),
            Repulsion::Force(Vec2::ZERO)
        );
        assert_eq!(static_repulsion(&p, &own, &obstacle(38.0, 0.0)), Vec2::ZERO);
        assert!(static_repulsion(&p, &own, &obstacle(30.0, 0.0)).x < 0.0);
    }

    #[test]
    fn no_force_when_moving_apart_or_still() {
        let p = ApfParams::default();
        let own = own_at_origin(2.5);
        assert_eq!(
            dynamic_repulsion(&p, &own, &obstacle(-20.0, 0.0)),
            Repulsion::Force(Vec2::ZERO)
        );
        let still = own_at_origin(0.0);
        assert_eq!(
            dynamic_repulsion(&p, &still, &obstacle(20.0, 0.0)),
            Repulsion::Force(Vec2::ZERO)
        );
    }

    #[test]
    fn repulsion_grows_as_distance_falls() {
        let p = ApfParams::default();
        let own = own_at_origin(2.5);
        let mut last = 0.0;
        for x in [36.0, 33.0, 30.0, 27.0, 24.0, 21.0] {
            let Repulsion::Force(f) = dynamic_repulsion(&p, &own, &obstacle(x, 3.0)) else {
                panic!()
            };
            assert!(f.length() > last, "{x}: {} <= {last}", f.length());
            last = f.length();
            let s = static_repulsion(&p, &own, &obstacle(x - 10.0, 3.0)).length();
            let s_far = static_repulsion(&p, &own, &obstacle(x - 9.0, 3.0)).length();
            assert!(s > s_far);
        }
    }

    #[test]
    fn unavoidable_gives_hardest_starboard_turn() {
        let p = ApfParams::default();
        let own = own_at_origin(2.5);
        assert_eq!(
            dynamic_repulsion(&p, &own, &obstacle(16.0, 0.0)),
            Repulsion::Unavoidable
        );
        let d = plan(&p, Method::GecuiApf, &own, &[obstacle(16.0, 0.0)]);
        assert!(d.unavoidable && d.turn == -p.max_turn);
    }

    #[test]
    fn colreg_never_turns_to_port_to_evade() {
        let p = ApfParams::default();
        let own = own_at_origin(2.5);
        for y in [-8.0, -3.0, -0.5, 0.0, 0.5, 3.0, 8.0] {
            for x in [20.0, 25.0, 30.0, 35.0] {
                let d = plan(&p, Method::ColregApf, &own, &[obstacle(x, y)]);
                assert!(d.offset <= 0.0, "({x},{y}) offset {}", d.offset);
                assert!(d.turn <= d.balance_turn.max(0.0) + 1e-15);
            }
        }
        // Ge & Cui does turn to port for an obstacle slightly to starboard.
        let g = plan(&p, Method::GecuiApf, &own, &[obstacle(25.0, -3.0)]);
        assert!(g.offset > 0.0);
    }

    #[test]
    fn rule_2b_side_follows_the_obstacle_pushing_hardest() {
        let p = ApfParams::default();
        let own = own_at_origin(2.5);
        let shoal = |x: f64| ObstacleView {
            starboard_blocked: true,
            ..obstacle(x, -2.0)
        };
        let ship = |x: f64| ObstacleView {
            velocity: Vec2::new(-1.5, 0.0),
            ..obstacle(x, 2.0)
        };
        // A blocked shoal alone: the rule turns to starboard, its Rule 2(b) exception to port.
        let rule = plan(&p, Method::ColregApf, &own, &[shoal(24.0)]);
        let r2 = plan(&p, Method::ColregApfR2, &own, &[shoal(24.0)]);
        assert!(rule.offset < 0.0 && r2.offset > 0.0, "{rule:?} {r2:?}");
        assert_eq!(r2.offset, -rule.offset);
        // A near shoal and a ship still far off: the shoal pushes hardest, so port.
        let d = plan(&p, Method::ColregApfR2, &own, &[ship(60.0), shoal(24.0)]);
        assert!(d.offset > 0.0, "{d:?}");
        // A far shoal and a ship closing fast: the ship pushes hardest and the passage to
        // starboard of it is open, so starboard, whatever the order of the views.
        for views in [[ship(28.0), shoal(36.0)], [shoal(36.0), ship(28.0)]] {
            let d = plan(&p, Method::ColregApfR2, &own, &views);
            assert!(d.offset < 0.0, "{d:?}");
        }
        // In extremis before a blocked shoal, the hardest turn is to port; before a ship, to
        // starboard.
        let d = plan(&p, Method::ColregApfR2, &own, &[shoal(16.0)]);
        assert!(d.unavoidable && d.turn == p.max_turn, "{d:?}");
        let d = plan(&p, Method::ColregApfR2, &own, &[ship(14.0)]);
        assert!(d.unavoidable && d.turn == -p.max_turn, "{d:?}");
    }

    #[test]
    fn dead_ahead_is_deterministic_and_to_starboard() {
        let p = ApfParams::default();
        let own = own_at_origin(2.5);
        // Ge & Cui's field is strong at a 15 m gap; eq. 1's only at 8 m (at 15 m it is weaker
        // than K_a and the dead-ahead offset is exactly zero).
        for (method, x) in [
            (Method::GecuiApf, 22.0),
            (Method::ColregApf, 22.0),
            (Method::KhatibApf, 15.0),
        ] {
            let a = plan(&p, method, &own, &[obstacle(x, 0.0)]);
            let b = plan(&p, method, &own, &[obstacle(x, 0.0)]);
            assert_eq!(a, b);
            assert!(a.turn < 0.0, "{method:?} {a:?}");
        }
        assert_eq!(plan(&p, Method::KhatibApf, &own, &[obstacle(22.0, 0.0)]).offset, 0.0);
        assert_eq!(repulsion_offset(1.0, 0.0, Vec2::new(-3.0, 0.0)), -std::f64::consts::PI);
        assert_eq!(repulsion_offset(1.0, 0.0, Vec2::new(-0.5, 0.0)), 0.0);
    }

    #[test]
    fn outputs_are_finite_for_degenerate_inputs() {
        let p = ApfParams::default();
        let mut own = own_at_origin(0.0);
        for ob in [
            obstacle(0.0, 0.0),
            obstacle(7.0, 0.0),
            obstacle(1e-12, 0.0),
            obstacle(1e9, 1e9),
        ] {
            for m in Method::ALL {
                let d = plan(&p, m, &own, &[ob]);
                assert!(d.heading_command.is_finite() && d.turn.is_finite(), "{m:?} {ob:?}");
            }
            own.velocity = Vec2::new(2.5, 0.0);
        }
    }

    #[test]
    fn balance_turns_towards_the_lane() {
        let p = ApfParams::default();
        let mut own = own_at_origin(2.5);
        own.d_left = 60.0;
        own.d_right = 40.0;
        assert!(balance_turn(&p, &own) > 0.0);
        own.lane_offset = -10.0;
        assert_eq!(balance_turn(&p, &own), 0.0);
    }
}
