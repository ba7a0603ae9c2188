//! What a task counts over one episode: its steps, the stations and actions the reward compares
//! step to step, the sums the episode metrics are made from, the verdicts already charged and the
//! ASV's recent track.

use super::TRAIL;
use crate::geom::Vec2;
use crate::world::reserve_total;
use std::collections::VecDeque;

/// The running episode's counts (reset by [`Tally::begin`]).
#[derive(Debug, Clone, Default)]
pub(super) struct Tally {
    pub steps: u32,
    pub last_action: f64,
    pub start_station: f64,
    pub last_station: f64,
    /// Per encounter, the COLREGs and Rule 8 terms charged for it so far.
    pub charged: Vec<Option<(f64, f64)>>,
    pub sum_sq_offset: f64,
    pub near_miss_steps: u32,
    pub episode_return: f64,
    pub done: bool,
    /// The episode was truncated by `max_steps`.
    pub step_limit: bool,
    /// Control steps free for Rule 9 (not evading, not standing on).
    pub free_steps: u32,
    /// Sum of the free steps' graded Rule 9 scores.
    pub rule_9_sum: f64,
    /// The ASV's positions, one per control step, the last [`TRAIL`] of them.
    pub trail: VecDeque<Vec2>,
    /// When its part ended, among several agents (the episode's end otherwise), s.
    pub end_time: Option<f64>,
}

impl Tally {
    /// Room for `things` encounters and a full trail, so that neither a step nor a reset
    /// allocates.
    pub fn reserve(&mut self, things: usize) {
        reserve_total(&mut self.charged, things);
        self.trail.reserve(TRAIL.saturating_sub(self.trail.len()));
    }

    /// A new episode, the ASV at `station` and `position`, with `things` obstacles and ships.
    pub fn begin(&mut self, station: f64, position: Vec2, things: usize) {
        let (mut charged, mut trail) = (std::mem::take(&mut self.charged), std::mem::take(&mut self.trail));
        charged.clear();
        charged.resize(things, None);
        trail.clear();
        trail.push_back(position);
        *self = Tally {
            start_station: station,
            last_station: station,
            charged,
            trail,
            ..Tally::default()
        };
    }

    /// One more control step, the ASV now at `position`.
    pub fn record_step(&mut self, position: Vec2) {
        self.steps += 1;
        if self.trail.len() == TRAIL {
            self.trail.pop_front();
        }
        self.trail.push_back(position);
    }
}
