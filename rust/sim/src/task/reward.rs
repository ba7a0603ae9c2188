//! The reward's terms and weights (the terms are documented in [`super`]).
//!
//! Each term is declared once, in the `reward_terms!` table below: its name (the field of
//! [`RewardWeights`] and of the Python keyword `<name>_weight`), its default weight and what it
//! charges. The struct, its default, [`REWARD_TERMS`], [`REWARD_DOCS`] and the per-term arrays
//! are all made from that table.

use serde::{Deserialize, Serialize};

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
