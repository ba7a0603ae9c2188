//! The environment's contract as data, the one place each of its facts is written: the action,
//! every observation slot (name, meaning, scale), every reward term (name, default weight, what it
//! charges), the episode metrics' and encounter records' keys, the end reasons, the planners, the
//! random family's target kinds, the autoreset modes, the trail's length and the vessel models'
//! parameters. Exported to Python as
//! `_core.schema()`; the README's tables are generated from it (`python -m asv_gym.schema`) and a
//! test fails when they drift.

use super::observation::{OBSTACLE, OWN, RAY, Slot, observation_names};
use super::reward::{REWARD_DOCS, REWARD_TERMS};
use super::{Autoreset, EncounterOutcome, EpisodeMetrics, OBS_BOUND, RewardWeights, TRAIL, TaskConfig};
use crate::colreg::EncounterRecord;
use crate::planners::{ApfParams, Method};
use crate::scenario::TargetKind;
use crate::vessel::dynamics::{PARAMETERS, Parameter};
use crate::world::{EndReason, Thing};
use serde::Serialize;

/// A reward term: its name, its weight by default and what it charges.
#[derive(Debug, Clone, Serialize)]
pub struct Term {
    pub name: &'static str,
    pub default_weight: f64,
    pub doc: &'static str,
}

/// The observation's layout.
#[derive(Debug, Clone, Serialize)]
pub struct Observation {
    /// Every slot is clipped to ±this.
    pub bound: f32,
    /// The slots before the rays.
    pub own: Vec<Slot>,
    /// Each ray (`ray_0` … `ray_{rays-1}`).
    pub ray: Slot,
    /// Each nearest obstacle's slots (`obstacle_{k}_{name}`).
    pub obstacle: Vec<Slot>,
    /// Every slot's name under the settings the schema was made for.
    pub names: Vec<String>,
}

/// The whole contract.
#[derive(Debug, Clone, Serialize)]
pub struct Schema {
    /// What an action of ±1 commands, for the settings the schema was made for.
    pub action: String,
    pub observation: Observation,
    pub reward: Vec<Term>,
    /// The keys of `info["episode_metrics"]`.
    pub episode_metrics: Vec<String>,
    /// The keys of each of its `encounters` (and of `World.encounters()`).
    pub encounter: Vec<String>,
    pub end_reasons: Vec<&'static str>,
    pub planners: Vec<&'static str>,
    /// The random family's kinds of target ship, in the order of its `encounter_weights`.
    pub target_kinds: Vec<&'static str>,
    /// The vector environment's autoreset modes (the values of Gymnasium's `AutoresetMode`).
    pub autoreset_modes: Vec<&'static str>,
    /// The most control steps of the ASV's recent track a render or a trail holds.
    pub trail_length: usize,
    /// The vessel models' parameters a scenario may set (`asv.dynamics`) and the random family
    /// draw (`asv_dynamics`).
    pub vessel_parameters: Vec<Parameter>,
}

/// The contract under `config`.
pub fn schema(config: &TaskConfig) -> Schema {
    let weights = RewardWeights::default().values();
    let keys = |v: serde_json::Value| -> Vec<String> {
        v.as_object().map(|m| m.keys().cloned().collect()).unwrap_or_default()
    };
    let d_0 = ApfParams::default().d_0;
    let encounter = EncounterOutcome::new(Thing::Obstacle(0), &EncounterRecord::new(d_0), d_0);
    Schema {
        action: format!(
            "one number in [−1, 1] (clipped): the commanded heading is ψ + a · {}°, held for one control period",
            config.max_turn_deg
        ),
        observation: Observation {
            bound: OBS_BOUND,
            own: OWN.to_vec(),
            ray: RAY,
            obstacle: OBSTACLE.to_vec(),
            names: observation_names(config),
        },
        reward: (0..REWARD_TERMS.len())
            .map(|k| Term {
                name: REWARD_TERMS[k],
                default_weight: weights[k],
                doc: REWARD_DOCS[k],
            })
            .collect(),
        episode_metrics: keys(serde_json::to_value(EpisodeMetrics::default()).unwrap_or_default()),
        encounter: keys(serde_json::to_value(encounter).unwrap_or_default()),
        end_reasons: EndReason::NAMES.to_vec(),
        planners: Method::ALL.iter().map(|m| m.name()).collect(),
        target_kinds: TargetKind::ALL.iter().map(|k| k.name()).collect(),
        autoreset_modes: Autoreset::ALL.iter().map(|m| m.name()).collect(),
        trail_length: TRAIL,
        vessel_parameters: PARAMETERS.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schema_names_every_slot_and_term_the_task_has() {
        let config = TaskConfig::default();
        let s = schema(&config);
        assert_eq!(s.observation.names.len(), config.observation_size());
        assert_eq!(s.reward.len(), RewardWeights::default().values().len());
        assert!(
            s.episode_metrics.iter().any(|k| k == "end_reason"),
            "{:?}",
            s.episode_metrics
        );
    }
}
