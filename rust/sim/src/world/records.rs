//! The encounter records and the trajectory, updated after each control period, and what they
//! say of the ASV's duties now.

use super::World;
use crate::colreg::{EncounterRecord, Seen};
use crate::planners::in_dynamic_influence;

impl World {
    /// Updates every encounter record with this physics step; `settle` marks the step whose
    /// record values are read afterwards (see [`EncounterRecord::update`]).
    pub(super) fn update_records(&mut self, settle: bool) {
        let own = self.asv_seen();
        let n_obs = self.obstacles.len();
        let inside =
            |ob: &Seen| in_dynamic_influence(&self.planner, own.position, own.velocity, own.radius, &ob.view());
        // How many encounters excuse the ASV's departures from the others' tracks, as of the
        // last step (one that excuses is not excused by itself).
        let excusing = self.records.iter().filter(|r| r.excuses()).count();
        for k in 0..self.records.len() {
            if k < n_obs {
                let ob = &self.obstacle_seen[k];
                let duty = excusing > usize::from(self.records[k].excuses());
                self.records[k].update(self.time, &own, ob, settle, duty, || inside(ob));
                continue;
            }
            let i = k - n_obs;
            if self.targets[i].gone {
                // Judged on the approaches made while it was on the reach.
                continue;
            }
            let ob = self.target_seen(i, self.records[k].reads_frames());
            let duty = excusing > usize::from(self.records[k].excuses());
            self.records[k].update(self.time, &own, &ob, settle, duty, || inside(&ob));
        }
    }

    /// Whether some obstacle or ship is within the planner's influence distance `d_m` now,
    /// closing or not: the ASV may be evading or returning from an evasion.
    pub fn evading(&self) -> bool {
        self.records.iter().any(|r| r.gap <= self.planner.d_m)
    }

    /// Whether some encounter requires the ASV to act now ([`EncounterRecord::requires_action`]).
    pub fn acting(&self) -> bool {
        self.records.iter().any(EncounterRecord::requires_action)
    }

    /// Whether the ASV must stand on for some ship now (see [`EncounterRecord::standing_on`]).
    pub fn standing_on(&self) -> bool {
        self.stand_on_track().is_some()
    }

    /// The track (lateral offset at the decision, m) the ASV must hold for the first ship it
    /// must stand on for now, if any, and if no other encounter requires it to act (the duty to
    /// avoid comes first).
    pub fn stand_on_track(&self) -> Option<f64> {
        if self.acting() {
            return None;
        }
        self.records.iter().find(|r| r.standing_on()).map(|r| r.track_offset)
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
        let f = self.probes[0].frame;
        tr.time.push(self.time);
        tr.asv.push(self.asv.state);
        tr.asv_frame.push((f.s, f.offset));
        for (k, t) in self.targets.iter().enumerate() {
            tr.targets[k].push(t.vessel.state.position());
        }
    }
}
