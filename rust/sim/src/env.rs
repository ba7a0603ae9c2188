//! The reinforcement-learning task on a world: actions, observations, rewards, endings and
//! episode metrics. The Gymnasium environment of the Python package is a thin view of this, and
//! a batch of environments is a batch of these, so a single environment and a vector of them
//! compute the same numbers by construction.
//!
//! **Action**: one number `a` in [−1, 1] (values outside are clipped): the commanded heading is
//! `ψ + a · max_turn`, held by the autopilot for one control period.
//!
//! **Observation** (f32, layout from [`Task::observation_names`], every slot clipped to
//! ±[`OBS_BOUND`]):
//!
//! | slots | name | meaning | scale |
//! |---|---|---|---|
//! | 0 | `surge` | surge speed through the water | / 5 m/s |
//! | 1 | `sway` | sway speed | / 2 m/s |
//! | 2 | `yaw_rate` | yaw rate | / 10°/s |
//! | 3, 4 | `heading_error_sin`, `_cos` | heading relative to the river tangent | sin, cos |
//! | 5 | `offset` | lateral offset from the lane, positive to port | / local half-width |
//! | 6, 7 | `bank_left`, `bank_right` | closest-point distance to the port / starboard bank | / 100 m |
//! | 8 | `bank_rate` | rate of `bank_left − bank_right` | / 5 m/s |
//! | 9, 10 | `current_surge`, `current_sway` | water velocity in the body frame | / 2 m/s |
//! | 11 | `progress` | station along the reach | / reach length |
//! | 12 | `last_action` | the previous action | as is |
//! | 13 … | `ray_i` | rangefinder rays from starboard to port, to banks and obstacles | / ray range |
//! | then 6 per obstacle | `obstacle_k_*` | the k-th nearest obstacle or ship within sensor range: `x` ahead, `y` to port, relative velocity `vx`, `vy` in the body frame, `radius`, `present` | / sensor range, / 5 m/s, / 10 m, 0 or 1 |
//!
//! **Reward** per control step, each term with its weight from [`RewardWeights`]:
//! `progress` (+ stations gained / the distance the ASV sails in a step at its set speed),
//! `centre` (− squared lane offset over the half-width, at most 1), `smooth` (− squared change of
//! action), `collision` (− once, on hitting an obstacle, a ship or a bank), `near_miss` (− per
//! step and per obstacle closer than the planner's `d_0`), `colreg` (− once per rule verdict
//! broken — Rules 14, 13, 17, 15 and 2(b), as [`crate::colreg::Verdicts`] judges them for the
//! benchmark — charged when the encounter is over or the episode ends), `rule_8` (− once per
//! encounter where the ASV had to act, by what its graded Rule 8 score falls short of 1),
//! `rule_9` (− per free step, by what its graded Rule 9 score falls short of 1; `centre` is not
//! charged on those steps while `rule_9` is weighted) and `stand_on` (− per step off the
//! track while the ASV must stand on).
//!
//! **Endings**: collision, grounding and the end of the reach *terminate*; the step limit, the
//! scenario's time limit and a target ship hitting an obstacle (when the scenario ends on it)
//! *truncate*.

use crate::colreg::record::StandOn;
use crate::colreg::verdicts::rule_9_score;
use crate::colreg::{Encounter, EncounterRecord, STAND_ON_TOLERANCE, Side, Verdicts};
use crate::error::{Error, Result, non_negative, positive, within};
use crate::geom::{Vec2, deg, wrap_angle};
use crate::planners::{Method, ObstacleView};
use crate::river::River;
use crate::scenario::{RandomParams, Scenario};
use crate::sensors::{Rangefinder, measure_banks};
use crate::world::{Contacts, EndReason, Thing, World, reserve_total};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::sync::Arc;

/// Time after its CPA at which an encounter is over, when the obstacle is also out of range, s.
const ENCOUNTER_OVER: f64 = 10.0;

/// Control steps of recent track kept for rendering.
const TRAIL: usize = 600;

/// Number of observation slots before the rays.
pub const OWN_SLOTS: usize = 15;
/// Observation slots per nearest obstacle.
pub const OBSTACLE_SLOTS: usize = 6;
/// Every observation slot is clipped to [−OBS_BOUND, OBS_BOUND] (the scaled values stay within
/// [−2, 2] in any sensible river; the clip only bounds the space).
pub const OBS_BOUND: f32 = 10.0;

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

/// Settings of the task (everything but the scenario).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskConfig {
    /// Heading change commanded by an action of ±1, degrees.
    pub max_turn_deg: f64,
    /// Number of rangefinder rays (0 for none).
    pub rays: usize,
    /// Field of view of the ray fan, degrees, centred on the bow.
    pub ray_fov_deg: f64,
    /// Ray range, m.
    pub ray_range: f64,
    /// Number of nearest obstacles observed.
    pub nearest: usize,
    /// Range within which obstacles are observed, m (gap between hulls).
    pub sensor_range: f64,
    /// Control steps before the episode is truncated.
    pub max_steps: u32,
    pub reward: RewardWeights,
}

impl Default for TaskConfig {
    fn default() -> Self {
        TaskConfig {
            max_turn_deg: 10.0,
            rays: 9,
            ray_fov_deg: 180.0,
            ray_range: 100.0,
            nearest: 4,
            sensor_range: 150.0,
            max_steps: 1000,
            reward: RewardWeights::default(),
        }
    }
}

impl TaskConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        positive("max_turn_deg", self.max_turn_deg)?;
        if self.max_turn_deg > 180.0 {
            return Err(Error::invalid("max_turn_deg", self.max_turn_deg, "must be at most 180"));
        }
        if self.rays > 256 {
            return Err(Error::invalid("rays", self.rays, "must be at most 256"));
        }
        if self.nearest > 64 {
            return Err(Error::invalid("nearest", self.nearest, "must be at most 64"));
        }
        non_negative("ray_fov_deg", self.ray_fov_deg)?;
        if self.ray_fov_deg > 360.0 {
            return Err(Error::invalid("ray_fov_deg", self.ray_fov_deg, "must be at most 360"));
        }
        positive("ray_range", self.ray_range)?;
        positive("sensor_range", self.sensor_range)?;
        if self.max_steps == 0 {
            return Err(Error::invalid("max_steps", self.max_steps, "must be at least 1"));
        }
        for (name, w) in self.reward.named() {
            within(format_args!("reward.{name}"), w, -MAX_REWARD_WEIGHT, MAX_REWARD_WEIGHT)?;
        }
        Ok(())
    }

    /// Length of the observation vector.
    pub fn observation_size(&self) -> usize {
        OWN_SLOTS + self.rays + OBSTACLE_SLOTS * self.nearest
    }

    fn rangefinder(&self) -> Rangefinder {
        Rangefinder {
            count: self.rays,
            fov: deg(self.ray_fov_deg),
            range: self.ray_range,
        }
    }
}

/// Where episodes come from.
#[derive(Debug, Clone)]
pub enum Episodes {
    /// The same scenario every episode, its river built once.
    Fixed { scenario: Box<Scenario>, river: Arc<River> },
    /// A seeded draw from the random family each episode, rivers from a pool built once.
    Random {
        params: Box<RandomParams>,
        /// The rivers with their generator seeds (`None` for a fixed river).
        pool: Vec<(Option<u64>, Arc<River>)>,
    },
}

impl Episodes {
    /// A fixed scenario.
    pub fn fixed(scenario: Scenario) -> Result<Episodes> {
        scenario.validate()?;
        let river = Arc::new(scenario.river.build()?);
        // Build once now so a bad placement fails here, not at the first reset.
        scenario.build_on(river.clone())?;
        Ok(Episodes::Fixed {
            scenario: Box::new(scenario),
            river,
        })
    }

    /// The random family.
    pub fn random(params: RandomParams) -> Result<Episodes> {
        let pool = params.river_pool()?;
        Ok(Episodes::Random {
            params: Box::new(params),
            pool,
        })
    }

    /// The next episode's world, and the generator seed of its river when it was drawn from a
    /// procedural pool.
    fn draw(&self, rng: &mut Pcg64Mcg) -> Result<(World, Option<u64>)> {
        match self {
            Episodes::Fixed { scenario, river } => Ok((scenario.build_on(river.clone())?, None)),
            Episodes::Random { params, pool } => {
                let (k, scenario) = params.draw(pool, rng)?;
                let (seed, river) = &pool[k];
                Ok((scenario.build_on(river.clone())?, *seed))
            }
        }
    }

    /// [`Episodes::draw`] into `world`, reusing its buffers, those of `contacts` for placing the
    /// obstacles and ships and, for the random family, those of `drawn` for the scenario drawn;
    /// returns the river's generator seed. With room for [`Episodes::capacity`] in all three, it
    /// allocates nothing. On an error the world is as it was.
    fn draw_into(
        &self,
        rng: &mut Pcg64Mcg,
        drawn: &mut Scenario,
        contacts: &mut Contacts,
        world: &mut World,
    ) -> Result<Option<u64>> {
        match self {
            Episodes::Fixed { scenario, river } => {
                scenario.build_into(river.clone(), world, contacts)?;
                Ok(None)
            }
            Episodes::Random { params, pool } => {
                let k = params.draw_into(pool, rng, drawn)?;
                let (seed, river) = &pool[k];
                drawn.build_into(river.clone(), world, contacts)?;
                Ok(*seed)
            }
        }
    }

    /// The most static obstacles and the most target ships one episode can hold.
    pub fn capacity(&self) -> (usize, usize) {
        match self {
            Episodes::Fixed { scenario, .. } => (scenario.obstacles.len(), scenario.targets.len()),
            Episodes::Random { params, .. } => (params.static_obstacles[1], params.targets[1]),
        }
    }
}

/// Per-obstacle outcome of an episode. Serialised (and so seen from Python) as a record with
/// keys `kind` (`static` or `target`), `index`, `obstacle` (a label), `encounter`, `decided`,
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
    /// `None` when there were none.
    pub rule_9: Option<f64>,
    pub encounters: Vec<EncounterOutcome>,
}

/// The outcome of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResult {
    pub reward: f64,
    pub terms: RewardTerms,
    pub terminated: bool,
    pub truncated: bool,
}

/// One environment: the episodes, the current world and the reward bookkeeping.
#[derive(Debug)]
pub struct Task {
    config: TaskConfig,
    episodes: Episodes,
    rng: Pcg64Mcg,
    world: World,
    /// Where the next episode's obstacles and ships are placed before they are swapped into
    /// the world, so that a reset that fails leaves the world whole (boxed, as `drawn`: only a
    /// reset reads it).
    contacts: Box<Contacts>,
    /// The random family's last drawn scenario, kept for its lists (boxed: a step never reads
    /// it, and it stays out of the batch's array of tasks).
    drawn: Box<Scenario>,
    river_seed: Option<u64>,
    steps: u32,
    last_action: f64,
    start_station: f64,
    last_station: f64,
    /// Per encounter, the COLREGs and Rule 8 terms charged for it so far.
    charged: Vec<Option<(f64, f64)>>,
    sum_sq_offset: f64,
    near_miss_steps: u32,
    episode_return: f64,
    done: bool,
    /// The episode was truncated by `max_steps`.
    step_limit: bool,
    /// Control steps free for Rule 9 (not evading, not standing on).
    free_steps: u32,
    /// Sum of the free steps' graded Rule 9 scores.
    rule_9_sum: f64,
    // Scratch buffers of `observe`, kept so that stepping allocates nothing.
    circles: Vec<(Vec2, f64)>,
    rays: Vec<f64>,
    views: Vec<ObstacleView>,
    order: Vec<(f64, usize)>,
    trail: VecDeque<Vec2>,
}

/// The same state, with every buffer sized again as [`Task::new`] sizes it.
impl Clone for Task {
    fn clone(&self) -> Task {
        let mut t = Task {
            config: self.config,
            episodes: self.episodes.clone(),
            rng: self.rng.clone(),
            world: self.world.clone(),
            contacts: self.contacts.clone(),
            drawn: self.drawn.clone(),
            river_seed: self.river_seed,
            steps: self.steps,
            last_action: self.last_action,
            start_station: self.start_station,
            last_station: self.last_station,
            charged: self.charged.clone(),
            sum_sq_offset: self.sum_sq_offset,
            near_miss_steps: self.near_miss_steps,
            episode_return: self.episode_return,
            done: self.done,
            step_limit: self.step_limit,
            free_steps: self.free_steps,
            rule_9_sum: self.rule_9_sum,
            circles: self.circles.clone(),
            rays: self.rays.clone(),
            views: self.views.clone(),
            order: self.order.clone(),
            trail: self.trail.clone(),
        };
        t.reserve_buffers();
        t
    }
}

impl Task {
    /// A task over `episodes`, seeded with `seed` (further resets continue its stream).
    pub fn new(config: TaskConfig, episodes: Episodes, seed: u64) -> Result<Task> {
        config.validate()?;
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let (world, river_seed) = episodes.draw(&mut rng)?;
        let mut t = Task {
            config,
            episodes,
            rng,
            world,
            contacts: Box::default(),
            drawn: Box::default(),
            river_seed,
            steps: 0,
            last_action: 0.0,
            start_station: 0.0,
            last_station: 0.0,
            charged: Vec::new(),
            sum_sq_offset: 0.0,
            near_miss_steps: 0,
            episode_return: 0.0,
            done: false,
            step_limit: false,
            free_steps: 0,
            rule_9_sum: 0.0,
            circles: Vec::new(),
            rays: vec![0.0; config.rays],
            views: Vec::new(),
            order: Vec::new(),
            trail: VecDeque::new(),
        };
        t.reserve_buffers();
        t.begin_episode();
        Ok(t)
    }

    /// Sizes every buffer for the largest episode the task's family can draw, so that neither a
    /// step nor a reset allocates (a `Vec`'s clone keeps its contents but not its spare room,
    /// so a clone of a task does this again).
    fn reserve_buffers(&mut self) {
        let (obstacles, targets) = self.episodes.capacity();
        let things = obstacles + targets;
        self.world.reserve(obstacles, targets);
        self.contacts.reserve(obstacles, targets);
        reserve_total(&mut self.drawn.obstacles, obstacles);
        reserve_total(&mut self.drawn.targets, targets);
        reserve_total(&mut self.charged, things);
        reserve_total(&mut self.circles, things);
        reserve_total(&mut self.views, things);
        reserve_total(&mut self.order, things);
        self.trail.reserve(TRAIL.saturating_sub(self.trail.len()));
    }

    pub fn config(&self) -> &TaskConfig {
        &self.config
    }
    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn done(&self) -> bool {
        self.done
    }
    pub fn observation_size(&self) -> usize {
        self.config.observation_size()
    }

    fn begin_episode(&mut self) {
        self.steps = 0;
        self.last_action = 0.0;
        let s = self.world.asv_probe().frame.s;
        self.start_station = s;
        self.last_station = s;
        self.charged.clear();
        self.charged
            .resize(self.world.obstacles().len() + self.world.targets().len(), None);
        self.sum_sq_offset = 0.0;
        self.near_miss_steps = 0;
        self.episode_return = 0.0;
        self.done = false;
        self.step_limit = false;
        self.free_steps = 0;
        self.rule_9_sum = 0.0;
        self.trail.clear();
        self.trail.push_back(self.world.asv().state.position());
    }

    /// The ASV's recent positions, one per control step, oldest first.
    pub fn trail(&self) -> &VecDeque<Vec2> {
        &self.trail
    }

    /// Starts a new episode; with `Some(seed)` the generator is reseeded first. The episode is
    /// drawn and built into the world in place, reusing every buffer (a reset allocates
    /// nothing); its obstacles and ships are placed aside first, so that on an error the world
    /// stays as it was.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<()> {
        if let Some(s) = seed {
            self.rng = Pcg64Mcg::seed_from_u64(s);
        }
        self.river_seed =
            self.episodes
                .draw_into(&mut self.rng, &mut self.drawn, &mut self.contacts, &mut self.world)?;
        self.begin_episode();
        Ok(())
    }

    /// The action `method` would take now, in [−1, 1].
    pub fn expert_action(&mut self, method: Method) -> f64 {
        let d = self.world.expert_with(method, &mut self.views);
        (d.turn / deg(self.config.max_turn_deg)).clamp(-1.0, 1.0)
    }

    /// Advances one control period under `action` (clipped to [−1, 1]).
    pub fn step(&mut self, action: f64) -> Result<StepResult> {
        if !action.is_finite() {
            return Err(Error::invalid("action", action, "must be a finite number"));
        }
        if self.done {
            return Err(Error::invalid("step", "after the episode ended", "call reset() first"));
        }
        let a = action.clamp(-1.0, 1.0);
        let psi = self.world.asv().state.psi;
        let end = self.world.step(psi + a * deg(self.config.max_turn_deg))?;
        self.steps += 1;
        if self.trail.len() == TRAIL {
            self.trail.pop_front();
        }
        self.trail.push_back(self.world.asv().state.position());

        let w = self.config.reward;
        let asv = *self.world.asv();
        let f = self.world.asv_probe().frame;
        let lane_offset = f.offset - self.world.asv_lane();
        let half = if lane_offset >= 0.0 { f.half_left } else { f.half_right };
        self.sum_sq_offset += lane_offset * lane_offset;
        let sailed = asv.speed.max(0.1) * self.world.sim().control_dt;
        let mut terms = RewardTerms {
            progress: w.progress * (f.s - self.last_station) / sailed,
            smooth: -w.smooth * (a - self.last_action).powi(2),
            ..RewardTerms::zero()
        };
        let centre = -w.centre * (lane_offset / half).powi(2).min(1.0);
        self.last_station = f.s;
        self.last_action = a;
        // Rules 15 and 17, step by step: while the ASV must stand on, each step it is more than
        // the stand-on tolerance off the track it must hold is charged (the verdict, at the
        // encounter's end, is the colreg term's).
        let stand_on = self.world.stand_on_track();
        if stand_on.is_some_and(|track| (f.offset - track).abs() > STAND_ON_TOLERANCE) {
            terms.stand_on = -w.stand_on;
        }
        // Rule 9 asks for the starboard limit where the ASV is free to choose: not while evading
        // (something within d_m), while an encounter requires it to act, nor while it must stand
        // on for a ship. Its graded score is
        // charged for what it falls short of 1; where it is weighted, the centre term, which
        // pulls towards the lane, is not charged on those steps (the two would contradict).
        if !self.world.evading() && !self.world.acting() && stand_on.is_none() {
            let along = self.world.asv_velocity().dot(f.tangent);
            let score = rule_9_score(&f, along, asv.radius);
            self.free_steps += 1;
            self.rule_9_sum += score;
            terms.rule_9 = -w.rule_9 * (1.0 - score);
            if w.rule_9 == 0.0 {
                terms.centre = centre;
            }
        } else {
            terms.centre = centre;
        }

        let d_0 = self.world.planner_params().d_0;
        let p = asv.state.position();
        let gaps = self
            .world
            .obstacles()
            .iter()
            .map(|o| (o.position - p).length() - o.radius)
            .chain(
                self.world
                    .present_targets()
                    .map(|(_, t)| (t.vessel.state.position() - p).length() - t.vessel.radius),
            );
        let near = gaps.filter(|g| g - asv.radius < d_0).count() as u32;
        self.near_miss_steps += near;
        terms.near_miss = -w.near_miss * near as f64;

        let (terminated, mut truncated) = match end {
            Some(EndReason::Grounding | EndReason::Collision(_) | EndReason::LeftUpstream) => {
                terms.collision = -w.collision;
                (true, false)
            }
            Some(EndReason::EndOfReach) => (true, false),
            Some(EndReason::TimeLimit | EndReason::StepLimit | EndReason::TargetCollision { .. }) => (false, true),
            None => (false, false),
        };
        if !terminated && !truncated && self.steps >= self.config.max_steps {
            truncated = true;
            self.step_limit = true;
        }
        self.done = terminated || truncated;
        // The COLREGs term charges each rule verdict the benchmark scores as broken, once, when
        // the encounter is over (past its CPA and out of the planner's range) or the episode
        // ends. A passage that was the only safe one (Rule 2(b)) is kept, so never charged.
        // The Rule 8 term charges, at the same time, an encounter where the ASV had to act, with
        // a risk of collision, for what its Rule 8 score falls short of 1: in full where it did
        // not act, or not lawfully ([`Verdicts::rule_8`]).
        // A verdict revised after it was charged (a gap that closes again after the CPA seemed
        // passed) is charged again at the episode's end for the difference, so that an
        // episode's terms sum to what its final verdicts say.
        let now = self.world.time();
        for (k, rec) in self.world.records().iter().enumerate() {
            let over = rec.complete() && now - rec.cpa_time >= ENCOUNTER_OVER && !rec.in_influence;
            if rec.decided_at.is_none() || !(over || self.done) || self.charged[k].is_some() && !self.done {
                continue;
            }
            let v = rec.verdicts(d_0);
            let broken = [v.rule_14, v.rule_13, v.rule_17, v.rule_15, v.rule_2b]
                .iter()
                .filter(|x| **x == Some(false))
                .count();
            let colreg = -w.colreg * broken as f64;
            let rule_8 = v.rule_8.map_or(0.0, |score| -w.rule_8 * (1.0 - score));
            let (colreg_before, rule_8_before) = self.charged[k].unwrap_or((0.0, 0.0));
            terms.colreg += colreg - colreg_before;
            terms.rule_8 += rule_8 - rule_8_before;
            self.charged[k] = Some((colreg, rule_8));
        }
        let reward = terms.total();
        self.episode_return += reward;
        Ok(StepResult {
            reward,
            terms,
            terminated,
            truncated,
        })
    }

    /// Names of the observation slots, in order.
    pub fn observation_names(&self) -> Vec<String> {
        let own = [
            "surge",
            "sway",
            "yaw_rate",
            "heading_error_sin",
            "heading_error_cos",
            "offset",
            "bank_left",
            "bank_right",
            "bank_rate",
            "current_surge",
            "current_sway",
            "progress",
            "last_action",
            "stand_on",
            "stand_on_drift",
        ];
        let mut names: Vec<String> = own.iter().map(|s| s.to_string()).collect();
        names.extend((0..self.config.rays).map(|i| format!("ray_{i}")));
        for k in 0..self.config.nearest {
            for f in ["x", "y", "vx", "vy", "radius", "present"] {
                names.push(format!("obstacle_{k}_{f}"));
            }
        }
        names
    }

    /// Writes the observation into `out` (length [`Task::observation_size`]).
    pub fn observe(&mut self, out: &mut [f32]) {
        debug_assert_eq!(out.len(), self.observation_size());
        let world = &self.world;
        let river = world.river();
        let asv = world.asv();
        let st = asv.state;
        let p = st.position();
        let probe = world.asv_probe();
        let f = probe.frame;
        let vel = world.asv_velocity();
        let banks = measure_banks(river, probe, st.psi, vel, true, world.sim().bank_sensor);
        let lane_offset = f.offset - world.asv_lane();
        let half = if lane_offset >= 0.0 { f.half_left } else { f.half_right };
        let err = wrap_angle(st.psi - f.tangent_heading);
        // The same cosine and sine as the velocity's, so that still water reads exactly zero.
        let current = world.asv_velocity() - asv.ground_velocity(Vec2::ZERO);
        let bearing = asv.bearing();
        let (sn, cs) = (bearing.sin(), bearing.cos());
        let to_body = |v: Vec2| Vec2::new(v.x * cs + v.y * sn, -v.x * sn + v.y * cs);
        let c_body = to_body(current);
        let stand_on = world.stand_on_track();
        let own = [
            st.u / 5.0,
            st.v / 2.0,
            st.r / deg(10.0),
            err.sin(),
            err.cos(),
            (lane_offset / half).clamp(-2.0, 2.0),
            banks.left / 100.0,
            banks.right / 100.0,
            banks.rate / 5.0,
            c_body.x / 2.0,
            c_body.y / 2.0,
            f.s / river.length(),
            self.last_action,
            // Rules 15 and 17: whether the ASV must stand on now, and how far it has drifted
            // from the track it must hold, in stand-on tolerances.
            if stand_on.is_some() { 1.0 } else { 0.0 },
            stand_on.map_or(0.0, |track| ((f.offset - track) / STAND_ON_TOLERANCE).clamp(-2.0, 2.0)),
        ];
        for (o, v) in out.iter_mut().zip(own) {
            *o = v as f32;
        }

        self.circles.clear();
        self.circles
            .extend(world.obstacles().iter().map(|o| (o.position, o.radius)));
        self.circles.extend(
            world
                .present_targets()
                .map(|(_, t)| (t.vessel.state.position(), t.vessel.radius)),
        );
        let finder = self.config.rangefinder();
        finder.scan(river, p, st.psi, &self.circles, &mut self.rays);
        for (o, d) in out[OWN_SLOTS..].iter_mut().zip(&self.rays) {
            *o = (d / finder.range) as f32;
        }

        let base = OWN_SLOTS + self.config.rays;
        out[base..].fill(0.0);
        world.obstacle_views_into(&mut self.views);
        self.order.clear();
        self.order.extend(
            self.views
                .iter()
                .enumerate()
                .map(|(i, v)| ((v.position - p).length() - v.radius - asv.radius, i))
                .filter(|(gap, _)| *gap <= self.config.sensor_range),
        );
        self.order
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (slot, (_, i)) in self.order.iter().take(self.config.nearest).enumerate() {
            let v = self.views[*i];
            let rel = to_body(v.position - p);
            let rel_v = to_body(v.velocity - vel);
            let o = &mut out[base + slot * OBSTACLE_SLOTS..base + (slot + 1) * OBSTACLE_SLOTS];
            let r = self.config.sensor_range;
            o.copy_from_slice(&[
                (rel.x / r) as f32,
                (rel.y / r) as f32,
                (rel_v.x / 5.0) as f32,
                (rel_v.y / 5.0) as f32,
                (v.radius / 10.0) as f32,
                1.0,
            ]);
        }
        for o in out.iter_mut() {
            *o = o.clamp(-OBS_BOUND, OBS_BOUND);
        }
    }

    /// Metrics of the current episode so far.
    pub fn metrics(&self) -> EpisodeMetrics {
        let mut m = EpisodeMetrics::default();
        self.metrics_into(&mut m);
        m
    }

    /// [`Task::metrics`] into `out`, reusing its list of encounters.
    pub fn metrics_into(&self, out: &mut EpisodeMetrics) {
        let end = self.world.end().or(self.step_limit.then_some(EndReason::StepLimit));
        let len = self.world.river().length();
        let s = self.last_station;
        let d_0 = self.world.planner_params().d_0;
        let mut encounters = std::mem::take(&mut out.encounters);
        encounters.clear();
        encounters.extend(
            self.world
                .things()
                .zip(self.world.records())
                .map(|(thing, r)| EncounterOutcome::new(thing, r, d_0)),
        );
        *out = EpisodeMetrics {
            end_reason: end,
            is_success: end == Some(EndReason::EndOfReach),
            river_seed: self.river_seed,
            collision: matches!(end, Some(EndReason::Collision(_))),
            grounding: matches!(end, Some(EndReason::Grounding)),
            steps: self.steps,
            time: self.world.time(),
            episode_return: self.episode_return,
            progress: ((s - self.start_station) / (len - self.start_station).max(1e-9)).clamp(0.0, 1.0),
            rms_offset: if self.steps > 0 {
                (self.sum_sq_offset / self.steps as f64).sqrt()
            } else {
                0.0
            },
            near_miss_steps: self.near_miss_steps,
            rule_9: (self.free_steps > 0).then(|| self.rule_9_sum / self.free_steps as f64),
            encounters,
        };
    }

    /// The most obstacles and ships one of this task's episodes can hold.
    pub fn max_things(&self) -> usize {
        let (obstacles, targets) = self.episodes.capacity();
        obstacles + targets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_task(name: &str) -> Task {
        Task::new(
            TaskConfig::default(),
            Episodes::fixed(Scenario::builtin(name).unwrap()).unwrap(),
            0,
        )
        .unwrap()
    }

    #[test]
    fn expert_through_the_task_matches_the_world_run() {
        let mut task = paper_task("paper-head-on");
        while !task.done() {
            let a = task.expert_action(Method::ColregApf);
            task.step(a).unwrap();
        }
        let mut world = Scenario::builtin("paper-head-on").unwrap().build().unwrap();
        world.run(Method::ColregApf).unwrap();
        // The expert's turn is at most max_turn, so the action is exact and the runs agree.
        assert_eq!(task.world().asv().state, world.asv().state);
        let m = task.metrics();
        assert!(m.encounters.iter().all(|e| e.evaded_to == Side::Starboard));
        assert!(!m.collision && m.progress > 0.3);
    }

    #[test]
    fn random_episodes_are_seeded() {
        let mk = || {
            Task::new(
                TaskConfig::default(),
                Episodes::random(RandomParams::default()).unwrap(),
                7,
            )
            .unwrap()
        };
        let (mut a, mut b) = (mk(), mk());
        let mut oa = vec![0.0f32; a.observation_size()];
        let mut ob = oa.clone();
        for ep in 0..5 {
            a.reset(Some(ep)).unwrap();
            b.reset(Some(ep)).unwrap();
            for _ in 0..20 {
                if a.done() {
                    break;
                }
                let ra = a.step(0.3).unwrap();
                let rb = b.step(0.3).unwrap();
                a.observe(&mut oa);
                b.observe(&mut ob);
                assert_eq!(oa, ob);
                assert_eq!(ra, rb);
            }
        }
    }

    #[test]
    fn a_reset_builds_the_world_a_fresh_build_would() {
        // A fixed scenario that records its trajectory, each episode run aground first (an early
        // end, with an event logged).
        let mut scenario = Scenario::builtin("paper-head-on").unwrap();
        scenario.sim.record = true;
        let fixed = Episodes::fixed(scenario.clone()).unwrap();
        let mut task = Task::new(TaskConfig::default(), fixed, 0).unwrap();
        for _ in 0..3 {
            // Turn 90° to port, then straight on into the bank.
            while !task.done() {
                task.step(if task.steps < 9 { 1.0 } else { 0.0 }).unwrap();
            }
            assert!(task.metrics().grounding && !task.world().events().is_empty());
            task.reset(None).unwrap();
            let fresh = scenario.build().unwrap();
            assert_eq!(format!("{:?}", task.world()), format!("{fresh:?}"));
        }

        let episodes = Episodes::random(RandomParams::default()).unwrap();
        // A copy, so that its buffers are the ones a clone sized.
        let mut task = Task::new(TaskConfig::default(), episodes.clone(), 1).unwrap().clone();
        for ep in 0..12 {
            // Part of an episode first, so that the reused buffers hold another episode's state.
            for _ in 0..25 {
                if task.done() {
                    break;
                }
                task.step(0.4).unwrap();
            }
            task.reset(Some(ep)).unwrap();
            let (fresh, seed) = episodes.draw(&mut Pcg64Mcg::seed_from_u64(ep)).unwrap();
            // The whole state, every list included (capacities aside), on the same pool river.
            assert_eq!(format!("{:?}", task.world()), format!("{fresh:?}"), "episode {ep}");
            assert!(Arc::ptr_eq(task.world().river(), fresh.river()));
            assert_eq!(task.river_seed, seed);
        }
    }

    #[test]
    fn collision_is_penalised_and_terminal() {
        let mut task = paper_task("paper-overtaking");
        // Turn 90° to port, then straight on into the bank.
        let mut last = None;
        while !task.done() {
            last = Some(task.step(if task.steps < 9 { 1.0 } else { 0.0 }).unwrap());
        }
        let r = last.unwrap();
        assert!(r.terminated && !r.truncated);
        assert_eq!(r.terms.collision, -RewardWeights::default().collision);
        assert!(task.metrics().grounding);
        assert!(task.step(0.0).is_err());
    }
}
