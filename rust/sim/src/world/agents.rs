//! Several agents in one world: the ASV and every target ship that is an agent
//! ([`Conduct::Agent`]), each steered from outside, each with its encounter records from its own
//! side and its own ending.
//!
//! An agent's part ends as the ASV's episode does (grounding, a collision, the end of the reach
//! in its direction of travel, leaving the reach astern); a ferry's, when it lands
//! ([`EndReason::Landed`]), or leaves the reach either way. The world settles at that physics
//! step; the agent's encounters whose CPA it did not reach are cut off if it failed, and it
//! stops where it is: a hull the others can still hit, or, once it has left the reach, gone.
//! The episode ends when every agent's part has ended, or at the time limit. With the ASV the
//! only agent this is the single-agent episode, step for step.

use super::{EndReason, Thing, World};
use crate::colreg::EncounterRecord;
use crate::error::{Error, Result};
use crate::traffic::{Conduct, Route};
use crate::vessel::Vessel;

impl World {
    /// The agents of the episode being started, their endings cleared and their records sized
    /// for `things` obstacles and other vessels each.
    pub(super) fn start_agents(&mut self, things: usize) {
        self.agents.clear();
        self.agents.push(0);
        self.agents.extend(
            (0..self.targets.len())
                .filter(|&i| self.targets[i].conduct == Conduct::Agent)
                .map(|i| i + 1),
        );
        self.ends.clear();
        self.ends.resize(1 + self.targets.len(), None);
        self.ended_at.clear();
        self.ended_at.resize(1 + self.targets.len(), f64::NAN);
        self.side_records.resize_with(self.targets.len(), Vec::new);
        for (i, r) in self.side_records.iter_mut().enumerate() {
            r.clear();
            let t = &self.targets[i];
            if t.conduct == Conduct::Agent {
                // A ferry is judged against its crossing, not a lane.
                let record = if t.landing.is_some() {
                    EncounterRecord::crossing(self.planner.d_0)
                } else {
                    EncounterRecord::new(self.planner.d_0)
                };
                r.resize(things, record);
            }
        }
        // Every agent's record of another agent is judged from both sides, and knows a ferry
        // for one.
        let n_obs = things - self.targets.len();
        for a in 0..self.agents.len() {
            for b in 0..self.agents.len() {
                let (own, v) = (self.agents[a], self.agents[b]);
                if v != own {
                    let ferry = self.route(v).is_some();
                    let r = &mut self.records_mut(own)[n_obs + if v < own { v } else { v - 1 }];
                    (r.two_sided, r.other_crosses) = (true, ferry);
                }
            }
        }
        (self.asv_stopped, self.asv_gone, self.agent_ended) = (false, false, false);
    }

    /// The agents' vessels, in the order [`World::step_agents`] takes their commands: 0 the
    /// ASV, `i + 1` target ship `i`.
    pub fn agents(&self) -> &[usize] {
        &self.agents
    }

    /// Why vessel `k`'s part ended: its own ending, else the episode's; `None` while it runs.
    pub fn agent_end(&self, k: usize) -> Option<EndReason> {
        self.ends[k].or(self.end)
    }

    /// When vessel `k`'s own ending came (the physics step's time, s), if it has one.
    pub fn agent_end_time(&self, k: usize) -> Option<f64> {
        self.ends[k].map(|_| self.ended_at[k])
    }

    /// Vessel `k` (0 the ASV, `i + 1` target ship `i`).
    pub fn vessel(&self, k: usize) -> &Vessel {
        if k == 0 { &self.asv } else { &self.targets[k - 1].vessel }
    }

    pub(super) fn vessel_mut(&mut self, k: usize) -> &mut Vessel {
        if k == 0 {
            &mut self.asv
        } else {
            &mut self.targets[k - 1].vessel
        }
    }

    /// Whether vessel `k` still moves: the ASV until its part ends among other agents, a target
    /// ship until it stops.
    pub fn under_way(&self, k: usize) -> bool {
        if k == 0 {
            !self.asv_stopped
        } else {
            self.targets[k - 1].active
        }
    }

    /// Whether vessel `k` has left the reach: no longer there to meet, see or hit.
    pub fn gone(&self, k: usize) -> bool {
        if k == 0 {
            self.asv_gone
        } else {
            self.targets[k - 1].gone
        }
    }

    /// Whether vessel `k` sails downstream (the ASV always does; meaningless for a ferry, which
    /// has a [`World::route`]).
    pub fn downstream(&self, k: usize) -> bool {
        k == 0 || self.targets[k - 1].downstream
    }

    /// Vessel `k`'s crossing, when it is a ferry: the frame its way is read in instead of the
    /// channel's.
    pub fn route(&self, k: usize) -> Option<Route> {
        if k == 0 { None } else { self.targets[k - 1].route() }
    }

    /// The lane vessel `k` keeps, m from the centreline, positive to its own port.
    pub fn lane(&self, k: usize) -> f64 {
        if k == 0 {
            self.asv_lane
        } else {
            self.targets[k - 1].lane_offset
        }
    }

    /// Vessel `k`'s encounter records, from its side: the ASV's [`World::records`], an agent's
    /// of the same form (obstacles, then every other vessel, ASV first), empty for the others.
    pub fn records_of(&self, k: usize) -> &[EncounterRecord] {
        if k == 0 {
            &self.records
        } else {
            &self.side_records[k - 1]
        }
    }

    pub(super) fn records_mut(&mut self, k: usize) -> &mut Vec<EncounterRecord> {
        if k == 0 {
            &mut self.records
        } else {
            &mut self.side_records[k - 1]
        }
    }

    /// The vessel that record `n_obs + j` of vessel `own`'s records is about: the `j`-th of the
    /// others in the world's order.
    pub(super) fn other_vessel(own: usize, j: usize) -> usize {
        if j < own { j } else { j + 1 }
    }

    /// What record `k` of vessel `own`'s records is about.
    pub fn thing_of(&self, own: usize, k: usize) -> Thing {
        let n_obs = self.obstacles.len();
        if k < n_obs {
            return Thing::Obstacle(k);
        }
        match Self::other_vessel(own, k - n_obs) {
            0 => Thing::Asv,
            v => Thing::Target(v - 1),
        }
    }

    /// The things of [`World::records_of`]`(own)`, in order.
    pub fn things_of(&self, own: usize) -> impl Iterator<Item = Thing> + '_ {
        (0..self.records_of(own).len()).map(move |k| self.thing_of(own, k))
    }

    /// The vessels other than `own` still on the reach, the ASV first: what `own` can see and
    /// hit.
    pub fn others_present(&self, own: usize) -> impl Iterator<Item = &Vessel> + '_ {
        (own != 0 && !self.asv_gone).then_some(&self.asv).into_iter().chain(
            self.present_targets()
                .filter(move |(i, _)| i + 1 != own)
                .map(|(_, t)| &t.vessel),
        )
    }

    /// Advances one control period with each agent steering for its command (rad), in the
    /// order of [`World::agents`]; an agent whose part has ended ignores its own. Returns the
    /// episode's ending, once every agent's part has ended or the time is up.
    pub fn step_agents(&mut self, heading_commands: &[f64]) -> Result<Option<EndReason>> {
        if heading_commands.len() != self.agents.len() {
            return Err(Error::invalid(
                "heading_commands",
                format!("{} commands", heading_commands.len()),
                format!("must hold one per agent ({})", self.agents.len()),
            ));
        }
        if let Some(a) = heading_commands.iter().position(|c| !c.is_finite()) {
            return Err(Error::invalid(
                format!("heading_commands[{a}]"),
                heading_commands[a],
                "must be a finite number of radians",
            ));
        }
        self.check_running()?;
        for (a, &command) in heading_commands.iter().enumerate() {
            let k = self.agents[a];
            if self.ends[k].is_none() {
                self.vessel_mut(k).heading_command = command;
            }
        }
        self.advance()
    }

    /// Vessel `k`'s part ends for `reason` (the first reason found stands). The episode ends
    /// with it once no agent is left; else the vessel stops when the world settles
    /// ([`World::stop_ended`]).
    pub(super) fn finish_agent(&mut self, k: usize, reason: EndReason) {
        if self.ends[k].is_some() {
            return;
        }
        self.ends[k] = Some(reason);
        self.ended_at[k] = self.time;
        self.agent_ended = true;
        if self.agents.iter().all(|&a| self.ends[a].is_some()) {
            self.finish(reason);
        }
    }

    /// At a settling: each agent whose part ended since the last has its unfinished encounters
    /// cut off if it failed and, unless the episode has ended with it, stops where it is, or
    /// leaves the reach.
    pub(super) fn stop_ended(&mut self) {
        for a in 0..self.agents.len() {
            let k = self.agents[a];
            let Some(reason) = self.ends[k] else { continue };
            if !self.under_way(k) {
                continue;
            }
            if reason.cuts_off() {
                for r in self.records_mut(k) {
                    r.cut_off();
                }
            }
            if self.end.is_some() {
                continue;
            }
            let gone = reason.leaves_reach();
            if k == 0 {
                (self.asv_stopped, self.asv_gone) = (true, gone);
            } else {
                (self.targets[k - 1].active, self.targets[k - 1].gone) = (false, gone);
            }
            if gone {
                self.left_reach(k);
            }
        }
    }

    /// Vessel `v` has left the reach: every agent's record of it is told so.
    pub(super) fn left_reach(&mut self, v: usize) {
        let n_obs = self.obstacles.len();
        for a in 0..self.agents.len() {
            let own = self.agents[a];
            if own != v {
                let j = if v < own { v } else { v - 1 };
                self.records_mut(own)[n_obs + j].left_reach();
            }
        }
    }

    /// The end of the reach an agent under way may have come to at a settling: the end in its
    /// direction of travel (less the scenario's `end_margin`), or the other, astern; for a
    /// ferry, either end, astray.
    pub(super) fn reach_end(&self, k: usize) -> Option<EndReason> {
        let (s, len) = (self.probes[k].frame.s, self.river.length());
        if self.route(k).is_some() {
            // A ferry ends on its landing (a contact checked every physics step); leaving the
            // reach either way is a failure.
            if s < 0.0 {
                Some(EndReason::LeftUpstream)
            } else if s > len {
                Some(EndReason::LeftDownstream)
            } else {
                None
            }
        } else if self.downstream(k) {
            if s >= len - self.sim.end_margin {
                Some(EndReason::EndOfReach)
            } else if s < 0.0 {
                Some(EndReason::LeftUpstream)
            } else {
                None
            }
        } else if s <= self.sim.end_margin {
            Some(EndReason::EndOfReach)
        } else if s > len {
            Some(EndReason::LeftDownstream)
        } else {
            None
        }
    }
}
