//! One control period's motion: the target ships' steering, the physics steps with their
//! contact checks, and the settling that tracks every vessel on the river once a period.

use super::{EndReason, Event, EventKind, World, clearance};
use crate::geom::Vec2;
use crate::planners::{Method, plan};
use crate::river::{Frame, Probe};
use crate::traffic::{AGENT_LANDING_RADIUS, Conduct, LANDING_RADIUS};

impl World {
    /// `f` when it lies on the reach.
    pub(super) fn on_reach(&self, f: Frame) -> Option<Frame> {
        (0.0..=self.river.length()).contains(&f.s).then_some(f)
    }

    pub(super) fn steer_targets(&mut self) {
        let mut views = std::mem::take(&mut self.target_views);
        let asv = self.asv_seen();
        let asv_here = !self.asv_gone;
        for i in 0..self.targets.len() {
            if !self.targets[i].active || self.targets[i].conduct == Conduct::Agent {
                continue;
            }
            let mut me = None;
            if self.targets[i].conduct == Conduct::KeepsRules {
                if asv_here {
                    let seen = self.target_seen(i, true);
                    self.targets[i].update_engagement(&seen, &asv);
                    me = Some(seen);
                } else {
                    self.targets[i].engagement = None;
                }
            }
            let t = &self.targets[i];
            if t.avoidance == Method::Balance
                && let Some(heading) = t.steering(me.as_ref(), &asv)
            {
                self.targets[i].vessel.heading_command = heading;
                continue;
            }
            let lane = t.lane_now(&self.probes[i + 1].frame);
            let own = self.own_ship(i + 1, &t.vessel, self.target_velocity(i), t.downstream, lane);
            if t.avoidance != Method::Balance {
                // Others as seen by this target: the obstacles, the other targets and the ASV.
                views.clear();
                // The starboard passages are the ASV's: a target keeps eq. 10's rule.
                views.extend(self.static_views(0, false));
                views.extend(
                    self.present_targets()
                        .filter(|(j, _)| *j != i)
                        .map(|(j, o)| self.target_view(j, o)),
                );
                if asv_here {
                    views.push(asv.view());
                }
            } else {
                views.clear();
            }
            let d = plan(&self.planner, self.targets[i].avoidance, &own, &views);
            self.targets[i].vessel.heading_command = d.heading_command;
        }
        self.target_views = views;
    }

    /// Vessel `k`'s position (0 the ASV, `i + 1` target `i`).
    pub(super) fn position(&self, k: usize) -> Vec2 {
        self.vessel(k).state.position()
    }

    /// Tracks vessel `k` (the ASV, then the target ships) where it is now: its place on the
    /// river and its nearest bank points, the current there and its ground velocity in it.
    pub(super) fn track(&mut self, k: usize) {
        let v = self.vessel(k);
        let p = v.state.position();
        let probe = self.river.probe(p, &mut self.cursors[k]);
        let clear = (p, clearance(&probe));
        if k == self.probes.len() {
            self.bank_clearance.push(clear);
            self.probes.push(probe);
        } else {
            self.bank_clearance[k] = clear;
            self.probes[k] = probe;
        }
        if self.current.max_speed != 0.0 {
            self.currents[k] = self.river.current_in_frame(&self.current, &self.probes[k].frame);
        }
        self.velocities[k] = self.vessel(k).ground_velocity(self.currents[k]);
    }

    /// The current vessel `k` is stepped in over the next `dt` seconds, held over the step: the
    /// current at the step's middle, where the vessel will be half a step on at its ground
    /// velocity in the current it was last stepped or tracked in (the point's frame carried
    /// from its last probe). The midpoint rule makes the current's error second order in the
    /// step, where the current at the step's start left it first order: at the 0.5 s step that
    /// was most of what parted a track from the reference in a current (docs/perf-log.md). The
    /// last current is a step stale, which moves the middle by a second-order amount only.
    fn current_over_step(&self, k: usize, dt: f64) -> Vec2 {
        let probe = &self.probes[k];
        let ahead = self.vessel(k).ground_velocity(self.currents[k]) * (0.5 * dt);
        let middle = self.river.carried(
            &probe.frame,
            self.position(k) + ahead - probe.position,
            &self.cursors[k],
        );
        self.river.current_in_frame(&self.current, &middle)
    }

    /// Vessel `k`'s river frame now, carried from its last probe ([`crate::river::River::carried`]).
    pub(super) fn frame_now(&self, k: usize) -> Frame {
        let probe = &self.probes[k];
        self.river
            .carried(&probe.frame, self.position(k) - probe.position, &self.cursors[k])
    }

    /// Frame and nearest bank points of the ASV at the end of the last control period.
    pub fn asv_probe(&self) -> &Probe {
        &self.probes[0]
    }

    /// Frame and nearest bank points of vessel `k` (0 the ASV, `i + 1` target ship `i`) where
    /// it was last tracked: at the end of the last control period, or where it stopped.
    pub fn probe_of(&self, k: usize) -> &Probe {
        &self.probes[k]
    }

    /// One physics step: every vessel under way moves, then the contacts are checked (see the
    /// module's documentation).
    pub(super) fn physics_step(&mut self) {
        let dt = self.sim.dt;
        for k in 0..=self.targets.len() {
            self.before[k] = self.position(k);
            if !self.under_way(k) {
                continue;
            }
            if self.current.max_speed != 0.0 {
                self.currents[k] = self.current_over_step(k, dt);
            }
            let current = self.currents[k];
            self.vessel_mut(k).step(dt, current);
        }
        self.time += dt;
        if self.under_way(0) && self.grounds(0) {
            self.log(EventKind::AsvGrounding);
            self.finish_agent(0, EndReason::Grounding);
        }
        // The ships' contacts first, so that the encounters are swept to where a ship stopped.
        self.check_targets();
        self.sweep_records(dt);
        self.record();
    }

    /// Whether vessel `k`'s hull touches or crosses a bank after this physics step; if it does,
    /// the vessel is put back where its hull first touched ([`World::bank_contact`]).
    fn grounds(&mut self, k: usize) -> bool {
        if !self.touches_bank(k) {
            return false;
        }
        let tau = self.bank_contact(k);
        self.back_to(k, tau);
        true
    }

    /// The fraction of this physics step at which vessel `k`'s hull, which touches a bank at
    /// its end, first touched one: bisection along the straight line from where the step began
    /// (to a millionth of the step; about a micrometre).
    fn bank_contact(&self, k: usize) -> f64 {
        let (p0, p1) = (self.before[k], self.position(k));
        let radius = self.vessel(k).radius;
        let mut cursor = self.cursors[k];
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..20 {
            let mid = 0.5 * (lo + hi);
            let p = p0 + (p1 - p0) * mid;
            if hull_grounded(p, radius, &self.river.probe(p, &mut cursor)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }

    /// Puts vessel `k`, stopped by a contact found at the end of this physics step, back where
    /// the contact began: `tau` of the way along the straight line from where the step began
    /// (what a physics step as fine as the contact would have found; its heading and speeds
    /// are the step's end's).
    fn back_to(&mut self, k: usize, tau: f64) {
        let (p0, p1) = (self.before[k], self.position(k));
        let p = p0 + (p1 - p0) * tau;
        let state = &mut self.vessel_mut(k).state;
        (state.x, state.y) = (p.x, p.y);
    }

    /// Whether vessel `k`'s hull touches or crosses a bank. Its banks are probed again only
    /// where it may: the distance to a bank shrinks by at most the distance travelled, so a
    /// vessel that has moved less than its clearance at the last probe, less its radius, cannot
    /// have reached one.
    fn touches_bank(&mut self, k: usize) -> bool {
        let v = self.vessel(k);
        let (p, radius) = (v.state.position(), v.radius);
        let (at, clear) = self.bank_clearance[k];
        let reach = clear - radius;
        if reach > 0.0 && (p - at).length_squared() < reach * reach {
            return false;
        }
        let probe = self.river.probe(p, &mut self.cursors[k]);
        self.bank_clearance[k] = (p, clearance(&probe));
        self.probes[k] = probe;
        hull_grounded(p, radius, &probe)
    }

    /// Once per control period, and at the physics step that ends the episode (at every
    /// physics step with [`super::SimParams::check_every_physics_step`]): every vessel under
    /// way is tracked, the endings that read river frames are checked, and the encounters are
    /// judged. Stopped targets keep their last track: nothing reads a stopped target's
    /// current, and its velocity reads as zero.
    pub(super) fn settle(&mut self) {
        for k in 0..=self.targets.len() {
            if self.under_way(k) {
                self.track(k);
            }
        }
        for i in 0..self.targets.len() {
            let s = self.probes[i + 1].frame.s;
            let t = &self.targets[i];
            if t.active && t.conduct != Conduct::Agent && (s <= 0.0 || s >= self.river.length()) {
                self.targets[i].active = false;
                self.targets[i].gone = true;
                self.left_reach(i + 1);
                self.log(EventKind::TargetLeftReach(i));
            }
        }
        for a in 0..self.agents.len() {
            let k = self.agents[a];
            if self.ends[k].is_none()
                && let Some(end) = self.reach_end(k)
            {
                self.finish_agent(k, end);
            }
        }
        self.update_records();
        self.stop_ended();
    }

    pub(super) fn log(&mut self, kind: EventKind) {
        self.events.push(Event { time: self.time, kind });
    }

    pub(super) fn finish(&mut self, reason: EndReason) {
        if self.end.is_none() {
            self.end = Some(reason);
        }
    }

    /// The target ships' contacts after a physics step: a static obstacle hit (swept, as the
    /// ASV's), a landing reached, a bank touched. Each stops the ship (an agent's, when the
    /// world settles).
    fn check_targets(&mut self) {
        for i in 0..self.targets.len() {
            if !self.targets[i].active {
                continue;
            }
            if self.targets[i].conduct == Conduct::Agent {
                // An agent's contacts with obstacles and ships are swept in its records.
                if self.ends[i + 1].is_some() {
                    continue;
                }
                let (q0, q1) = (self.before[i + 1], self.position(i + 1));
                if let Some(l) = self.targets[i].landing
                    && (l - q1).length() <= AGENT_LANDING_RADIUS
                {
                    self.back_to(i + 1, entry(l - q0, l - q1, AGENT_LANDING_RADIUS));
                    self.log(EventKind::TargetMoored(i));
                    self.finish_agent(i + 1, EndReason::Landed);
                } else if self.grounds(i + 1) {
                    self.log(EventKind::TargetGrounding(i));
                    self.finish_agent(i + 1, EndReason::Grounding);
                }
                continue;
            }
            let (q0, q1) = (self.before[i + 1], self.position(i + 1));
            let radius = self.targets[i].vessel.radius;
            if let Some(j) = self
                .obstacles
                .iter()
                .position(|o| swept_distance(o.position - q0, o.position - q1) <= o.radius + radius)
            {
                let o = &self.obstacles[j];
                self.back_to(i + 1, entry(o.position - q0, o.position - q1, o.radius + radius));
                self.targets[i].active = false;
                // Tracked where it stopped: nothing tracks a stopped ship again.
                self.track(i + 1);
                self.log(EventKind::TargetCollision { target: i, obstacle: j });
                if self.sim.end_on_target_collision {
                    self.finish(EndReason::TargetCollision { target: i, obstacle: j });
                }
                continue;
            }
            if let Some(l) = self.targets[i].landing
                && (l - q1).length() <= LANDING_RADIUS
            {
                self.back_to(i + 1, entry(l - q0, l - q1, LANDING_RADIUS));
                self.targets[i].active = false;
                self.track(i + 1);
                self.log(EventKind::TargetMoored(i));
            } else if self.grounds(i + 1) {
                self.targets[i].active = false;
                self.track(i + 1);
                self.log(EventKind::TargetGrounding(i));
            }
        }
    }
}

/// Whether a hull circle of `radius` at `p`, probed as `probe`, touches or crosses a bank.
fn hull_grounded(p: Vec2, radius: f64, probe: &Probe) -> bool {
    let r2 = radius * radius;
    (probe.left - p).length_squared() <= r2 || (probe.right - p).length_squared() <= r2 || !probe.frame.between_banks()
}

/// The fraction of the straight segment from `r0` to `r1` at which it first comes within
/// `radius` of the origin: 0 where it starts within, 1 where it never does.
fn entry(r0: Vec2, r1: Vec2, radius: f64) -> f64 {
    let d = r1 - r0;
    let (a, b, c) = (d.length_squared(), r0.dot(d), r0.length_squared() - radius * radius);
    if c <= 0.0 {
        return 0.0;
    }
    let disc = b * b - a * c;
    if a == 0.0 || disc < 0.0 {
        return 1.0;
    }
    ((-b - disc.sqrt()) / a).clamp(0.0, 1.0)
}

/// The smallest distance from the origin to the straight segment from `r0` to `r1`.
#[inline]
pub(super) fn swept_distance(r0: Vec2, r1: Vec2) -> f64 {
    let d = r1 - r0;
    let dd = d.length_squared();
    let tau = if dd > 0.0 {
        (-r0.dot(d) / dd).clamp(0.0, 1.0)
    } else {
        1.0
    };
    (r0 + d * tau).length()
}
