//! What the planners and the COLREGs records see of the world: obstacle views, own-ship
//! states, the experts' decisions and the vessels as seen.

use super::World;
use crate::colreg::Seen;
use crate::geom::{Vec2, unit};
use crate::planners::{Decision, Method, ObstacleView, OwnShip, plan};
use crate::sensors::{measure_banks, measure_banks_across};
use crate::traffic::TargetShip;
use crate::vessel::Vessel;
use std::f64::consts::FRAC_PI_2;

impl World {
    /// Everything the ASV may collide with, as the planners see it: obstacles, then the target
    /// ships still on the reach.
    pub fn obstacle_views(&self) -> Vec<ObstacleView> {
        let mut v = Vec::with_capacity(self.obstacles.len() + self.targets.len());
        self.obstacle_views_into(&mut v);
        v
    }

    /// [`World::obstacle_views`] into a reused buffer.
    pub(crate) fn obstacle_views_into(&self, v: &mut Vec<ObstacleView>) {
        self.obstacle_views_of_into(0, v);
    }

    /// Everything agent `own` may collide with, as the planners see it, into a reused buffer:
    /// obstacles (with its own blocked starboard passages), then the other vessels still on
    /// the reach, the ASV first.
    pub(crate) fn obstacle_views_of_into(&self, own: usize, v: &mut Vec<ObstacleView>) {
        v.clear();
        v.extend(self.static_views(own, true));
        if own != 0 && !self.asv_gone {
            v.push(self.asv_seen().view());
        }
        v.extend(
            self.present_targets()
                .filter(|(i, _)| i + 1 != own)
                .map(|(i, t)| self.target_view(i, t)),
        );
    }

    /// The static obstacles as the planners see them, with agent `own`'s blocked starboard
    /// passages when `passages` (an agent plans) and without (a scripted target ship plans).
    pub(super) fn static_views(&self, own: usize, passages: bool) -> impl Iterator<Item = ObstacleView> + '_ {
        self.obstacles
            .iter()
            .zip(self.records_of(own))
            .map(move |(o, r)| ObstacleView {
                position: o.position,
                velocity: Vec2::ZERO,
                radius: o.radius,
                starboard_blocked: passages && r.starboard_blocked,
            })
    }

    pub(super) fn target_view(&self, i: usize, t: &TargetShip) -> ObstacleView {
        ObstacleView {
            position: t.vessel.state.position(),
            velocity: self.target_velocity(i),
            radius: t.vessel.radius,
            starboard_blocked: false,
        }
    }

    /// Vessel `k` (0 the ASV, `i + 1` target `i`) as a planner sees itself.
    pub(super) fn own_ship(&self, k: usize, vessel: &Vessel, velocity: Vec2, downstream: bool, lane: f64) -> OwnShip {
        let m = measure_banks(
            &self.river,
            &self.probes[k],
            vessel.state.psi,
            velocity,
            downstream,
            self.sim.bank_sensor,
        );
        OwnShip {
            position: vessel.state.position(),
            velocity,
            heading: vessel.state.psi,
            radius: vessel.radius,
            d_left: m.left,
            d_right: m.right,
            d_rate: m.rate,
            lane_offset: lane,
            channel_heading: self.probes[k].frame.tangent_heading + if downstream { 0.0 } else { std::f64::consts::PI },
            d_astern: f64::INFINITY,
        }
    }

    /// The ASV as the planners see it.
    pub fn asv_own_ship(&self) -> OwnShip {
        self.own_ship_of(0)
    }

    /// Agent `k` (0 the ASV, `i + 1` target ship `i`) as the planners see it, on its lane; a
    /// ferry, on its crossing as on a channel as wide as the crossing is long (the route its
    /// centreline, its offset from it measured as the banks' balance) with the bank it left
    /// astern, so that every planner steers it across and none back aground.
    pub fn own_ship_of(&self, k: usize) -> OwnShip {
        let (vessel, velocity) = (self.vessel(k), self.velocity(k));
        let Some(route) = self.route(k) else {
            return self.own_ship(k, vessel, velocity, self.downstream(k), self.lane(k));
        };
        let p = vessel.state.position();
        let (half, offset, heading) = (route.length() / 2.0, route.offset(p), route.heading());
        let probe = &self.probes[k];
        let to_left = route.towards_left(&probe.frame);
        let banks = measure_banks_across(
            &self.river,
            probe,
            vessel.state.psi,
            velocity,
            to_left,
            self.sim.bank_sensor,
        );
        OwnShip {
            position: p,
            velocity,
            heading: vessel.state.psi,
            radius: vessel.radius,
            d_left: half - offset,
            d_right: half + offset,
            d_rate: -2.0 * velocity.dot(unit(heading + FRAC_PI_2)),
            lane_offset: 0.0,
            channel_heading: heading,
            d_astern: banks.right,
        }
    }

    /// What `method` would command for the ASV now.
    pub fn expert(&self, method: Method) -> Decision {
        plan(&self.planner, method, &self.asv_own_ship(), &self.obstacle_views())
    }

    /// [`World::expert`] with `views` as the buffer of obstacle views (cleared and filled), so
    /// that a caller deciding every step reuses one buffer.
    pub(crate) fn expert_with(&self, method: Method, views: &mut Vec<ObstacleView>) -> Decision {
        self.expert_of(0, method, views)
    }

    /// What `method` would command for agent `k` now, `views` the reused buffer of what it sees.
    pub(crate) fn expert_of(&self, k: usize, method: Method, views: &mut Vec<ObstacleView>) -> Decision {
        self.obstacle_views_of_into(k, views);
        plan(&self.planner, method, &self.own_ship_of(k), views)
    }

    /// The ASV as the COLREGs analysis sees it now.
    pub fn asv_seen(&self) -> Seen {
        self.vessel_seen(0, true)
    }

    /// Target ship `i` as the COLREGs analysis sees it now (without its river frame unless
    /// `framed`).
    pub fn target_seen(&self, i: usize, framed: bool) -> Seen {
        self.vessel_seen(i + 1, framed)
    }

    /// Vessel `k` (0 the ASV, `i + 1` target ship `i`) as the COLREGs analysis sees it now
    /// (without its river frame unless `framed`).
    pub fn vessel_seen(&self, k: usize, framed: bool) -> Seen {
        let v = self.vessel(k);
        Seen {
            position: v.state.position(),
            velocity: self.velocity(k),
            heading: v.state.psi,
            radius: v.radius,
            under_way: self.under_way(k),
            frame: if framed {
                self.on_reach(self.probes[k].frame)
            } else {
                None
            },
        }
    }
}
