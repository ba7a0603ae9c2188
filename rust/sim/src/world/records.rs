//! The encounter records and the trajectory: the gaps swept every physics step, the departures
//! judged every physics step, the decisions once per control period, and what they say of the
//! ASV's duties now.

use super::{EndReason, EventKind, World};
use crate::colreg::{EncounterRecord, Seen};
use crate::geom::Vec2;
use crate::planners::in_dynamic_influence;

impl World {
    /// Sweeps every agent's encounter records over the physics step of `dt` s just taken (see
    /// [`World::sweep_records_of`]). With `dt` zero (an episode's start) it only takes the gaps.
    pub(super) fn sweep_records(&mut self, dt: f64) {
        for a in 0..self.agents.len() {
            let own = self.agents[a];
            if self.under_way(own) {
                self.sweep_records_of(own, dt);
            }
        }
    }

    /// Sweeps the gaps of vessel `own`'s encounter records (see [`EncounterRecord::sweep`]), and
    /// logs its collisions: the hulls touching within the step.
    fn sweep_records_of(&mut self, own: usize, dt: f64) {
        let mut records = std::mem::take(self.records_mut(own));
        let (p0, p1) = (self.before[own], self.position(own));
        let own_radius = self.vessel(own).radius;
        let t0 = self.time - dt;
        let n_obs = self.obstacles.len();
        for (k, record) in records.iter_mut().enumerate() {
            let (q0, q1, radius) = if k < n_obs {
                let o = &self.obstacles[k];
                (o.position, o.position, o.radius)
            } else {
                let v = Self::other_vessel(own, k - n_obs);
                if self.gone(v) {
                    // Judged on the approaches made while it was on the reach.
                    continue;
                }
                let t = self.vessel(v);
                (self.before[v], t.state.position(), t.radius)
            };
            let (touched, fix) = record.sweep(t0, dt, q0 - p0, q1 - p1, own_radius + radius);
            if let Some(tau) = fix {
                self.fix_cpa(own, k, record, tau);
            }
            if dt > 0.0 && touched {
                let thing = self.thing_of(own, k);
                if own == 0 {
                    self.log(EventKind::AsvCollision(thing));
                } else {
                    self.log(EventKind::AgentCollision {
                        target: own - 1,
                        with: thing,
                    });
                }
                self.finish_agent(own, EndReason::Collision(thing));
            }
        }
        *self.records_mut(own) = records;
    }

    /// Vessel `k` (0 the ASV, `i + 1` target `i`) as the COLREGs analysis sees it between two
    /// settlings: where it is now, with its ground velocity in the current it sails (zero once
    /// stopped) and, when `framed`, its river frame carried from its last probe
    /// ([`crate::river::River::carried`]).
    fn seen_between(&self, k: usize, framed: bool) -> Seen {
        let mut seen = self.vessel_seen(k, false);
        if self.under_way(k) {
            seen.velocity = self.vessel(k).ground_velocity(self.currents[k]);
        }
        seen.frame = if framed { self.on_reach(self.frame_now(k)) } else { None };
        seen
    }

    /// How many of `records` excuse their vessel's departures from the others' tracks, as of
    /// the last judgement; one that excuses is not excused by itself (see
    /// [`EncounterRecord::excuses`]).
    fn excusing(records: &[EncounterRecord]) -> usize {
        records.iter().filter(|r| r.excuses()).count()
    }

    /// Keeps in `record`, record `k` of vessel `own`'s, the two vessels as they were a fraction
    /// `tau` into the last physics step (positions interpolated; velocities and headings at its
    /// end).
    fn fix_cpa(&self, own: usize, k: usize, record: &mut EncounterRecord, tau: f64) {
        let n_obs = self.obstacles.len();
        let at = |p0: Vec2, p1: Vec2| p0 + (p1 - p0) * tau;
        let mut me = self.seen_between(own, false);
        me.position = at(self.before[own], me.position);
        let mut ob = if k < n_obs {
            self.obstacle_seen[k]
        } else {
            let v = Self::other_vessel(own, k - n_obs);
            let mut ob = self.seen_between(v, false);
            ob.position = at(self.before[v], ob.position);
            ob
        };
        ob.frame = None;
        record.fix_cpa(&me, &ob);
    }

    /// Judges the departures of every encounter being judged ([`EncounterRecord::judge`]) at a
    /// physics step between two settlings, on each vessel's river frame carried from its last
    /// probe: for every agent under way.
    pub(super) fn judge_records(&mut self) {
        for a in 0..self.agents.len() {
            let own = self.agents[a];
            if self.under_way(own) && self.records_of(own).iter().any(EncounterRecord::judging) {
                self.judge_records_of(own);
            }
        }
    }

    fn judge_records_of(&mut self, own: usize) {
        let me = self.seen_between(own, true);
        let n_obs = self.obstacles.len();
        let mut records = std::mem::take(self.records_mut(own));
        let excusing = Self::excusing(&records);
        for (k, record) in records.iter_mut().enumerate() {
            if !record.judging() {
                continue;
            }
            let ob = if k < n_obs {
                self.obstacle_seen[k]
            } else {
                let v = Self::other_vessel(own, k - n_obs);
                if self.gone(v) {
                    continue;
                }
                self.seen_between(v, true)
            };
            let duty = excusing > usize::from(record.excuses());
            record.judge(self.time, &me, &ob, duty);
        }
        *self.records_mut(own) = records;
    }

    /// Judges every agent's encounter records on the state now, the end of a control period
    /// (see [`EncounterRecord::update`]).
    pub(super) fn update_records(&mut self) {
        for a in 0..self.agents.len() {
            let own = self.agents[a];
            if self.under_way(own) {
                self.update_records_of(own);
            }
        }
    }

    fn update_records_of(&mut self, own: usize) {
        let mut records = std::mem::take(self.records_mut(own));
        for (k, record) in records.iter_mut().enumerate() {
            if record.fix_due() {
                self.fix_cpa(own, k, record, 1.0);
            }
        }
        let me = self.vessel_seen(own, true);
        let n_obs = self.obstacles.len();
        let inside = |ob: &Seen| in_dynamic_influence(&self.planner, me.position, me.velocity, me.radius, &ob.view());
        let excusing = Self::excusing(&records);
        for (k, record) in records.iter_mut().enumerate() {
            let duty = excusing > usize::from(record.excuses());
            if k < n_obs {
                let ob = &self.obstacle_seen[k];
                record.update(self.time, &me, ob, duty, || inside(ob));
                continue;
            }
            let v = Self::other_vessel(own, k - n_obs);
            if self.gone(v) {
                continue;
            }
            let ob = self.vessel_seen(v, record.reads_frames());
            record.update(self.time, &me, &ob, duty, || inside(&ob));
        }
        *self.records_mut(own) = records;
    }

    /// Whether some obstacle or ship is within the planner's influence distance `d_m` of vessel
    /// `k` now (an agent; the ASV is 0), closing or not: it may be evading or returning from an
    /// evasion.
    pub fn evading_of(&self, k: usize) -> bool {
        self.records_of(k).iter().any(|r| r.gap <= self.planner.d_m)
    }

    /// Whether some encounter requires vessel `k` to act now ([`EncounterRecord::requires_action`]).
    pub fn acting_of(&self, k: usize) -> bool {
        self.records_of(k).iter().any(EncounterRecord::requires_action)
    }

    /// Whether vessel `k` must stand on for some ship now (see [`EncounterRecord::standing_on`]).
    pub fn standing_on_of(&self, k: usize) -> bool {
        self.stand_on_record_of(k).is_some()
    }

    /// The record of the first ship vessel `k` must stand on for now, if any, and if no other
    /// encounter requires it to act (the duty to avoid comes first): its track is the one to
    /// hold ([`EncounterRecord::departure`]).
    pub fn stand_on_record_of(&self, k: usize) -> Option<&EncounterRecord> {
        if self.acting_of(k) {
            return None;
        }
        self.records_of(k).iter().find(|r| r.standing_on())
    }

    /// [`World::evading_of`] the ASV.
    pub fn evading(&self) -> bool {
        self.evading_of(0)
    }

    /// [`World::acting_of`] the ASV.
    pub fn acting(&self) -> bool {
        self.acting_of(0)
    }

    /// [`World::standing_on_of`] the ASV.
    pub fn standing_on(&self) -> bool {
        self.standing_on_of(0)
    }

    /// The lateral offset (m) of the track the ASV must hold now ([`World::stand_on_record_of`]).
    pub fn stand_on_track(&self) -> Option<f64> {
        self.stand_on_record_of(0).map(|r| r.track_offset)
    }

    /// Appends this instant to the recorded trajectory, when one is kept (the test inlined at
    /// every physics step, the recording out of line).
    #[inline]
    pub(super) fn record(&mut self) {
        if self.trajectory.is_some() {
            self.record_trajectory();
        }
    }

    #[cold]
    #[inline(never)]
    pub(super) fn record_trajectory(&mut self) {
        let Some(tr) = self.trajectory.as_mut() else { return };
        // Probed on a cursor of its own: the world's are moved only when it settles.
        let f = self
            .river
            .probe_frame(self.asv.state.position(), &mut self.record_cursor);
        tr.time.push(self.time);
        tr.asv.push(self.asv.state);
        tr.asv_frame.push((f.s, f.offset));
        for (k, t) in self.targets.iter().enumerate() {
            tr.targets[k].push(t.vessel.state.position());
        }
    }
}
