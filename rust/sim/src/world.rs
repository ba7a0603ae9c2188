//! One episode: the river, the ASV, obstacles and target ships, stepped one control period at a
//! time.
//!
//! [`World::step`] takes the ASV's commanded heading, holds it for `control_dt` seconds and
//! integrates every vessel in physics steps of `dt` ([`Vessel::step`]). At the start of each
//! control period the target ships choose their own headings (balance control along their
//! lanes, a ferry's course for its landing, the give-way manoeuvres of a ship that keeps the
//! rules, or an APF method; see [`crate::traffic`]).
//! After every physics step the world checks, in this order: ASV grounding, ASV collision with an
//! obstacle or a target ship, target ships hitting obstacles or the banks, the ASV reaching the
//! end of the reach; then, after the control period, the time limit. The first ending found ends
//! the episode; every collision is also logged as an [`Event`].

use crate::colreg::{EncounterRecord, Seen};
use crate::error::{Error, Result, within};
use crate::geom::Vec2;
use crate::planners::{ApfParams, Decision, Method, ObstacleView, OwnShip, in_dynamic_influence, plan};
use crate::river::{Current, Cursor, Frame, Probe, River};
use crate::sensors::{BankSensor, measure_banks};
use crate::traffic::{Conduct, LANDING_RADIUS, Obstacle, TargetShip};
use crate::vessel::{Vessel, VesselState};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Longest simulated time of one episode, s (about 11.6 days): bounds the work of `World::run`.
pub const MAX_TIME: f64 = 1e6;

/// Simulation settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Physics step, s.
    pub dt: f64,
    /// Control period (one `step`), s; a whole number of physics steps.
    pub control_dt: f64,
    /// Time limit, s.
    pub max_time: f64,
    /// End the episode when a target ship hits a static obstacle (the paper's runs do).
    pub end_on_target_collision: bool,
    /// The ASV has reached the end of the reach within this distance of its last station, m.
    pub end_margin: f64,
    /// How the planners measure the bank distances.
    pub bank_sensor: BankSensor,
    /// Keep the trajectory of every physics step.
    pub record: bool,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            dt: 0.1,
            control_dt: 1.0,
            max_time: 1000.0,
            end_on_target_collision: false,
            end_margin: 5.0,
            bank_sensor: BankSensor::Nearest,
            record: false,
        }
    }
}

impl SimParams {
    /// Number of physics steps per control period.
    pub fn substeps(&self) -> usize {
        (self.control_dt / self.dt).round() as usize
    }

    /// Checks every field, naming the first bad one.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        within(format_args!("{prefix}dt"), self.dt, 1e-4, 10.0)?;
        within(format_args!("{prefix}control_dt"), self.control_dt, 1e-4, 100.0)?;
        within(format_args!("{prefix}max_time"), self.max_time, 1e-3, MAX_TIME)?;
        within(format_args!("{prefix}end_margin"), self.end_margin, 0.0, 1e4)?;
        if self.max_time / self.dt > 1e8 {
            return Err(Error::invalid(
                format!("{prefix}max_time"),
                self.max_time,
                format!("needs more than 10^8 physics steps of `{prefix}dt` = {}", self.dt),
            ));
        }
        let n = self.control_dt / self.dt;
        if n.round() < 1.0 || (n - n.round()).abs() > 1e-6 {
            return Err(Error::invalid(
                format!("{prefix}control_dt"),
                self.control_dt,
                format!("must be a whole multiple of `{prefix}dt` ({})", self.dt),
            ));
        }
        if n > 10_000.0 {
            return Err(Error::invalid(
                format!("{prefix}control_dt"),
                self.control_dt,
                format!("needs more than 10000 physics steps of `{prefix}dt` = {}", self.dt),
            ));
        }
        Ok(())
    }
}

/// One of the things the ASV can meet: static obstacle `i` or target ship `i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Thing {
    Obstacle(usize),
    Target(usize),
}

impl Thing {
    /// `"static"` for a static obstacle, `"target"` for a target ship.
    pub fn kind(self) -> &'static str {
        match self {
            Thing::Obstacle(_) => "static",
            Thing::Target(_) => "target",
        }
    }

    /// Index among the things of its kind.
    pub fn index(self) -> usize {
        match self {
            Thing::Obstacle(i) | Thing::Target(i) => i,
        }
    }

    /// A short label, `obstacle 0` or `target 1`.
    pub fn label(self) -> String {
        match self {
            Thing::Obstacle(i) => format!("obstacle {i}"),
            Thing::Target(i) => format!("target {i}"),
        }
    }
}

/// Why an episode ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndReason {
    /// The ASV touched a bank.
    Grounding,
    /// The ASV hit an obstacle or a target ship.
    Collision(Thing),
    /// A target ship hit a static obstacle (with `end_on_target_collision`).
    TargetCollision { target: usize, obstacle: usize },
    /// The ASV reached the downstream end of the reach.
    EndOfReach,
    /// The ASV left the reach upstream (turned back): a failure.
    LeftUpstream,
    /// The time limit ran out.
    TimeLimit,
    /// The task's step limit (`max_steps`) ran out; set by [`crate::task::Task`], never by a world.
    StepLimit,
}

impl Serialize for EndReason {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl EndReason {
    /// Every name [`EndReason::name`] gives.
    pub const NAMES: [&str; 7] = [
        "grounding",
        "collision",
        "target-collision",
        "end-of-reach",
        "left-upstream",
        "time-limit",
        "step-limit",
    ];

    /// Name used in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            EndReason::Grounding => "grounding",
            EndReason::Collision(_) => "collision",
            EndReason::TargetCollision { .. } => "target-collision",
            EndReason::EndOfReach => "end-of-reach",
            EndReason::LeftUpstream => "left-upstream",
            EndReason::TimeLimit => "time-limit",
            EndReason::StepLimit => "step-limit",
        }
    }
}

/// Something that happened during the episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Time, s.
    pub time: f64,
    pub kind: EventKind,
}

/// The kinds of [`Event`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    AsvGrounding,
    AsvCollision(Thing),
    TargetCollision {
        target: usize,
        obstacle: usize,
    },
    TargetGrounding(usize),
    TargetLeftReach(usize),
    /// A ferry reached its landing.
    TargetMoored(usize),
}

/// As a record: `time_s`, `kind` (`asv-grounding`, `asv-collision`, `target-collision`,
/// `target-grounding`, `target-left-reach`, `target-moored`) and the things involved (`with`, `target`, `obstacle`).
impl Serialize for Event {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("time_s", &self.time)?;
        match self.kind {
            EventKind::AsvGrounding => m.serialize_entry("kind", "asv-grounding")?,
            EventKind::AsvCollision(t) => {
                m.serialize_entry("kind", "asv-collision")?;
                m.serialize_entry("with", &t.label())?;
            }
            EventKind::TargetCollision { target, obstacle } => {
                m.serialize_entry("kind", "target-collision")?;
                m.serialize_entry("target", &target)?;
                m.serialize_entry("obstacle", &obstacle)?;
            }
            EventKind::TargetGrounding(i) => {
                m.serialize_entry("kind", "target-grounding")?;
                m.serialize_entry("target", &i)?;
            }
            EventKind::TargetLeftReach(i) => {
                m.serialize_entry("kind", "target-left-reach")?;
                m.serialize_entry("target", &i)?;
            }
            EventKind::TargetMoored(i) => {
                m.serialize_entry("kind", "target-moored")?;
                m.serialize_entry("target", &i)?;
            }
        }
        m.end()
    }
}

/// Recorded trajectory, one sample per physics step (and the initial state).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    pub time: Vec<f64>,
    pub asv: Vec<VesselState>,
    /// Station and lateral offset of the ASV, m.
    pub asv_frame: Vec<(f64, f64)>,
    /// Positions of each target ship.
    pub targets: Vec<Vec<Vec2>>,
}

impl Trajectory {
    /// Root-mean-square lateral offset of the ASV over samples whose x lies in `[lo, hi)`,
    /// or `None` when the ASV was never there.
    pub fn rms_offset_over_x(&self, lo: f64, hi: f64) -> Option<f64> {
        let (mut sum, mut n) = (0.0, 0usize);
        for (st, (_, off)) in self.asv.iter().zip(&self.asv_frame) {
            if st.x >= lo && st.x < hi {
                sum += off * off;
                n += 1;
            }
        }
        (n > 0).then(|| (sum / n as f64).sqrt())
    }
}

/// The static obstacles and target ships of an episode being built, placed here first and
/// swapped into the world only once every one of them is placed (see [`World::start`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct Contacts {
    pub obstacles: Vec<Obstacle>,
    pub targets: Vec<TargetShip>,
}

impl Contacts {
    /// Room for `obstacles` static obstacles and `targets` target ships.
    pub fn reserve(&mut self, obstacles: usize, targets: usize) {
        reserve_total(&mut self.obstacles, obstacles);
        reserve_total(&mut self.targets, targets);
    }
}

/// One episode's state.
#[derive(Debug, Clone)]
pub struct World {
    river: Arc<River>,
    current: Current,
    sim: SimParams,
    planner: ApfParams,
    asv: Vessel,
    asv_lane: f64,
    obstacles: Vec<Obstacle>,
    targets: Vec<TargetShip>,
    /// Current at each vessel (ASV first), sampled at the last physics step that tracked it
    /// ([`World::track`]; a stopped target's is never read).
    currents: Vec<Vec2>,
    /// Ground velocity of each vessel (ASV first) in that current, from the same step (a
    /// stopped target's reads as zero, see [`World::target_velocity`]).
    velocities: Vec<Vec2>,
    /// Where each vessel (ASV first) is on the river, tracked across physics steps.
    cursors: Vec<Cursor>,
    /// Frame of each vessel (ASV first) at the last physics step, and its nearest bank points
    /// at the end of the last control period (see [`World::track`]).
    probes: Vec<Probe>,
    /// Where each vessel's banks were last probed, and its distance to the nearer bank there.
    bank_clearance: Vec<(Vec2, f64)>,
    time: f64,
    control_steps: u64,
    end: Option<EndReason>,
    events: Vec<Event>,
    records: Vec<EncounterRecord>,
    /// Each static obstacle as the COLREGs analysis sees it (computed once an episode).
    obstacle_seen: Vec<Seen>,
    /// What a target ship's planner sees, rebuilt each control period in this reused buffer.
    target_views: Vec<ObstacleView>,
    /// Kept only when [`SimParams::record`] asks (boxed: a step without it reads only the tag).
    trajectory: Option<Box<Trajectory>>,
}

impl World {
    /// Assembles a world; [`crate::scenario::Scenario::build`] is the usual way in.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        river: Arc<River>,
        current: Current,
        sim: SimParams,
        planner: ApfParams,
        asv: Vessel,
        asv_lane: f64,
        obstacles: Vec<Obstacle>,
        targets: Vec<TargetShip>,
    ) -> Result<World> {
        let mut w = World::empty(river.clone(), asv);
        w.reserve(obstacles.len(), targets.len());
        let mut contacts = Contacts { obstacles, targets };
        w.start(river, current, sim, planner, asv, asv_lane, &mut contacts)?;
        Ok(w)
    }

    /// A world with nothing in it yet, on `river`, for [`World::start`].
    pub(crate) fn empty(river: Arc<River>, asv: Vessel) -> World {
        World {
            river,
            current: Current::default(),
            sim: SimParams::default(),
            planner: ApfParams::default(),
            asv,
            asv_lane: 0.0,
            obstacles: Vec::new(),
            targets: Vec::new(),
            currents: Vec::new(),
            velocities: Vec::new(),
            cursors: Vec::new(),
            probes: Vec::new(),
            bank_clearance: Vec::new(),
            time: 0.0,
            control_steps: 0,
            end: None,
            events: Vec::new(),
            records: Vec::new(),
            obstacle_seen: Vec::new(),
            target_views: Vec::new(),
            trajectory: None,
        }
    }

    /// Room for `obstacles` static obstacles and `targets` target ships in every buffer, so that
    /// episodes of up to that many built into this world ([`crate::scenario::Scenario::build_into`])
    /// allocate nothing.
    pub(crate) fn reserve(&mut self, obstacles: usize, targets: usize) {
        let (vessels, things) = (1 + targets, obstacles + targets);
        reserve_total(&mut self.obstacles, obstacles);
        reserve_total(&mut self.targets, targets);
        reserve_total(&mut self.currents, vessels);
        reserve_total(&mut self.velocities, vessels);
        reserve_total(&mut self.cursors, vessels);
        reserve_total(&mut self.probes, vessels);
        reserve_total(&mut self.bank_clearance, vessels);
        reserve_total(&mut self.events, Self::event_room(obstacles, targets));
        reserve_total(&mut self.records, things);
        reserve_total(&mut self.obstacle_seen, obstacles);
        // A target sees the obstacles, the other targets and the ASV.
        reserve_total(&mut self.target_views, things);
    }

    /// Room for every event an episode can log, so that stepping allocates nothing: each target
    /// ship stops at most once (a collision, a grounding, mooring or leaving the reach), and the
    /// physics step that ends the episode can log the ASV's grounding and a collision with every
    /// obstacle and every ship at once.
    fn event_room(obstacles: usize, targets: usize) -> usize {
        targets + 1 + obstacles + targets
    }

    /// Starts an episode on `river` with the ASV `asv` and the obstacles and target ships of
    /// `contacts`, which are swapped in (`contacts` gets the last episode's lists back, for their
    /// buffers); every other piece of state is reset in its own buffer, which
    /// [`World::reserve`] sized. On an error nothing has changed.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn start(
        &mut self,
        river: Arc<River>,
        current: Current,
        sim: SimParams,
        planner: ApfParams,
        asv: Vessel,
        asv_lane: f64,
        contacts: &mut Contacts,
    ) -> Result<()> {
        sim.validate("sim.")?;
        planner.validate("planner.")?;
        current.validate("current.")?;
        self.river = river;
        std::mem::swap(&mut self.obstacles, &mut contacts.obstacles);
        std::mem::swap(&mut self.targets, &mut contacts.targets);
        let (vessels, things) = (1 + self.targets.len(), self.obstacles.len() + self.targets.len());
        (self.current, self.sim, self.planner, self.asv, self.asv_lane) = (current, sim, planner, asv, asv_lane);
        self.time = 0.0;
        self.control_steps = 0;
        self.end = None;
        refill(&mut self.currents, vessels, Vec2::ZERO);
        refill(&mut self.velocities, vessels, Vec2::ZERO);
        refill(&mut self.cursors, vessels, Cursor::default());
        self.probes.clear();
        self.bank_clearance.clear();
        self.events.clear();
        refill(&mut self.records, things, EncounterRecord::new(planner.d_0));
        self.target_views.clear();
        self.obstacle_seen.clear();
        // A static obstacle leaving too little water to starboard of the ASV's direction of travel
        // (downstream: the right bank) for its hull plus d_0 blocks the starboard passage.
        let need = 2.0 * self.asv.radius + self.planner.d_0;
        for (k, o) in self.obstacles.iter().enumerate() {
            let f = self.river.frame(o.position);
            self.records[k].starboard_blocked = f.offset - o.radius + f.half_right < need;
            self.obstacle_seen.push(Seen {
                position: o.position,
                velocity: Vec2::ZERO,
                heading: 0.0,
                radius: o.radius,
                under_way: false,
                frame: self.on_reach(f),
            });
        }
        for k in 0..=self.targets.len() {
            self.track(k, true);
        }
        self.trajectory = sim.record.then(|| {
            Box::new(Trajectory {
                targets: vec![Vec::new(); self.targets.len()],
                ..Trajectory::default()
            })
        });
        self.update_records(true);
        self.record();
        Ok(())
    }

    pub fn river(&self) -> &Arc<River> {
        &self.river
    }
    /// The episode's current field.
    pub fn current(&self) -> Current {
        self.current
    }
    pub fn sim(&self) -> &SimParams {
        &self.sim
    }
    pub fn planner_params(&self) -> &ApfParams {
        &self.planner
    }
    pub fn asv(&self) -> &Vessel {
        &self.asv
    }
    pub fn asv_lane(&self) -> f64 {
        self.asv_lane
    }
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }
    pub fn targets(&self) -> &[TargetShip] {
        &self.targets
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn control_steps(&self) -> u64 {
        self.control_steps
    }
    pub fn end(&self) -> Option<EndReason> {
        self.end
    }
    pub fn events(&self) -> &[Event] {
        &self.events
    }
    pub fn trajectory(&self) -> Option<&Trajectory> {
        self.trajectory.as_deref()
    }

    /// Encounter records in the order of [`World::encounters`], without their labels.
    pub fn records(&self) -> &[EncounterRecord] {
        &self.records
    }

    /// What each record of [`World::records`] is about: static obstacles first, then target ships.
    pub fn things(&self) -> impl Iterator<Item = Thing> + use<> {
        (0..self.obstacles.len())
            .map(Thing::Obstacle)
            .chain((0..self.targets.len()).map(Thing::Target))
    }

    /// Encounter records, static obstacles first, then target ships.
    pub fn encounters(&self) -> Vec<(Thing, EncounterRecord)> {
        self.things().zip(self.records.iter().copied()).collect()
    }

    /// Ground velocity of the ASV, m/s.
    pub fn asv_velocity(&self) -> Vec2 {
        self.velocities[0]
    }

    /// Ground velocity of target ship `i`, m/s (zero once it has stopped).
    pub fn target_velocity(&self, i: usize) -> Vec2 {
        if self.targets[i].active {
            self.velocities[i + 1]
        } else {
            Vec2::ZERO
        }
    }

    /// The target ships still on the reach, with their indices.
    pub fn present_targets(&self) -> impl Iterator<Item = (usize, &TargetShip)> {
        self.targets.iter().enumerate().filter(|(_, t)| !t.gone)
    }

    /// Everything the ASV may collide with, as the planners see it: obstacles, then the target
    /// ships still on the reach.
    pub fn obstacle_views(&self) -> Vec<ObstacleView> {
        let mut v = Vec::with_capacity(self.obstacles.len() + self.targets.len());
        self.obstacle_views_into(&mut v);
        v
    }

    /// [`World::obstacle_views`] into a reused buffer.
    pub fn obstacle_views_into(&self, v: &mut Vec<ObstacleView>) {
        v.clear();
        v.extend(self.static_views(true));
        v.extend(self.present_targets().map(|(i, t)| self.target_view(i, t)));
    }

    /// The static obstacles as the planners see them, with the ASV's blocked starboard passages
    /// when `passages` (the ASV plans) and without (a target ship plans).
    fn static_views(&self, passages: bool) -> impl Iterator<Item = ObstacleView> + '_ {
        self.obstacles
            .iter()
            .zip(&self.records)
            .map(move |(o, r)| ObstacleView {
                position: o.position,
                velocity: Vec2::ZERO,
                radius: o.radius,
                starboard_blocked: passages && r.starboard_blocked,
            })
    }

    fn target_view(&self, i: usize, t: &TargetShip) -> ObstacleView {
        ObstacleView {
            position: t.vessel.state.position(),
            velocity: self.target_velocity(i),
            radius: t.vessel.radius,
            starboard_blocked: false,
        }
    }

    /// Vessel `k` (0 the ASV, `i + 1` target `i`) as a planner sees itself.
    fn own_ship(&self, k: usize, vessel: &Vessel, velocity: Vec2, downstream: bool, lane: f64) -> OwnShip {
        let m = measure_banks(
            &self.river,
            &self.probes[k],
            vessel.state.psi,
            velocity,
            downstream,
            self.sim.bank_sensor,
        );
        OwnShip {
            position: vessel.state.position(),
            velocity,
            heading: vessel.state.psi,
            radius: vessel.radius,
            d_left: m.left,
            d_right: m.right,
            d_rate: m.rate,
            lane_offset: lane,
            channel_heading: self.probes[k].frame.tangent_heading + if downstream { 0.0 } else { std::f64::consts::PI },
        }
    }

    /// The ASV as the planners see it.
    pub fn asv_own_ship(&self) -> OwnShip {
        self.own_ship(0, &self.asv, self.asv_velocity(), true, self.asv_lane)
    }

    /// What `method` would command for the ASV now.
    pub fn expert(&self, method: Method) -> Decision {
        plan(&self.planner, method, &self.asv_own_ship(), &self.obstacle_views())
    }

    /// [`World::expert`] with `views` as the buffer of obstacle views (cleared and filled), so
    /// that a caller deciding every step reuses one buffer.
    pub fn expert_with(&self, method: Method, views: &mut Vec<ObstacleView>) -> Decision {
        self.obstacle_views_into(views);
        plan(&self.planner, method, &self.asv_own_ship(), views)
    }

    /// Advances one control period with the ASV steering for `heading_command` (rad).
    /// Returns the ending, if the episode ended during this period.
    pub fn step(&mut self, heading_command: f64) -> Result<Option<EndReason>> {
        if !heading_command.is_finite() {
            return Err(Error::invalid(
                "heading_command",
                heading_command,
                "must be a finite number of radians",
            ));
        }
        if let Some(end) = self.end {
            return Err(Error::invalid(
                "step",
                end.name(),
                "the episode has already ended; build a new world",
            ));
        }
        self.asv.heading_command = heading_command;
        self.steer_targets();
        let n = self.sim.substeps();
        for k in 0..n {
            self.physics_step(k + 1 == n);
            if self.end.is_some() {
                if k + 1 < n {
                    // The period ends early: its probes still need their bank points.
                    self.track_active(true);
                }
                break;
            }
        }
        self.control_steps += 1;
        if self.end.is_none() && self.time >= self.sim.max_time - 1e-9 {
            self.end = Some(EndReason::TimeLimit);
        }
        Ok(self.end)
    }

    /// Steps with `method`'s command until the episode ends.
    pub fn run(&mut self, method: Method) -> Result<EndReason> {
        loop {
            let cmd = self.expert(method).heading_command;
            if let Some(end) = self.step(cmd)? {
                return Ok(end);
            }
        }
    }

    /// The ASV as the COLREGs analysis sees it now.
    pub fn asv_seen(&self) -> Seen {
        Seen {
            position: self.asv.state.position(),
            velocity: self.asv_velocity(),
            heading: self.asv.state.psi,
            radius: self.asv.radius,
            under_way: true,
            frame: self.on_reach(self.probes[0].frame),
        }
    }

    /// Target ship `i` as the COLREGs analysis sees it now (without its river frame unless
    /// `framed`).
    pub fn target_seen(&self, i: usize, framed: bool) -> Seen {
        let v = &self.targets[i].vessel;
        Seen {
            position: v.state.position(),
            velocity: self.target_velocity(i),
            heading: v.state.psi,
            radius: v.radius,
            under_way: self.under_way(i + 1),
            frame: if framed {
                self.on_reach(self.probes[i + 1].frame)
            } else {
                None
            },
        }
    }

    /// `f` when it lies on the reach.
    fn on_reach(&self, f: Frame) -> Option<Frame> {
        (0.0..=self.river.length()).contains(&f.s).then_some(f)
    }

    fn steer_targets(&mut self) {
        let mut views = std::mem::take(&mut self.target_views);
        let asv = self.asv_seen();
        for i in 0..self.targets.len() {
            if !self.targets[i].active {
                continue;
            }
            if self.targets[i].conduct == Conduct::KeepsRules {
                let me = self.target_seen(i, true);
                self.targets[i].update_engagement(&me, &asv);
            }
            let t = self.targets[i];
            if t.avoidance == Method::Balance
                && let Some(heading) = t.steering(&asv)
            {
                self.targets[i].vessel.heading_command = heading;
                continue;
            }
            let lane = t.lane_now(&self.probes[i + 1].frame);
            let own = self.own_ship(i + 1, &t.vessel, self.target_velocity(i), t.downstream, lane);
            if t.avoidance != Method::Balance {
                // Others as seen by this target: the obstacles, the other targets and the ASV.
                views.clear();
                // The starboard passages are the ASV's: a target keeps eq. 10's rule.
                views.extend(self.static_views(false));
                views.extend(
                    self.present_targets()
                        .filter(|(j, _)| *j != i)
                        .map(|(j, o)| self.target_view(j, o)),
                );
                views.push(asv.view());
            } else {
                views.clear();
            }
            let d = plan(&self.planner, t.avoidance, &own, &views);
            self.targets[i].vessel.heading_command = d.heading_command;
        }
        self.target_views = views;
    }

    /// Tracks vessel `k` (the ASV, then the target ships) where it is now: its place on the
    /// river, the current there and its ground velocity in that current. The frame is probed
    /// every physics step; the bank points when `banks` is set (the last physics step of a
    /// control period, whose probes the planners and observations read), for a vessel not yet
    /// probed this episode, and otherwise only when the vessel may be touching a bank: the
    /// distance to a bank shrinks by at most the distance travelled, so a vessel that has moved
    /// less than its clearance at the last bank probe cannot have reached one, and the
    /// grounding check is unchanged. Each vessel's track depends on nothing but its own state,
    /// so a physics step tracks each vessel straight after moving it.
    // Inlined into the physics step, as the probes' `nearest_segment` is.
    #[inline(always)]
    fn track(&mut self, k: usize, banks: bool) {
        let v = if k == 0 { &self.asv } else { &self.targets[k - 1].vessel };
        let p = v.state.position();
        if k == self.probes.len() {
            let probe = self.river.probe(p, &mut self.cursors[k]);
            self.bank_clearance.push((p, clearance(&probe)));
            self.probes.push(probe);
        } else {
            let (at, clear) = self.bank_clearance[k];
            if banks || (p - at).length() >= clear - v.radius {
                let probe = self.river.probe(p, &mut self.cursors[k]);
                self.bank_clearance[k] = (p, clearance(&probe));
                self.probes[k] = probe;
            } else {
                self.probes[k].frame = self.river.probe_frame(p, &mut self.cursors[k]);
            }
        }
        if self.current.max_speed != 0.0 {
            self.currents[k] = self.river.current_in_frame(&self.current, &self.probes[k].frame);
        }
        self.velocities[k] = v.ground_velocity(self.currents[k]);
    }

    /// [`World::track`] for every vessel still under way (stopped targets keep their last
    /// track: nothing reads a stopped target's current, and its velocity reads as zero).
    fn track_active(&mut self, banks: bool) {
        for k in 0..=self.targets.len() {
            if self.under_way(k) {
                self.track(k, banks);
            }
        }
    }

    /// Whether vessel `k` (the ASV, then the target ships) still moves: the ASV always, a
    /// target ship until it stops.
    fn under_way(&self, k: usize) -> bool {
        k == 0 || self.targets[k - 1].active
    }

    /// Frame and nearest bank points of the ASV at the end of the last control period.
    pub fn asv_probe(&self) -> &Probe {
        &self.probes[0]
    }

    /// One physics step; `last` marks the last of a control period.
    fn physics_step(&mut self, last: bool) {
        let dt = self.sim.dt;
        for k in 0..=self.targets.len() {
            if !self.under_way(k) {
                continue;
            }
            let vessel = if k == 0 {
                &mut self.asv
            } else {
                &mut self.targets[k - 1].vessel
            };
            vessel.step(dt, self.currents[k]);
            self.track(k, last);
        }
        self.time += dt;
        self.check_events();
        self.update_records(last || self.end.is_some());
        if matches!(
            self.end,
            Some(EndReason::Grounding | EndReason::Collision(_) | EndReason::LeftUpstream)
        ) {
            for r in &mut self.records {
                r.cut_off();
            }
        }
        self.record();
    }

    fn log(&mut self, kind: EventKind) {
        self.events.push(Event { time: self.time, kind });
    }

    fn finish(&mut self, reason: EndReason) {
        if self.end.is_none() {
            self.end = Some(reason);
        }
    }

    /// Whether the hull circle of `v`, probed as `probe`, touches or crosses a bank.
    fn grounded(v: &Vessel, probe: &Probe) -> bool {
        let p = v.state.position();
        let r2 = v.radius * v.radius;
        (probe.left - p).length_squared() <= r2
            || (probe.right - p).length_squared() <= r2
            || !probe.frame.between_banks()
    }

    fn check_events(&mut self) {
        let p = self.asv.state.position();
        let asv_frame = self.probes[0].frame;
        if Self::grounded(&self.asv, &self.probes[0]) {
            self.log(EventKind::AsvGrounding);
            self.finish(EndReason::Grounding);
        }
        for i in 0..self.obstacles.len() {
            let o = self.obstacles[i];
            if (o.position - p).length() <= o.radius + self.asv.radius {
                self.log(EventKind::AsvCollision(Thing::Obstacle(i)));
                self.finish(EndReason::Collision(Thing::Obstacle(i)));
            }
        }
        for i in 0..self.targets.len() {
            let t = self.targets[i].vessel;
            if !self.targets[i].gone && (t.state.position() - p).length() <= t.radius + self.asv.radius {
                self.log(EventKind::AsvCollision(Thing::Target(i)));
                self.finish(EndReason::Collision(Thing::Target(i)));
            }
        }
        for i in 0..self.targets.len() {
            if !self.targets[i].active {
                continue;
            }
            let t = self.targets[i].vessel;
            let q = t.state.position();
            if let Some(j) = self
                .obstacles
                .iter()
                .position(|o| (o.position - q).length() <= o.radius + t.radius)
            {
                self.targets[i].active = false;
                self.log(EventKind::TargetCollision { target: i, obstacle: j });
                if self.sim.end_on_target_collision {
                    self.finish(EndReason::TargetCollision { target: i, obstacle: j });
                }
                continue;
            }
            let probe = self.probes[i + 1];
            if self.targets[i]
                .landing
                .is_some_and(|l| (l - q).length() <= LANDING_RADIUS)
            {
                self.targets[i].active = false;
                self.log(EventKind::TargetMoored(i));
            } else if probe.frame.s <= 0.0 || probe.frame.s >= self.river.length() {
                self.targets[i].active = false;
                self.targets[i].gone = true;
                self.records[self.obstacles.len() + i].left_reach();
                self.log(EventKind::TargetLeftReach(i));
            } else if Self::grounded(&t, &probe) {
                self.targets[i].active = false;
                self.log(EventKind::TargetGrounding(i));
            }
        }
        if asv_frame.s >= self.river.length() - self.sim.end_margin {
            self.finish(EndReason::EndOfReach);
        } else if asv_frame.s < 0.0 {
            self.finish(EndReason::LeftUpstream);
        }
    }

    /// Updates every encounter record with this physics step; `settle` marks the step whose
    /// record values are read afterwards (see [`EncounterRecord::update`]).
    fn update_records(&mut self, settle: bool) {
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
    fn record(&mut self) {
        if self.trajectory.is_some() {
            self.record_trajectory();
        }
    }

    #[cold]
    #[inline(never)]
    fn record_trajectory(&mut self) {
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

/// Room in `v` for `n` elements in all (a `Vec`'s own `reserve` counts beyond its length).
pub(crate) fn reserve_total<T>(v: &mut Vec<T>, n: usize) {
    v.reserve(n.saturating_sub(v.len()));
}

/// `v` holding `n` copies of `x`, in its own buffer.
fn refill<T: Clone>(v: &mut Vec<T>, n: usize, x: T) {
    v.clear();
    v.resize(n, x);
}

/// Distance from a probed point to the nearer of its bank points, m.
fn clearance(probe: &Probe) -> f64 {
    (probe.left - probe.position)
        .length()
        .min((probe.right - probe.position).length())
}
