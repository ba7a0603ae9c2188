//! The reward's terms and weights (the terms are documented in [`super`]).

use serde::{Deserialize, Serialize};

/// Names of the reward terms: the keys of [`RewardWeights`] and the order of every per-term
/// buffer ([`RewardTerms::values`], the batch's `terms` columns). The Python layer reads them
/// from here.
pub const REWARD_TERMS: [&str; 9] = [
    "progress",
    "centre",
    "smooth",
    "collision",
    "near_miss",
    "colreg",
    "rule_9",
    "rule_8",
    "stand_on",
];

/// What each reward term charges, in the order of [`REWARD_TERMS`] (the documentation the
/// README's table and `_core.schema()` are made from).
pub const REWARD_DOCS: [&str; 9] = [
    "+ stations gained / the distance sailed in a step at set speed (≈ 1 per step down the river)",
    "− (lane offset / half-width)², at most 1; not charged on the steps Rule 9 scores while \
     `rule_9_weight` is not 0 (the two would pull apart)",
    "− (change of action)²",
    "− once, on hitting an obstacle, a ship or a bank",
    "− per step and per obstacle closer than `d_0` = 5 m",
    "− once per rule verdict broken (Rules 14, 13, 17, 15, 2(b)), charged when the encounter is \
     over or the episode ends (a verdict revised later is charged the difference at the episode's \
     end); a Rule 2(b) departure that was the only safe passage is a kept verdict, never charged",
    "− per control step free for Rule 9 (nothing within `d_m`, no ship to stand on for), by what \
     the step's graded Rule 9 score falls short of 1",
    "− once per encounter with a graded Rule 8 score (the ASV had to act, with a risk of \
     collision), when it is judged: what the score falls short of 1 (in full without a lawful \
     action)",
    "− per control step while the ASV must stand on for a ship (the `stand_on` slot is 1) and is \
     more than 5 m off the track it must hold: Rules 15 and 17 step by step, so that their \
     verdicts are learnable (the `colreg` term still charges the verdict)",
];

/// Largest magnitude of a reward weight: with every term bounded per step, rewards stay finite.
pub const MAX_REWARD_WEIGHT: f64 = 1e6;

/// Weights of the reward terms (field names are [`REWARD_TERMS`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardWeights {
    pub progress: f64,
    pub centre: f64,
    pub smooth: f64,
    pub collision: f64,
    pub near_miss: f64,
    pub colreg: f64,
    pub rule_9: f64,
    pub rule_8: f64,
    pub stand_on: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        RewardWeights {
            progress: 1.0,
            centre: 0.1,
            smooth: 0.1,
            collision: 100.0,
            near_miss: 1.0,
            colreg: 20.0,
            rule_9: 0.5,
            rule_8: 5.0,
            stand_on: 1.0,
        }
    }
}

impl RewardWeights {
    /// The weights in the order of [`REWARD_TERMS`].
    pub fn values(&self) -> [f64; 9] {
        [
            self.progress,
            self.centre,
            self.smooth,
            self.collision,
            self.near_miss,
            self.colreg,
            self.rule_9,
            self.rule_8,
            self.stand_on,
        ]
    }
}

/// The reward of one step, term by term (already weighted); the same fields as the weights.
pub type RewardTerms = RewardWeights;

impl RewardTerms {
    /// All terms zero.
    pub fn zero() -> Self {
        RewardWeights {
            progress: 0.0,
            centre: 0.0,
            smooth: 0.0,
            collision: 0.0,
            near_miss: 0.0,
            colreg: 0.0,
            rule_9: 0.0,
            rule_8: 0.0,
            stand_on: 0.0,
        }
    }

    /// Sum of the terms.
    pub fn total(&self) -> f64 {
        self.values().iter().sum()
    }

    /// Names and values, in the order of [`REWARD_TERMS`].
    pub fn named(&self) -> [(&'static str, f64); 9] {
        let v = self.values();
        std::array::from_fn(|k| (REWARD_TERMS[k], v[k]))
    }
}
