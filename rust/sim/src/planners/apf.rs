//! The source paper's potential fields: the static repulsion of eq. 1 (Khatib-style), Ge & Cui's
//! velocity-aware repulsion (eqs. 4–6), the combined heading law (eq. 9) and the COLREGs law
//! (eq. 10), with the corrections of docs/design.md §2 (the heading law is in [`super`]'s docs).

use super::balance::balance_turn;
use super::types::{ApfParams, Decision, Method, ObstacleView, OwnShip};
use crate::geom::{Vec2, cross, unit};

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

/// One planning step of the potential-field `method` (balance control alone for any other) for
/// `own` among `obstacles`.
pub fn plan_apf(p: &ApfParams, method: Method, own: &OwnShip, obstacles: &[ObstacleView]) -> Decision {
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
            d_astern: f64::INFINITY,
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
        let d = plan_apf(&p, Method::GecuiApf, &own, &[obstacle(16.0, 0.0)]);
        assert!(d.unavoidable && d.turn == -p.max_turn);
    }

    #[test]
    fn colreg_never_turns_to_port_to_evade() {
        let p = ApfParams::default();
        let own = own_at_origin(2.5);
        for y in [-8.0, -3.0, -0.5, 0.0, 0.5, 3.0, 8.0] {
            for x in [20.0, 25.0, 30.0, 35.0] {
                let d = plan_apf(&p, Method::ColregApf, &own, &[obstacle(x, y)]);
                assert!(d.offset <= 0.0, "({x},{y}) offset {}", d.offset);
                assert!(d.turn <= d.balance_turn.max(0.0) + 1e-15);
            }
        }
        // Ge & Cui does turn to port for an obstacle slightly to starboard.
        let g = plan_apf(&p, Method::GecuiApf, &own, &[obstacle(25.0, -3.0)]);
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
        let rule = plan_apf(&p, Method::ColregApf, &own, &[shoal(24.0)]);
        let r2 = plan_apf(&p, Method::ColregApfR2, &own, &[shoal(24.0)]);
        assert!(rule.offset < 0.0 && r2.offset > 0.0, "{rule:?} {r2:?}");
        assert_eq!(r2.offset, -rule.offset);
        // A near shoal and a ship still far off: the shoal pushes hardest, so port.
        let d = plan_apf(&p, Method::ColregApfR2, &own, &[ship(60.0), shoal(24.0)]);
        assert!(d.offset > 0.0, "{d:?}");
        // A far shoal and a ship closing fast: the ship pushes hardest and the passage to
        // starboard of it is open, so starboard, whatever the order of the views.
        for views in [[ship(28.0), shoal(36.0)], [shoal(36.0), ship(28.0)]] {
            let d = plan_apf(&p, Method::ColregApfR2, &own, &views);
            assert!(d.offset < 0.0, "{d:?}");
        }
        // In extremis before a blocked shoal, the hardest turn is to port; before a ship, to
        // starboard.
        let d = plan_apf(&p, Method::ColregApfR2, &own, &[shoal(16.0)]);
        assert!(d.unavoidable && d.turn == p.max_turn, "{d:?}");
        let d = plan_apf(&p, Method::ColregApfR2, &own, &[ship(14.0)]);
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
            // Dead ahead, and a hair to either side: the tie never falls to round-off's sign.
            for y in [0.0, 1e-12, -1e-12] {
                let a = plan_apf(&p, method, &own, &[obstacle(x, y)]);
                assert!(a.turn < 0.0, "{method:?} y = {y}: {a:?}");
            }
        }
        assert_eq!(
            plan_apf(&p, Method::KhatibApf, &own, &[obstacle(22.0, 0.0)]).offset,
            0.0
        );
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
                let d = plan_apf(&p, m, &own, &[ob]);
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
