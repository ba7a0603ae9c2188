//! One control period's motion: the target ships' steering, the physics steps, the river-frame
//! tracking of every vessel and the checks for endings after each physics step.

use super::{EndReason, Event, EventKind, Thing, World, clearance};
use crate::planners::{Method, plan};
use crate::river::{Frame, Probe};
use crate::traffic::{Conduct, LANDING_RADIUS};
use crate::vessel::Vessel;

impl World {
    /// `f` when it lies on the reach.
    pub(super) fn on_reach(&self, f: Frame) -> Option<Frame> {
        (0.0..=self.river.length()).contains(&f.s).then_some(f)
    }

    pub(super) fn steer_targets(&mut self) {
        let mut views = std::mem::take(&mut self.target_views);
        let asv = self.asv_seen();
        for i in 0..self.targets.len() {
            if !self.targets[i].active {
                continue;
            }
            if self.targets[i].conduct == Conduct::KeepsRules {
                let me = self.target_seen(i, true);
                self.targets[i].update_engagement(&me, &asv);
            }
            let t = &self.targets[i];
            if t.avoidance == Method::Balance
                && let Some(heading) = t.steering(&asv)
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
                views.extend(self.static_views(false));
                views.extend(
                    self.present_targets()
                        .filter(|(j, _)| *j != i)
                        .map(|(j, o)| self.target_view(j, o)),
                );
                views.push(asv.view());
            } else {
                views.clear();
            }
            let d = plan(&self.planner, self.targets[i].avoidance, &own, &views);
            self.targets[i].vessel.heading_command = d.heading_command;
        }
        self.target_views = views;
    }

    /// Tracks vessel `k` (the ASV, then the target ships) where it is now: its place on the
    /// river, the current there and its ground velocity in that current. The frame is probed
    /// every physics step; the bank points when `banks` is set (the last physics step of a
    /// control period, whose probes the planners and observations read), for a vessel not yet
    /// probed this episode, and otherwise only when the vessel may be touching a bank: the
    /// distance to a bank shrinks by at most the distance travelled, so a vessel that has moved
    /// less than its clearance at the last bank probe cannot have reached one, and the
    /// grounding check is unchanged. Each vessel's track depends on nothing but its own state,
    /// so a physics step tracks each vessel straight after moving it.
    // Inlined into the physics step, as the probes' `nearest_segment` is.
    #[inline(always)]
    pub(super) fn track(&mut self, k: usize, banks: bool) {
        let v = if k == 0 { &self.asv } else { &self.targets[k - 1].vessel };
        let p = v.state.position();
        if k == self.probes.len() {
            let probe = self.river.probe(p, &mut self.cursors[k]);
            self.bank_clearance.push((p, clearance(&probe)));
            self.probes.push(probe);
        } else {
            let (at, clear) = self.bank_clearance[k];
            if banks || (p - at).length() >= clear - v.radius {
                let probe = self.river.probe(p, &mut self.cursors[k]);
                self.bank_clearance[k] = (p, clearance(&probe));
                self.probes[k] = probe;
            } else {
                self.probes[k].frame = self.river.probe_frame(p, &mut self.cursors[k]);
            }
        }
        if self.current.max_speed != 0.0 {
            self.currents[k] = self.river.current_in_frame(&self.current, &self.probes[k].frame);
        }
        self.velocities[k] = v.ground_velocity(self.currents[k]);
    }

    /// [`World::track`] for every vessel still under way (stopped targets keep their last
    /// track: nothing reads a stopped target's current, and its velocity reads as zero).
    pub(super) fn track_active(&mut self, banks: bool) {
        for k in 0..=self.targets.len() {
            if self.under_way(k) {
                self.track(k, banks);
            }
        }
    }

    /// Whether vessel `k` (the ASV, then the target ships) still moves: the ASV always, a
    /// target ship until it stops.
    pub(super) fn under_way(&self, k: usize) -> bool {
        k == 0 || self.targets[k - 1].active
    }

    /// Frame and nearest bank points of the ASV at the end of the last control period.
    pub fn asv_probe(&self) -> &Probe {
        &self.probes[0]
    }

    /// One physics step; `last` marks the last of a control period.
    pub(super) fn physics_step(&mut self, last: bool) {
        let dt = self.sim.dt;
        for k in 0..=self.targets.len() {
            if !self.under_way(k) {
                continue;
            }
            let vessel = if k == 0 {
                &mut self.asv
            } else {
                &mut self.targets[k - 1].vessel
            };
            vessel.step(dt, self.currents[k]);
            self.track(k, last);
        }
        self.time += dt;
        self.check_events();
        self.update_records(last || self.end.is_some());
        if matches!(
            self.end,
            Some(EndReason::Grounding | EndReason::Collision(_) | EndReason::LeftUpstream)
        ) {
            for r in &mut self.records {
                r.cut_off();
            }
        }
        self.record();
    }

    pub(super) fn log(&mut self, kind: EventKind) {
        self.events.push(Event { time: self.time, kind });
    }

    pub(super) fn finish(&mut self, reason: EndReason) {
        if self.end.is_none() {
            self.end = Some(reason);
        }
    }

    /// Whether the hull circle of `v`, probed as `probe`, touches or crosses a bank.
    pub(super) fn grounded(v: &Vessel, probe: &Probe) -> bool {
        let p = v.state.position();
        let r2 = v.radius * v.radius;
        (probe.left - p).length_squared() <= r2
            || (probe.right - p).length_squared() <= r2
            || !probe.frame.between_banks()
    }

    pub(super) fn check_events(&mut self) {
        let p = self.asv.state.position();
        let asv_frame = self.probes[0].frame;
        if Self::grounded(&self.asv, &self.probes[0]) {
            self.log(EventKind::AsvGrounding);
            self.finish(EndReason::Grounding);
        }
        for i in 0..self.obstacles.len() {
            let o = self.obstacles[i];
            if (o.position - p).length() <= o.radius + self.asv.radius {
                self.log(EventKind::AsvCollision(Thing::Obstacle(i)));
                self.finish(EndReason::Collision(Thing::Obstacle(i)));
            }
        }
        for i in 0..self.targets.len() {
            let t = &self.targets[i].vessel;
            if !self.targets[i].gone && (t.state.position() - p).length() <= t.radius + self.asv.radius {
                self.log(EventKind::AsvCollision(Thing::Target(i)));
                self.finish(EndReason::Collision(Thing::Target(i)));
            }
        }
        for i in 0..self.targets.len() {
            if !self.targets[i].active {
                continue;
            }
            let (q, radius) = (self.targets[i].vessel.state.position(), self.targets[i].vessel.radius);
            if let Some(j) = self
                .obstacles
                .iter()
                .position(|o| (o.position - q).length() <= o.radius + radius)
            {
                self.targets[i].active = false;
                self.log(EventKind::TargetCollision { target: i, obstacle: j });
                if self.sim.end_on_target_collision {
                    self.finish(EndReason::TargetCollision { target: i, obstacle: j });
                }
                continue;
            }
            let probe = self.probes[i + 1];
            if self.targets[i]
                .landing
                .is_some_and(|l| (l - q).length() <= LANDING_RADIUS)
            {
                self.targets[i].active = false;
                self.log(EventKind::TargetMoored(i));
            } else if probe.frame.s <= 0.0 || probe.frame.s >= self.river.length() {
                self.targets[i].active = false;
                self.targets[i].gone = true;
                self.records[self.obstacles.len() + i].left_reach();
                self.log(EventKind::TargetLeftReach(i));
            } else if Self::grounded(&self.targets[i].vessel, &probe) {
                self.targets[i].active = false;
                self.log(EventKind::TargetGrounding(i));
            }
        }
        if asv_frame.s >= self.river.length() - self.sim.end_margin {
            self.finish(EndReason::EndOfReach);
        } else if asv_frame.s < 0.0 {
            self.finish(EndReason::LeftUpstream);
        }
    }
}
