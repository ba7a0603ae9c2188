//! One episode: the river, the ASV, obstacles and target ships, stepped one control period at a
//! time.
//!
//! [`World::step`] takes the ASV's commanded heading, holds it for `control_dt` seconds and
//! integrates every vessel in physics steps of `dt` ([`Vessel::step`]). At the start of each
//! control period the target ships choose their own headings (balance control along their
//! lanes, a ferry's course for its landing, the give-way manoeuvres of a ship that keeps the
//! rules, or an APF method; see [`crate::traffic`]).
//!
//! After every physics step the world checks the contacts, in this order: ASV grounding, ASV
//! collision with an obstacle or a target ship, target ships hitting obstacles, mooring or
//! grounding. Collisions are swept (the closest approach of the straight relative motion over
//! the step, so that nothing tunnels through a step) and so is each encounter's CPA; a bank is
//! probed only where the distance travelled since the last probe could have reached it. Once
//! per control period, and at the physics step that ends an episode, the world settles
//! (`World::settle`): it probes every vessel's river frame and banks, checks the endings that read the frames
//! (target ships leaving the reach, the ASV reaching its end or leaving it upstream) and
//! judges the encounters. Then the time limit. The first ending found ends the episode; every
//! collision is also logged as an [`Event`]. [`SimParams::check_every_physics_step`] settles
//! after every physics step instead: the reference of the fidelity contract (docs/design.md §8).

mod agents;
mod events;
mod motion;
mod params;
mod records;
mod views;

pub use events::{EndReason, Event, EventKind, Thing, Trajectory};
pub use params::{MAX_TIME, SimParams};

use crate::colreg::{EncounterRecord, Seen};
use crate::error::{Error, Result};
use crate::geom::Vec2;
use crate::planners::{ApfParams, Method, ObstacleView};
use crate::river::{Current, Cursor, Probe, River};
use crate::traffic::{Obstacle, TargetShip};
use crate::vessel::Vessel;
use std::sync::Arc;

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
    /// Current at each vessel (ASV first): the one it sailed the last physics step in, read on
    /// its frame carried from its last probe (a stopped target's is never read).
    currents: Vec<Vec2>,
    /// Ground velocity of each vessel (ASV first) at the last settling, in the current there (a
    /// stopped target's reads as zero, see [`World::target_velocity`]).
    velocities: Vec<Vec2>,
    /// Where each vessel (ASV first) is on the river, tracked across physics steps.
    cursors: Vec<Cursor>,
    /// Frame and nearest bank points of each vessel (ASV first) where it was last probed: at
    /// the last settling, or since at a physics step where it may have touched a bank.
    probes: Vec<Probe>,
    /// Where each vessel's banks were last probed, and its distance to the nearer bank there.
    bank_clearance: Vec<(Vec2, f64)>,
    /// Where each vessel (ASV first) was before the last physics step, for the swept checks.
    before: Vec<Vec2>,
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
    /// Where the recorded trajectory's frames are probed from.
    record_cursor: Cursor,
    /// The agents' vessels (0 the ASV, `i + 1` target ship `i`): the ASV, then every target
    /// ship that is an agent ([`crate::traffic::Conduct::Agent`]).
    agents: Vec<usize>,
    /// Each vessel's own ending (ASV first; only an agent has one), see [`World::agent_end`],
    /// and the time of the physics step it came at, s.
    ends: Vec<Option<EndReason>>,
    ended_at: Vec<f64>,
    /// Each target ship's encounter records from its own side, for the agents among them (the
    /// others' are empty): the static obstacles, then every other vessel, the ASV first.
    side_records: Vec<Vec<EncounterRecord>>,
    /// The ASV, one agent among others, has ended its part and stopped; `asv_gone`: it left the
    /// reach.
    asv_stopped: bool,
    asv_gone: bool,
    /// An agent's part ended at the physics step just taken: the world settles after it.
    agent_ended: bool,
}

impl World {
    /// Assembles a world; [`crate::scenario::Scenario::build`] is the usual way in.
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
        let mut w = World::empty(river.clone(), asv.clone());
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
            before: Vec::new(),
            time: 0.0,
            control_steps: 0,
            end: None,
            events: Vec::new(),
            records: Vec::new(),
            obstacle_seen: Vec::new(),
            target_views: Vec::new(),
            trajectory: None,
            record_cursor: Cursor::default(),
            agents: Vec::new(),
            ends: Vec::new(),
            ended_at: Vec::new(),
            side_records: Vec::new(),
            asv_stopped: false,
            asv_gone: false,
            agent_ended: false,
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
        reserve_total(&mut self.before, vessels);
        reserve_total(&mut self.events, Self::event_room(obstacles, targets));
        reserve_total(&mut self.records, things);
        reserve_total(&mut self.obstacle_seen, obstacles);
        // A target sees the obstacles, the other targets and the ASV.
        reserve_total(&mut self.target_views, things);
        reserve_total(&mut self.agents, vessels);
        reserve_total(&mut self.ends, vessels);
        reserve_total(&mut self.ended_at, vessels);
        reserve_total(&mut self.side_records, targets);
    }

    /// Asks the cache for the buffers a step reads (see [`crate::prefetch`]).
    pub(crate) fn prefetch(&self) {
        use crate::prefetch::{first, slice};
        slice(&self.targets);
        slice(&self.records);
        slice(&self.probes);
        slice(&self.obstacles);
        slice(&self.obstacle_seen);
        // A few vessels' worth: a line or two.
        first(&self.currents);
        first(&self.velocities);
        slice(&self.cursors);
        first(&self.bank_clearance);
        first(&self.before);
        first(&self.agents);
        first(&self.ends);
        first(&self.ended_at);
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
        self.before.clear();
        self.events.clear();
        refill(&mut self.records, things, EncounterRecord::new(planner.d_0));
        self.target_views.clear();
        self.obstacle_seen.clear();
        self.start_agents(things);
        // A static obstacle leaving too little water to starboard of the ASV's direction of travel
        // (downstream: the right bank) for its hull plus d_0 blocks the starboard passage.
        let need = 2.0 * self.asv.radius + self.planner.d_0;
        for (k, o) in self.obstacles.iter().enumerate() {
            let f = self.river.frame(o.position);
            self.records[k].starboard_blocked = f.offset - o.radius + f.half_right < need;
            // An agent bound upstream has the left bank to starboard.
            for a in 1..self.agents.len() {
                let (i, radius) = (self.agents[a] - 1, self.targets[self.agents[a] - 1].vessel.radius);
                let room = if self.targets[i].landing.is_some() {
                    // A ferry's starboard lies along the channel: open water.
                    f64::INFINITY
                } else if self.targets[i].downstream {
                    f.offset - o.radius + f.half_right
                } else {
                    f.half_left - f.offset - o.radius
                };
                self.side_records[i][k].starboard_blocked = room < 2.0 * radius + self.planner.d_0;
            }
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
            self.track(k);
            let p = self.position(k);
            self.before.push(p);
        }
        self.record_cursor = self.cursors[0];
        self.trajectory = sim.record.then(|| {
            Box::new(Trajectory {
                targets: vec![Vec::new(); self.targets.len()],
                ..Trajectory::default()
            })
        });
        self.sweep_records(0.0);
        self.update_records();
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
        self.velocity(0)
    }

    /// Ground velocity of target ship `i`, m/s (zero once it has stopped).
    pub fn target_velocity(&self, i: usize) -> Vec2 {
        self.velocity(i + 1)
    }

    /// Ground velocity of vessel `k` (0 the ASV, `i + 1` target ship `i`) at the last settling,
    /// m/s, as the others see it (zero once it has stopped).
    pub fn velocity(&self, k: usize) -> Vec2 {
        if self.under_way(k) {
            self.velocities[k]
        } else {
            Vec2::ZERO
        }
    }

    /// Ground velocity of vessel `k` at the last settling, m/s, as its own observation and
    /// reward read it: its last under way once it has stopped, so that the step that ends an
    /// agent's part reads its motion into the ending as the ASV's final step does.
    pub fn own_velocity(&self, k: usize) -> Vec2 {
        self.velocities[k]
    }

    /// The target ships still on the reach, with their indices.
    pub fn present_targets(&self) -> impl Iterator<Item = (usize, &TargetShip)> {
        self.targets.iter().enumerate().filter(|(_, t)| !t.gone)
    }

    /// Advances one control period with the ASV steering for `heading_command` (rad).
    /// Returns the ending, if the episode ended during this period. A world with several
    /// agents is stepped by [`World::step_agents`].
    pub fn step(&mut self, heading_command: f64) -> Result<Option<EndReason>> {
        if !heading_command.is_finite() {
            return Err(Error::invalid(
                "heading_command",
                heading_command,
                "must be a finite number of radians",
            ));
        }
        self.check_running()?;
        if self.agents.len() > 1 {
            return Err(Error::invalid(
                "step",
                format!("{} agents", self.agents.len()),
                "a world with several agents takes one command each (World::step_agents; in Python, asv_gym.multi)",
            ));
        }
        self.asv.heading_command = heading_command;
        self.advance()
    }

    /// The error of stepping a world whose episode has ended.
    fn check_running(&self) -> Result<()> {
        match self.end {
            Some(end) => Err(Error::invalid(
                "step",
                end.name(),
                "the episode has already ended; build a new world",
            )),
            None => Ok(()),
        }
    }

    /// One control period with the commands set: the target ships steer, then the physics
    /// steps, settling at the period's end and after any step that ends an agent's part.
    fn advance(&mut self) -> Result<Option<EndReason>> {
        self.steer_targets();
        let n = self.sim.substeps();
        for k in 0..n {
            self.physics_step();
            if self.end.is_some() || self.agent_ended || k + 1 == n || self.sim.check_every_physics_step {
                self.settle();
                // Cleared after the settling, which may itself end an agent's part.
                self.agent_ended = false;
            } else {
                self.judge_records();
            }
            if self.end.is_some() {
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
