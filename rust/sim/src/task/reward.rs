//! The reward's terms and weights (the terms are documented in [`super`]), and how a step earns
//! them.
//!
//! Each term is declared once, in the `reward_terms!` table below: its name (the field of
//! [`RewardWeights`] and of the Python keyword `<name>_weight`), its default weight and what it
//! charges. The struct, its default, [`REWARD_TERMS`], [`REWARD_DOCS`] and the per-term arrays
//! are all made from that table.

use super::observation::way_of;
use super::tally::Tally;
use super::{Task, TaskConfig};
use crate::colreg::STAND_ON_TOLERANCE;
use crate::colreg::verdicts::rule_9_score;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// Time after its CPA at which an encounter is over, when the obstacle is also out of range, s.
const ENCOUNTER_OVER: f64 = 10.0;

macro_rules! reward_terms {
    ($($(#[doc = $doc:expr])+ $name:ident = $default:expr;)+) => {
        /// Weights of the reward terms (field names are [`REWARD_TERMS`]).
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct RewardWeights {
            $($(#[doc = $doc])+ pub $name: f64,)+
        }

        impl Default for RewardWeights {
            fn default() -> Self {
                RewardWeights { $($name: $default,)+ }
            }
        }

        /// Number of reward terms.
        pub const TERMS: usize = [$(stringify!($name)),+].len();

        /// Names of the reward terms: the keys of [`RewardWeights`] and the order of every
        /// per-term buffer ([`RewardTerms::values`], the batch's `terms` columns). The Python
        /// layer reads them from here.
        pub const REWARD_TERMS: [&str; TERMS] = [$(stringify!($name)),+];

        /// What each reward term charges, in the order of [`REWARD_TERMS`] (the documentation
        /// the README's table and `_core.schema()` are made from).
        pub const REWARD_DOCS: [&str; TERMS] = [$(concat!($($doc),+).trim_ascii()),+];

        impl RewardWeights {
            /// The weights in the order of [`REWARD_TERMS`].
            pub fn values(&self) -> [f64; TERMS] {
                [$(self.$name),+]
            }
        }

        impl RewardTerms {
            /// All terms zero.
            pub fn zero() -> Self {
                RewardWeights { $($name: 0.0,)+ }
            }
        }
    };
}

reward_terms! {
    /// + stations gained / the distance sailed in a step at set speed (≈ 1 per step down the river)
    progress = 1.0;
    /// − (lane offset / half-width)², at most 1; not charged on the steps Rule 9 scores while
    /// `rule_9_weight` is not 0 (the two would pull apart)
    centre = 0.1;
    /// − (change of action)²
    smooth = 0.1;
    /// − once, on hitting an obstacle, a ship or a bank
    collision = 100.0;
    /// − per step and per obstacle closer than `d_0` = 5 m
    near_miss = 1.0;
    /// − once per rule verdict broken (Rules 14, 13, 17, 15, 2(b)), charged when the encounter is
    /// over or the episode ends (a verdict revised later is charged the difference at the
    /// episode's end); a Rule 2(b) departure that was the only safe passage is a kept verdict,
    /// never charged
    colreg = 20.0;
    /// − per control step free for Rule 9 (nothing within `d_m`, no ship to stand on for), by what
    /// the step's graded Rule 9 score falls short of 1
    rule_9 = 0.5;
    /// − once per encounter with a graded Rule 8 score (the ASV had to act, with a risk of
    /// collision), when it is judged: what the score falls short of 1 (in full without a lawful
    /// action)
    rule_8 = 5.0;
    /// − per control step while the ASV must stand on for a ship (the `stand_on` slot is 1) and is
    /// more than 5 m off the track it must hold: Rules 15 and 17 step by step, so that their
    /// verdicts are learnable (the `colreg` term still charges the verdict)
    stand_on = 1.0;
}

/// Largest magnitude of a reward weight: with every term bounded per step, rewards stay finite.
pub const MAX_REWARD_WEIGHT: f64 = 1e6;

/// The reward of one step, term by term (already weighted); the same fields as the weights.
pub type RewardTerms = RewardWeights;

impl RewardTerms {
    /// Sum of the terms.
    pub fn total(&self) -> f64 {
        self.values().iter().sum()
    }

    /// Names and values, in the order of [`REWARD_TERMS`].
    pub fn named(&self) -> [(&'static str, f64); TERMS] {
        let v = self.values();
        std::array::from_fn(|k| (REWARD_TERMS[k], v[k]))
    }
}

impl Task {
    /// The ASV's [`conduct_terms`].
    pub(super) fn conduct_terms(&mut self, a: f64) -> RewardTerms {
        conduct_terms(&self.config, &self.world, 0, &mut self.tally, a)
    }

    /// The ASV's [`charge_verdicts`].
    pub(super) fn charge_verdicts(&mut self, terms: &mut RewardTerms) {
        charge_verdicts(&self.config, &self.world, 0, &mut self.tally, terms);
    }
}

/// The terms a step's conduct earns agent `own` (0 the ASV; `a`: its clipped action), all but
/// the collision and the verdicts' terms: progress, smoothness, the lane (centre or Rule 9),
/// standing on and near misses. Adds the step to its tally's sums. Progress, the lane and its
/// sides are its own, in its direction of travel; a ferry's are along its route, and Rule 9
/// does not score it.
pub(super) fn conduct_terms(config: &TaskConfig, world: &World, own: usize, tally: &mut Tally, a: f64) -> RewardTerms {
    let w = config.reward;
    let asv = world.vessel(own);
    let f = world.probe_of(own).frame;
    let way = way_of(world, own, &f);
    tally.sum_sq_offset += way.offset * way.offset;
    let sailed = asv.speed.max(0.1) * world.sim().control_dt;
    let mut terms = RewardTerms {
        progress: w.progress * (way.sense * (way.station - tally.last_station)) / sailed,
        smooth: -w.smooth * (a - tally.last_action).powi(2),
        ..RewardTerms::zero()
    };
    let centre = -w.centre * (way.offset / way.half).powi(2).min(1.0);
    tally.last_station = way.station;
    tally.last_action = a;
    // Rules 15 and 17, step by step: while the vessel must stand on, each step it is more than
    // the stand-on tolerance off the track it must hold is charged (the verdict, at the
    // encounter's end, is the colreg term's).
    let stand_on = world.stand_on_record_of(own);
    if stand_on.is_some_and(|r| r.departure(&f).abs() > STAND_ON_TOLERANCE) {
        terms.stand_on = -w.stand_on;
    }
    // Rule 9 asks for the starboard limit where the vessel is free to choose: not while evading
    // (something within d_m), while an encounter requires it to act, nor while it must stand
    // on for a ship. Its graded score is charged for what it falls short of 1; where it is
    // weighted, the centre term, which pulls towards the lane, is not charged on those steps
    // (the two would contradict). A ferry crossing the channel has no side of it to keep.
    if way.to_left.is_none() && !world.evading_of(own) && !world.acting_of(own) && stand_on.is_none() {
        let along = world.own_velocity(own).dot(f.tangent);
        let score = rule_9_score(&f, along, asv.radius);
        tally.free_steps += 1;
        tally.rule_9_sum += score;
        terms.rule_9 = -w.rule_9 * (1.0 - score);
        if w.rule_9 == 0.0 {
            terms.centre = centre;
        }
    } else {
        terms.centre = centre;
    }

    let d_0 = world.planner_params().d_0;
    let p = asv.state.position();
    let gaps = world
        .obstacles()
        .iter()
        .map(|o| (o.position - p).length() - o.radius)
        .chain(
            world
                .others_present(own)
                .map(|v| (v.state.position() - p).length() - v.radius),
        );
    let near = gaps.filter(|g| g - asv.radius < d_0).count() as u32;
    tally.near_miss_steps += near;
    terms.near_miss = -w.near_miss * near as f64;
    terms
}

/// Adds to `terms` agent `own`'s COLREGs term, which charges each rule verdict the benchmark
/// scores as broken, once, when the encounter is over (past its CPA and out of the planner's
/// range) or the agent's part ends (`tally.done`). A passage that was the only safe one (Rule
/// 2(b)) is kept, so never charged. The Rule 8 term charges, at the same time, an encounter
/// where the vessel had to act, with a risk of collision, for what its Rule 8 score falls short
/// of 1: in full where it did not act, or not lawfully ([`crate::colreg::Verdicts::rule_8`]). A
/// verdict revised after it was charged (a gap that closes again after the CPA seemed passed)
/// is charged again at the end for the difference, so that a part's terms sum to what its
/// final verdicts say.
pub(super) fn charge_verdicts(
    config: &TaskConfig,
    world: &World,
    own: usize,
    tally: &mut Tally,
    terms: &mut RewardTerms,
) {
    let w = config.reward;
    let d_0 = world.planner_params().d_0;
    let now = world.time();
    let done = tally.done;
    for (k, rec) in world.records_of(own).iter().enumerate() {
        let over = rec.complete() && now - rec.cpa_time >= ENCOUNTER_OVER && !rec.in_influence;
        let charged = &mut tally.charged[k];
        if rec.decided_at.is_none() || !(over || done) || charged.is_some() && !done {
            continue;
        }
        let v = rec.verdicts(d_0);
        let broken = v.rules().iter().filter(|x| **x == Some(false)).count();
        let colreg = -w.colreg * broken as f64;
        let rule_8 = v.rule_8.map_or(0.0, |score| -w.rule_8 * (1.0 - score));
        let (colreg_before, rule_8_before) = charged.unwrap_or((0.0, 0.0));
        terms.colreg += colreg - colreg_before;
        terms.rule_8 += rule_8 - rule_8_before;
        *charged = Some((colreg, rule_8));
    }
}
