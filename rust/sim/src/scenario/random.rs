//! The seeded `random` scenario family: a river from a pool of procedural rivers, a random number
//! of static obstacles and target ships in overtaking, head-on, overtaken and crossing geometry
//! (a ferry crossing bank to bank), some of them keeping the rules, and a random current.
//!
//! Every placement leaves a passage to starboard: the gap between each obstacle (or target ship
//! lane) and the bank on the ASV's starboard side is at least `starboard_clearance`, because the
//! COLREGs rule always evades to starboard and the banks do not repel (docs/design.md §2). Placements that
//! cannot keep it, or that the scenario's build would refuse (out of the water, on a bank, on the
//! ASV), are redrawn, and dropped after [`TRIES`] tries; so every episode drawn builds.

use super::{AsvSpec, Direction, Indexed, ObstacleSpec, RiverSpec, Scenario, TargetSpec};
use crate::error::{Error, MAX_SPEED, Result, within};
use crate::river::{Current, GeneratorParams, River};
use crate::traffic::Conduct;
use crate::vessel::ModelKind;
use crate::vessel::dynamics::DynamicsRanges;
use crate::world::{MAX_TIME, SimParams};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Most rivers in a pool.
pub const MAX_RIVER_POOL: usize = 256;
/// Most centreline points in a whole pool (about half a gigabyte of river geometry).
const MAX_POOL_POINTS: f64 = 1e6;

/// `Some(x)` drawn uniformly from `[lo, hi)`, or `None` when the interval is empty: a placement
/// with no room (a short river, an ASV starting near an end) is skipped, never a panic.
fn uniform<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> Option<f64> {
    (lo < hi).then(|| rng.random_range(lo..hi))
}

/// First generator seed of the test split (2^62, so that seeds fit a signed 64-bit integer in
/// numpy and Gymnasium infos). Training rivers have seeds below it and test rivers
/// at or above it, and a pool may not cross it, so no test river can be a training river.
pub const TEST_SEED_BASE: u64 = 1 << 62;

/// Which half of the procedural rivers a family draws from: the environment's default is
/// `train`; the benchmark suites evaluate on `test`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Split {
    #[default]
    Train,
    Test,
}

impl Split {
    /// The generator seed of river `k` of a pool starting at `seed`.
    pub fn river_seed(self, seed: u64, k: usize) -> u64 {
        let base = match self {
            Split::Train => 0,
            Split::Test => TEST_SEED_BASE,
        };
        base + seed + k as u64
    }
}

/// Parameters of the random family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomParams {
    /// Shape of the rivers in the pool (its `seed` is the pool's first seed).
    pub river: GeneratorParams,
    /// Number of rivers in the pool; river `k` has generator seed `river.seed + k` in its split.
    pub river_pool: usize,
    /// The split the pool's rivers come from (`train` or `test`); their seeds never overlap.
    pub split: Split,
    /// When set, every episode is placed on this one river (the Kerian reach, a GeoJSON or CSV
    /// file, bank lines) instead of a generated pool, and `river`, `river_pool` and `split` do
    /// not apply.
    pub fixed_river: Option<RiverSpec>,
    /// Smallest and largest number of static obstacles.
    pub static_obstacles: [usize; 2],
    /// Smallest and largest number of target ships.
    pub targets: [usize; 2],
    /// Relative weights of the [`TargetKind`]s, in their order: overtaking, head-on, overtaken and
    /// crossing target ships. A crossing
    /// target is a ferry from one bank to the other, ahead of the ASV, timed to reach the ASV's
    /// track about when the ASV gets there (0.8 to 1.25 times the ferry's time).
    pub encounter_weights: [f64; TargetKind::ALL.len()],
    /// Chance that each target ship keeps the rules (gives way where the COLREGs say so and
    /// stands on otherwise) rather than ignoring them.
    pub rule_keeping: f64,
    /// Chance that each target ship, on a lane or a ferry, is instead an agent
    /// ([`Conduct::Agent`]; a multi-agent task's only, `asv_gym.multi`). Drawn only when
    /// positive.
    pub agents: f64,
    /// Largest mid-channel current, m/s; each episode draws uniformly in [0, this].
    pub max_current: f64,
    /// Smallest and largest static obstacle radius, m.
    pub obstacle_radius: [f64; 2],
    /// Least gap between an obstacle (or a target's lane) and the starboard bank, m.
    pub starboard_clearance: f64,
    /// When set, each static obstacle is a shoal reaching from this far off the starboard bank
    /// (m, drawn from the range) to 3 m past the centreline, so only the port side is open: the
    /// `tight` benchmark family, where the COLREGs rule cannot be kept.
    pub starboard_gap: Option<[f64; 2]>,
    /// ASV speed, m/s.
    pub asv_speed: f64,
    /// ASV dynamics model: `nomoto`, `nomoto2` or `otter` (docs/vessels.md).
    pub asv_model: ModelKind,
    /// Station where the ASV starts, m.
    pub asv_station: f64,
    /// Physics step, s: the dynamics and the contact checks advance by it, ten times per 1 s
    /// control period by default (docs/design.md §8, the fidelity contract, measures what a
    /// finer one changes).
    pub physics_dt: f64,
    /// [`SimParams::check_every_physics_step`]: the fidelity contract's reference.
    pub check_every_physics_step: bool,
    /// Ranges to draw the ASV model's parameters from each episode, uniformly (domain
    /// randomisation; docs/vessels.md); those left out keep the model's defaults. Drawn after
    /// everything else, so the same seed places the same river, obstacles and ships.
    pub asv_dynamics: DynamicsRanges,
}

impl Default for RandomParams {
    fn default() -> Self {
        RandomParams {
            river: GeneratorParams {
                length: 1500.0,
                width_min: 70.0,
                width_max: 150.0,
                ..GeneratorParams::default()
            },
            river_pool: 16,
            split: Split::Train,
            fixed_river: None,
            static_obstacles: [0, 3],
            targets: [0, 2],
            encounter_weights: [1.0, 1.0, 1.0, 1.0],
            rule_keeping: 0.5,
            agents: 0.0,
            max_current: 0.5,
            obstacle_radius: [2.0, 6.0],
            starboard_clearance: 25.0,
            starboard_gap: None,
            asv_speed: 2.5,
            asv_model: ModelKind::Nomoto,
            asv_station: 100.0,
            physics_dt: SimParams::default().dt,
            check_every_physics_step: false,
            asv_dynamics: DynamicsRanges::default(),
        }
    }
}

fn range_usize(field: &str, r: [usize; 2]) -> Result<()> {
    if r[0] > r[1] || r[1] > 64 {
        return Err(Error::invalid(
            field,
            format!("{r:?}"),
            "must be [min, max] with min <= max <= 64",
        ));
    }
    Ok(())
}

impl RandomParams {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let f = |n: &str| format!("{prefix}{n}");
        self.river.validate(&f("river."))?;
        if self.river_pool == 0 || self.river_pool > MAX_RIVER_POOL {
            return Err(Error::invalid(
                f("river_pool"),
                self.river_pool,
                format!("must be from 1 to {MAX_RIVER_POOL}"),
            ));
        }
        if self
            .river
            .seed
            .checked_add(self.river_pool as u64)
            .is_none_or(|end| end > TEST_SEED_BASE)
        {
            return Err(Error::invalid(
                f("river.seed"),
                self.river.seed,
                format!(
                    "plus river_pool must stay below 2^62, where the {:?} split ends",
                    self.split
                ),
            ));
        }
        let points = self.river_pool as f64 * self.river.length / self.river.spacing;
        if points > MAX_POOL_POINTS {
            return Err(Error::invalid(
                f("river_pool"),
                self.river_pool,
                format!(
                    "pool of {points:.0} centreline points (river_pool × river.length / river.spacing) \
                     exceeds {MAX_POOL_POINTS:.0}"
                ),
            ));
        }
        range_usize(&f("static_obstacles"), self.static_obstacles)?;
        range_usize(&f("targets"), self.targets)?;
        for (i, w) in self.encounter_weights.iter().enumerate() {
            within(format_args!("{}[{i}]", f("encounter_weights")), *w, 0.0, 1e6)?;
        }
        if self.targets[1] > 0 && self.encounter_weights.iter().sum::<f64>() <= 0.0 {
            return Err(Error::invalid(
                f("encounter_weights"),
                format!("{:?}", self.encounter_weights),
                "needs a positive weight",
            ));
        }
        within(f("rule_keeping"), self.rule_keeping, 0.0, 1.0)?;
        within(f("agents"), self.agents, 0.0, 1.0)?;
        within(f("max_current"), self.max_current, 0.0, MAX_SPEED)?;
        within(f("obstacle_radius[0]"), self.obstacle_radius[0], 1e-3, 1e3)?;
        if !(self.obstacle_radius[1].is_finite()
            && self.obstacle_radius[1] >= self.obstacle_radius[0]
            && self.obstacle_radius[1] <= 1e3)
        {
            return Err(Error::invalid(
                f("obstacle_radius[1]"),
                self.obstacle_radius[1],
                "must be from obstacle_radius[0] to 1000",
            ));
        }
        within(f("starboard_clearance"), self.starboard_clearance, 0.0, 1e4)?;
        if let Some([lo, hi]) = self.starboard_gap
            && !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi >= lo && hi <= 1e4)
        {
            return Err(Error::invalid(
                f("starboard_gap"),
                format!("[{lo}, {hi}]"),
                "must be [min, max] with 0 <= min <= max <= 10000",
            ));
        }
        within(f("asv_speed"), self.asv_speed, 1e-3, MAX_SPEED)?;
        within(f("asv_station"), self.asv_station, 0.0, crate::river::MAX_LENGTH)?;
        within(f("physics_dt"), self.physics_dt, 1e-3, 1.0)?;
        self.asv_dynamics.validate(self.asv_model, &f("asv_dynamics."))?;
        let per_period = SimParams::default().control_dt / self.physics_dt;
        if (per_period - per_period.round()).abs() > 1e-6 {
            return Err(Error::invalid(
                f("physics_dt"),
                self.physics_dt,
                "must divide the 1 s control period into whole steps",
            ));
        }
        if self.fixed_river.is_none() && self.river.length < self.asv_station + 400.0 {
            return Err(Error::invalid(
                f("river.length"),
                self.river.length,
                "must exceed asv_station by at least 400 m",
            ));
        }
        if self.fixed_river.is_none() && self.river.width_min < 2.0 * self.starboard_clearance {
            return Err(Error::invalid(
                f("river.width_min"),
                self.river.width_min,
                format!(
                    "must be at least twice starboard_clearance ({})",
                    self.starboard_clearance
                ),
            ));
        }
        Ok(())
    }

    /// Builds the river pool, with the generator seed of each river (`None` for a fixed river),
    /// and checks that the ASV can start on every river in it: a setting under which no episode
    /// could be built is refused here, not at some later reset.
    pub fn river_pool(&self) -> Result<Vec<(Option<u64>, Arc<River>)>> {
        self.validate("")?;
        let pool = if let Some(spec) = &self.fixed_river {
            vec![(None, Arc::new(spec.build()?))]
        } else {
            (0..self.river_pool)
                .map(|k| {
                    let seed = self.split.river_seed(self.river.seed, k);
                    let p = GeneratorParams {
                        seed,
                        ..self.river.clone()
                    };
                    p.generate().map(|r| (Some(seed), Arc::new(r)))
                })
                .collect::<Result<Vec<_>>>()?
        };
        for (seed, river) in &pool {
            if let Err(e) = self.asv().place(river) {
                let which = match seed {
                    None => "the `fixed_river`".to_string(),
                    Some(s) => format!("the pool's river of generator seed {s} (see `river.width_min`)"),
                };
                return Err(Error::invalid(
                    "asv_station",
                    self.asv_station,
                    format!("the ASV cannot start there on {which}: {e}"),
                ));
            }
        }
        Ok(pool)
    }

    /// The ASV every episode starts with, on the centreline at `asv_station`.
    fn asv(&self) -> AsvSpec {
        AsvSpec {
            station: Some(self.asv_station),
            speed: self.asv_speed,
            model: self.asv_model,
            ..AsvSpec::default()
        }
    }

    /// Draws one episode: the index of its river in `pool`, and the scenario to build on it.
    pub fn draw<R: Rng>(&self, pool: &[(Option<u64>, Arc<River>)], rng: &mut R) -> Result<(usize, Scenario)> {
        let mut scenario = Scenario::default();
        let k = self.draw_into(pool, rng, &mut scenario)?;
        Ok((k, scenario))
    }

    /// [`RandomParams::draw`] into `scenario`, reusing its lists: once they have room for
    /// `static_obstacles[1]` obstacles and `targets[1]` ships, a draw allocates nothing.
    pub(crate) fn draw_into<R: Rng>(
        &self,
        pool: &[(Option<u64>, Arc<River>)],
        rng: &mut R,
        scenario: &mut Scenario,
    ) -> Result<usize> {
        let k = rng.random_range(0..pool.len());
        let current = Current {
            max_speed: self.max_current * rng.random::<f64>(),
            ..Current::default()
        };
        let river = pool[k].1.clone();
        let len = river.length();
        let s0 = self.asv_station;
        let clear = self.starboard_clearance;
        // Every placement is held to the checks the scenario's build makes (in the water, clear
        // of the banks and of the ASV): one that fails them is redrawn like any other misfit.
        let asv = self.asv().place(&river)?;

        let mut obstacles = std::mem::take(&mut scenario.obstacles);
        obstacles.clear();
        let n_static = rng.random_range(self.static_obstacles[0]..=self.static_obstacles[1]);
        for _ in 0..n_static {
            for _try in 0..TRIES {
                let Some(s) = uniform(rng, s0 + OBSTACLES_FROM, len - OBSTACLES_TO_END) else {
                    break;
                };
                let mut radius = rng.random_range(self.obstacle_radius[0]..=self.obstacle_radius[1]);
                let (hl, hr) = river.half_widths_at(s);
                if obstacles
                    .iter()
                    .any(|o| (o.station.unwrap_or(0.0) - s).abs() < OBSTACLE_SPACING)
                {
                    continue;
                }
                let offset = if let Some([g_lo, g_hi]) = self.starboard_gap {
                    // Tight: a shoal from `gap` off the starboard bank to 3 m past the centreline
                    // blocks the track, leaving only the port side open.
                    let gap = rng.random_range(g_lo..=g_hi);
                    radius = (hr - gap + SHOAL_PAST_CENTRE) / 2.0;
                    if radius < SHOAL_MIN_RADIUS {
                        continue;
                    }
                    -hr + gap + radius
                } else {
                    // Near the ASV's track (the centreline) but leaving the starboard passage.
                    let lo = (-hr + radius + clear).max(-OBSTACLE_OFFSET);
                    let hi = (hl - radius - OBSTACLE_PORT_ROOM).min(OBSTACLE_OFFSET);
                    if lo > hi {
                        continue;
                    }
                    rng.random_range(lo..=hi)
                };
                let spec = ObstacleSpec {
                    position: None,
                    station: Some(s),
                    offset,
                    radius,
                };
                if spec.place(Indexed("obstacles", obstacles.len()), &river, &asv).is_err() {
                    continue;
                }
                obstacles.push(spec);
                break;
            }
        }

        let mut targets = std::mem::take(&mut scenario.targets);
        targets.clear();
        let n_targets = rng.random_range(self.targets[0]..=self.targets[1]);
        let total: f64 = self.encounter_weights.iter().sum();
        for _ in 0..n_targets {
            let mut pick = rng.random::<f64>() * total;
            let kind = self
                .encounter_weights
                .iter()
                .position(|w| {
                    pick -= w;
                    pick < 0.0
                })
                .map_or(TargetKind::Crossing, |k| TargetKind::ALL[k]);
            let conduct = if rng.random::<f64>() < self.rule_keeping {
                Conduct::KeepsRules
            } else {
                Conduct::IgnoresRules
            };
            let spaced = |targets: &[TargetSpec], station: f64| {
                targets
                    .iter()
                    .all(|t| (t.station.unwrap_or(0.0) - station).abs() >= SHIP_SPACING)
                    && obstacles
                        .iter()
                        .all(|o| (o.station.unwrap_or(0.0) - station).abs() >= SHIP_SPACING)
            };
            // Each ship drawn is an agent by chance (drawn only when the chance is positive).
            let agent_or = |conduct: Conduct, rng: &mut R| {
                if self.agents > 0.0 && rng.random::<f64>() < self.agents {
                    Conduct::Agent
                } else {
                    conduct
                }
            };
            let fits = |targets: &[TargetSpec], t: &TargetSpec| {
                t.place(Indexed("targets", targets.len()), &river, &asv).is_ok()
            };
            for _try in 0..TRIES {
                if kind == TargetKind::Crossing {
                    let Some(ferry) = self.draw_ferry(&river, rng) else {
                        continue;
                    };
                    let ferry = TargetSpec {
                        conduct: agent_or(conduct, rng),
                        ..ferry
                    };
                    if spaced(&targets, ferry.station.unwrap_or(0.0)) && fits(&targets, &ferry) {
                        targets.push(ferry);
                        break;
                    }
                    continue;
                }
                let ((lo, hi), direction, speed) = kind.lane(s0, len);
                let station = uniform(rng, lo, hi);
                let Some(station) = station else {
                    break;
                };
                let speed = rng.random_range(speed);
                if station >= len - SHIP_TO_END {
                    continue;
                }
                // Lane offset in the target's own sense (positive to its port).
                let lane = rng.random_range(-LANE_OFFSET..LANE_OFFSET);
                let river_offset = if direction == Direction::Downstream {
                    lane
                } else {
                    -lane
                };
                // The narrowest point between the ASV's start and the target keeps the passage.
                let (a, b) = (s0.min(station), s0.max(station));
                let narrowest = (0..=8)
                    .map(|i| river.half_widths_at(a + (b - a) * i as f64 / 8.0).1)
                    .fold(f64::INFINITY, f64::min);
                if river_offset - 2.0 + narrowest < clear || !spaced(&targets, station) {
                    continue;
                }
                let ship = TargetSpec {
                    station: Some(station),
                    offset: river_offset,
                    direction,
                    speed,
                    lane_offset: lane,
                    conduct: agent_or(conduct, rng),
                    ..TargetSpec::default()
                };
                if !fits(&targets, &ship) {
                    continue;
                }
                targets.push(ship);
                break;
            }
        }

        let mut name = std::mem::take(&mut scenario.name);
        name.clear();
        name.push_str("random");
        *scenario = Scenario {
            name,
            current,
            asv: AsvSpec {
                dynamics: self.asv_dynamics.draw(rng),
                ..self.asv()
            },
            obstacles,
            targets,
            sim: SimParams {
                // The environment's step limit truncates episodes.
                max_time: MAX_TIME,
                dt: self.physics_dt,
                check_every_physics_step: self.check_every_physics_step,
                ..SimParams::default()
            },
            ..Scenario::default()
        };
        Ok(k)
    }

    /// A ferry ahead of the ASV, from a point [`FERRY_BANK_MARGIN`] off one bank to the same off
    /// the other, at 0.6–1.2 m/s, timed so that the ASV, at its speed through the water, gets to
    /// the ferry's station 0.8 to 1.25 times as late as the ferry reaches the ASV's track (the
    /// centreline); `None` when the draw does not fit the river.
    fn draw_ferry<R: Rng>(&self, river: &River, rng: &mut R) -> Option<TargetSpec> {
        let from_left = rng.random::<bool>();
        let speed = rng.random_range(0.6..1.2);
        let lateness = rng.random_range(0.8..1.25);
        // The station from the crossing time, which depends on the width there: two passes,
        // then the start and landing from the width at the station found.
        let ends = |station: f64| {
            let (hl, hr) = river.half_widths_at(station.min(river.length()));
            let (l, r) = (hl - FERRY_BANK_MARGIN, -(hr - FERRY_BANK_MARGIN));
            if from_left { (l, r) } else { (r, l) }
        };
        let mut station = self.asv_station + 150.0;
        for _ in 0..2 {
            let to_track = ends(station).0.abs() / speed;
            station = self.asv_station + self.asv_speed * to_track * lateness;
        }
        let offsets = ends(station);
        let (start, landing) = offsets;
        let in_water = |offset: f64| {
            let p = river.point_at(station, offset);
            super::check_in_water("ferry", "", river, p, (2.0 + 1.0, "radius")).is_ok()
        };
        let fits = station <= river.length() - 100.0
            && station >= self.asv_station + 60.0
            && start.signum() != landing.signum()
            && start.abs() > 2.0 * FERRY_BANK_MARGIN
            && in_water(start)
            && in_water(landing);
        fits.then(|| TargetSpec {
            station: Some(station),
            offset: start,
            speed,
            landing_offset: Some(landing),
            ..TargetSpec::default()
        })
    }
}

/// How far from the banks a ferry of the random family starts and lands, m.
const FERRY_BANK_MARGIN: f64 = 12.0;

/// Tries at each placement before it is left out.
const TRIES: usize = 20;
/// Static obstacles start this far past the ASV's station and end this far before the reach's
/// end, m, and are at least [`OBSTACLE_SPACING`] apart along the river.
const OBSTACLES_FROM: f64 = 150.0;
const OBSTACLES_TO_END: f64 = 100.0;
const OBSTACLE_SPACING: f64 = 80.0;
/// An obstacle's centre stays within this of the centreline, m, and this clear of the port bank.
const OBSTACLE_OFFSET: f64 = 10.0;
const OBSTACLE_PORT_ROOM: f64 = 5.0;
/// A `tight` shoal reaches this far past the centreline, m, and is at least this wide in radius.
const SHOAL_PAST_CENTRE: f64 = 3.0;
const SHOAL_MIN_RADIUS: f64 = 1.0;
/// Target ships start at least this far apart along the river, and from every obstacle, m.
const SHIP_SPACING: f64 = 30.0;
/// A lane-keeping ship keeps a lane within this of the centreline, m, and starts at least this
/// far before the reach's end.
const LANE_OFFSET: f64 = 6.0;
const SHIP_TO_END: f64 = 30.0;

/// The kinds of target ship the random family draws, in the order of `encounter_weights`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TargetKind {
    /// A slower ship ahead, sailing downstream, that the ASV overtakes.
    Overtaking,
    /// A ship ahead sailing upstream.
    HeadOn,
    /// A faster ship astern that overtakes the ASV.
    Overtaken,
    /// A ferry crossing ahead (drawn by `RandomParams::draw_ferry`).
    Crossing,
}

impl TargetKind {
    pub const ALL: [TargetKind; 4] = [
        TargetKind::Overtaking,
        TargetKind::HeadOn,
        TargetKind::Overtaken,
        TargetKind::Crossing,
    ];

    /// The kind's name, as the suites' families are named.
    pub fn name(self) -> &'static str {
        match self {
            TargetKind::Overtaking => "overtaking",
            TargetKind::HeadOn => "head-on",
            TargetKind::Overtaken => "overtaken",
            TargetKind::Crossing => "crossing",
        }
    }

    /// For a lane-keeping kind: the stations it may start at (relative to the ASV's station
    /// `s0` and the reach's length `len`), its direction and its speed range, m/s.
    fn lane(self, s0: f64, len: f64) -> ((f64, f64), Direction, std::ops::Range<f64>) {
        match self {
            TargetKind::Overtaking => ((s0 + 80.0, s0 + 300.0), Direction::Downstream, 0.4..1.5),
            TargetKind::HeadOn => ((s0 + 350.0, len - 50.0), Direction::Upstream, 0.8..2.0),
            TargetKind::Overtaken | TargetKind::Crossing => ((5.0, s0 - 40.0), Direction::Downstream, 3.2..4.0),
        }
    }
}
