//! What an episode did: per-encounter outcomes and the episode's metrics.

use crate::colreg::record::StandOn;
use crate::colreg::{Encounter, EncounterRecord, Side, Verdicts};
use crate::world::{EndReason, Thing};
use serde::Serialize;

use super::Task;
use super::tally::Tally;
use crate::world::World;

/// Per-obstacle outcome of an episode. Serialised (and so seen from Python) as a record with
/// keys `kind` (`static`, `target`, or `asv` seen from another agent), `index`, `obstacle` (a label), `encounter`, `decided`,
/// `decided_at_s`, `complete`, `cut_off`, `risk`, `made_risk`, `entered_influence`, `entered_at_s`,
/// `evaded_to`, `min_distance_m`, `cpa_time_s`, `starboard_blocked`, the rule verdicts of
/// [`Verdicts`] (`rule_14`, `rule_13`, `rule_17`, `rule_15`, `rule_2b`, `rule_8`, `fault`,
/// `action_lead_s`), and for a stand-on encounter `may_act_at_s` and `extremis_at_s` (Rule 17's
/// phases) and `duty_conflict` (it departed while another encounter required it to act); `null`
/// otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncounterOutcome {
    pub thing: Thing,
    pub encounter: Encounter,
    /// When the encounter was decided (see [`crate::colreg`]), s; `None`: it never was.
    pub decided_at: Option<f64>,
    pub starboard_blocked: bool,
    /// In a crossing: the target came from the ASV's starboard side, so the ASV gives way.
    pub give_way: bool,
    /// In a crossing: the ASV passed astern of the target at the CPA.
    pub astern_at_cpa: bool,
    /// Decided and its CPA passed (or a collision with it, or cut off by the ASV's own
    /// collision or grounding): the verdicts are final.
    pub complete: bool,
    /// Cut off by the ASV's own collision or grounding before its CPA.
    pub cut_off: bool,
    /// A risk of collision on the intended tracks (the entry criterion of Rules 8 and 14).
    pub risk: bool,
    /// A close-quarters situation of the ASV's own making (see [`EncounterRecord::made_risk`]).
    pub made_risk: bool,
    /// The Rule 17 phases, where the ASV was the stand-on vessel.
    pub stand_on: Option<StandOn>,
    pub verdicts: Verdicts,
    /// When the ASV entered the planner's influence range of this obstacle, s.
    pub entered_at: Option<f64>,
    pub evaded_to: Side,
    pub min_distance: f64,
    pub cpa_time: f64,
}

impl EncounterOutcome {
    /// The outcome so far of the encounter recorded in `r`, judged with the safety gap `d_0`.
    pub fn new(thing: Thing, r: &EncounterRecord, d_0: f64) -> Self {
        EncounterOutcome {
            thing,
            encounter: r.encounter_type(),
            decided_at: r.decided_at,
            starboard_blocked: r.starboard_blocked,
            give_way: r.give_way,
            astern_at_cpa: r.astern_at_cpa(),
            complete: r.complete(),
            cut_off: r.cut_off,
            risk: r.risk,
            made_risk: r.made_risk,
            stand_on: r.stand_on_role().then_some(r.stand_on),
            verdicts: r.verdicts(d_0),
            entered_at: r.entered_at,
            evaded_to: r.evaded_to(),
            min_distance: r.min_distance,
            cpa_time: r.cpa_time,
        }
    }

    /// Whether the ASV came within the planner's influence range.
    pub fn entered(&self) -> bool {
        self.entered_at.is_some()
    }
}

impl Serialize for EncounterOutcome {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let v = &self.verdicts;
        let mut m = s.serialize_struct("EncounterOutcome", 29)?;
        m.serialize_field("kind", self.thing.kind())?;
        m.serialize_field("index", &self.thing.index())?;
        m.serialize_field("obstacle", &self.thing.label())?;
        m.serialize_field("encounter", &self.encounter)?;
        m.serialize_field("decided", &self.decided_at.is_some())?;
        m.serialize_field("decided_at_s", &self.decided_at)?;
        m.serialize_field("complete", &self.complete)?;
        m.serialize_field("starboard_blocked", &self.starboard_blocked)?;
        let crossing = self.encounter == Encounter::Crossing;
        m.serialize_field("give_way", &crossing.then_some(self.give_way))?;
        m.serialize_field("astern_at_cpa", &crossing.then_some(self.astern_at_cpa))?;
        m.serialize_field("rule_14", &v.rule_14)?;
        m.serialize_field("rule_13", &v.rule_13)?;
        m.serialize_field("rule_17", &v.rule_17)?;
        m.serialize_field("rule_15", &v.rule_15)?;
        m.serialize_field("rule_2b", &v.rule_2b)?;
        m.serialize_field("rule_8", &v.rule_8)?;
        m.serialize_field("fault", &v.fault)?;
        m.serialize_field("action_lead_s", &v.action_lead)?;
        m.serialize_field("risk", &self.risk)?;
        m.serialize_field("made_risk", &self.made_risk)?;
        m.serialize_field("cut_off", &self.cut_off)?;
        m.serialize_field("may_act_at_s", &self.stand_on.and_then(|s| s.may_act_at))?;
        m.serialize_field("extremis_at_s", &self.stand_on.and_then(|s| s.extremis_at))?;
        m.serialize_field("duty_conflict", &self.stand_on.map(|s| s.conflict))?;
        m.serialize_field("entered_influence", &self.entered())?;
        m.serialize_field("entered_at_s", &self.entered_at)?;
        m.serialize_field("evaded_to", &self.evaded_to)?;
        m.serialize_field("min_distance_m", &self.min_distance)?;
        m.serialize_field("cpa_time_s", &self.cpa_time)?;
        m.end()
    }
}

/// Metrics of a finished (or running) episode, serialised with the key names shown in the
/// `serde` attributes (the names Python sees, documented in the README).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct EpisodeMetrics {
    /// Why the episode ended (`None` while it runs).
    pub end_reason: Option<EndReason>,
    /// The episode ended by reaching the end of the reach.
    pub is_success: bool,
    /// Generator seed of the episode's river (`None` for a fixed or loaded river): episodes on
    /// the same river are one cluster when intervals are computed.
    pub river_seed: Option<u64>,
    /// The ASV hit an obstacle or a ship.
    pub collision: bool,
    /// The ASV ran aground.
    pub grounding: bool,
    pub steps: u32,
    #[serde(rename = "time_s")]
    pub time: f64,
    #[serde(rename = "return")]
    pub episode_return: f64,
    /// Share of the reach from the start station to the end covered, in [0, 1].
    pub progress: f64,
    /// RMS lateral offset from the lane over the control steps, m.
    #[serde(rename = "rms_offset_m")]
    pub rms_offset: f64,
    /// Obstacle-steps with a gap below `d_0`.
    pub near_miss_steps: u32,
    /// Rule 9: the mean graded score ([`crate::colreg::verdicts::rule_9_score`]: nearness to the
    /// starboard limit) over the control steps where the ASV was free to choose its side (no
    /// obstacle or ship within the planner's influence range, no ship it must stand on for);
    /// 0 for an episode that ended aground; `None` when there were none (aground or not).
    pub rule_9: Option<f64>,
    pub encounters: Vec<EncounterOutcome>,
}

impl Task {
    /// Metrics of the current episode so far.
    pub fn metrics(&self) -> EpisodeMetrics {
        let mut m = EpisodeMetrics::default();
        self.metrics_into(&mut m);
        m
    }

    /// [`Task::metrics`] into `out`, reusing its list of encounters.
    pub(crate) fn metrics_into(&self, out: &mut EpisodeMetrics) {
        metrics_into(&self.world, 0, &self.tally, self.end_reason(), self.river_seed, out);
    }
}

/// Agent `own`'s metrics so far (0 the ASV; see [`World::agents`]) into `out`, reusing its list
/// of encounters: `tally` its counts, `end` how its part ended, `river_seed` the episode's
/// river's. Its progress is along its own direction of travel (a ferry's, along its route).
pub(super) fn metrics_into(
    world: &World,
    own: usize,
    tally: &Tally,
    end: Option<EndReason>,
    river_seed: Option<u64>,
    out: &mut EpisodeMetrics,
) {
    let len = world.river().length();
    let s = tally.last_station;
    let d_0 = world.planner_params().d_0;
    let mut encounters = std::mem::take(&mut out.encounters);
    encounters.clear();
    encounters.extend(
        world
            .things_of(own)
            .zip(world.records_of(own))
            .map(|(thing, r)| EncounterOutcome::new(thing, r, d_0)),
    );
    let progress = if let Some(route) = world.route(own) {
        (s - tally.start_station) / (route.length() - tally.start_station).max(1e-9)
    } else if world.downstream(own) {
        (s - tally.start_station) / (len - tally.start_station).max(1e-9)
    } else {
        (tally.start_station - s) / tally.start_station.max(1e-9)
    };
    *out = EpisodeMetrics {
        end_reason: end,
        is_success: end.is_some_and(EndReason::arrived),
        river_seed,
        collision: matches!(end, Some(EndReason::Collision(_))),
        grounding: matches!(end, Some(EndReason::Grounding)),
        steps: tally.steps,
        time: tally.end_time.unwrap_or_else(|| world.time()),
        episode_return: tally.episode_return,
        progress: progress.clamp(0.0, 1.0),
        rms_offset: if tally.steps > 0 {
            (tally.sum_sq_offset / tally.steps as f64).sqrt()
        } else {
            0.0
        },
        near_miss_steps: tally.near_miss_steps,
        // Rule 9 asks for the starboard limit "as is safe": an episode that ends aground
        // kept no part of it.
        rule_9: (tally.free_steps > 0).then(|| {
            if end == Some(EndReason::Grounding) {
                0.0
            } else {
                tally.rule_9_sum / tally.free_steps as f64
            }
        }),
        encounters,
    };
}
