//! The observation: its slots' names and their values (the layout is documented in [`super`]).

use crate::colreg::STAND_ON_TOLERANCE;
use crate::geom::{Vec2, wrap_angle};
use crate::planners::ObstacleView;
use crate::river::Frame;
use crate::sensors::{measure_banks, measure_banks_across};
use crate::world::{World, reserve_total};
use std::f64::consts::PI;

use super::tally::Tally;
use super::{Task, TaskConfig};
use serde::Serialize;

/// One observation slot of the environment's contract: its name, what it holds and how it is
/// scaled (the documentation the README's table and `_core.schema()` are made from, and, for a
/// constant scale, the divisor [`Task::observe`] applies).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Slot {
    pub name: &'static str,
    pub meaning: &'static str,
    pub scale: Scale,
    /// What it holds instead for a ferry that is an agent (read along its route; `None`: the
    /// same), scale included.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ferry: Option<&'static str>,
}

/// How a slot's value is scaled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// Divided by `value` `unit`s, which is `value × si` in SI units (`/ 5 m/s`).
    By { value: f64, unit: &'static str, si: f64 },
    /// Written as it is.
    AsIs,
    /// Divided by a quantity of the episode or the configuration, in words.
    Varies(&'static str),
}

impl Scale {
    /// The divisor of a constant scale, in SI units (1 as is).
    pub const fn divisor(&self) -> f64 {
        match self {
            Scale::By { value, si, .. } => *value * *si,
            Scale::AsIs | Scale::Varies(_) => 1.0,
        }
    }
}

impl std::fmt::Display for Scale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Scale::By { value, unit, .. } => write!(f, "/ {value}{unit}"),
            Scale::AsIs => f.write_str("as is"),
            Scale::Varies(how) => f.write_str(how),
        }
    }
}

impl Serialize for Scale {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

const fn slot(name: &'static str, meaning: &'static str, scale: Scale) -> Slot {
    Slot {
        name,
        meaning,
        scale,
        ferry: None,
    }
}

/// A slot that a ferry reads as `ferry` says.
const fn ferry_slot(name: &'static str, meaning: &'static str, scale: Scale, ferry: &'static str) -> Slot {
    Slot {
        ferry: Some(ferry),
        ..slot(name, meaning, scale)
    }
}

const AS_IS: Scale = Scale::AsIs;
const fn metres_per_second(value: f64) -> Scale {
    Scale::By {
        value,
        unit: " m/s",
        si: 1.0,
    }
}
const fn metres(value: f64) -> Scale {
    Scale::By {
        value,
        unit: " m",
        si: 1.0,
    }
}
const fn degrees_per_second(value: f64) -> Scale {
    Scale::By {
        value,
        unit: "°/s",
        si: std::f64::consts::PI / 180.0,
    }
}

/// The slots before the rays, in the order [`Task::observe`] writes them.
pub const OWN: [Slot; OWN_SLOTS] = [
    slot("surge", "surge speed through the water", metres_per_second(5.0)),
    slot("sway", "sway speed", metres_per_second(2.0)),
    slot("yaw_rate", "yaw rate", degrees_per_second(10.0)),
    ferry_slot(
        "heading_error_sin",
        "sine of the heading relative to the river tangent",
        AS_IS,
        "sine of the heading relative to its route (start to landing)",
    ),
    ferry_slot(
        "heading_error_cos",
        "cosine of the heading relative to the river tangent",
        AS_IS,
        "cosine of the heading relative to its route",
    ),
    ferry_slot(
        "offset",
        "lateral offset from the lane, positive to port",
        Scale::Varies("/ local half-width, within ±2"),
        "offset from its route's line, positive to port, / half the route's length, within ±2",
    ),
    ferry_slot(
        "bank_left",
        "closest-point distance to the port bank",
        metres(100.0),
        "closest-point distance to the bank ahead (its landing's), / 100 m",
    ),
    ferry_slot(
        "bank_right",
        "closest-point distance to the starboard bank",
        metres(100.0),
        "closest-point distance to the bank astern (the one it left), / 100 m",
    ),
    slot("bank_rate", "rate of `bank_left − bank_right`", metres_per_second(5.0)),
    slot("current_surge", "water velocity along the body", metres_per_second(2.0)),
    slot(
        "current_sway",
        "water velocity across the body, to port",
        metres_per_second(2.0),
    ),
    ferry_slot(
        "progress",
        "station along the reach",
        Scale::Varies("/ reach length"),
        "distance along its route, / the route's length",
    ),
    slot("last_action", "the previous action", AS_IS),
    slot(
        "stand_on",
        "1 while the ASV must stand on for a ship (overtaken, or crossing with the ship on its port \
         side: from the decision to the CPA or extremis), else 0",
        AS_IS,
    ),
    ferry_slot(
        "stand_on_drift",
        "lateral offset from the track it must then hold (its offset at the decision), positive to \
         port; 0 when not standing on",
        Scale::Varies("/ 5 m (the stand-on tolerance), within ±2"),
        "offset from the track it must then hold (the straight line of its course over ground at \
         the decision), positive to port, / 5 m, within ±2; 0 when not standing on",
    ),
];

/// Each rangefinder ray, `ray_0` the most starboard (`rays` of them).
pub const RAY: Slot = slot(
    "ray_i",
    "rangefinder ray (spread over `ray_fov_deg`, starboard to port) to the banks, obstacles and ships",
    Scale::Varies("/ `ray_range`"),
);

/// The slots of each of the `nearest` obstacles or ships within `sensor_range`, nearest first
/// (`obstacle_k_<name>`; all 0 where there is none).
pub const OBSTACLE: [Slot; OBSTACLE_SLOTS] = [
    slot("x", "position ahead, body frame", Scale::Varies("/ `sensor_range`")),
    slot("y", "position to port, body frame", Scale::Varies("/ `sensor_range`")),
    slot("vx", "velocity relative to the ASV, ahead", metres_per_second(5.0)),
    slot("vy", "velocity relative to the ASV, to port", metres_per_second(5.0)),
    slot("radius", "hull or obstacle radius", metres(10.0)),
    slot("present", "1 if the slot holds an obstacle or ship", AS_IS),
];

/// Number of observation slots before the rays.
pub const OWN_SLOTS: usize = 15;
/// Observation slots per nearest obstacle.
pub const OBSTACLE_SLOTS: usize = 6;
/// Every observation slot is clipped to [−OBS_BOUND, OBS_BOUND] (the scaled values stay within
/// [−2, 2] in any sensible river; the clip only bounds the space).
pub const OBS_BOUND: f32 = 10.0;

/// Names of the observation slots under `config`, in order: [`OWN`], the rays, then each
/// nearest obstacle's [`OBSTACLE`] slots.
pub fn observation_names(config: &TaskConfig) -> Vec<String> {
    let mut names: Vec<String> = OWN.iter().map(|s| s.name.to_string()).collect();
    names.extend((0..config.rays).map(|i| format!("ray_{i}")));
    for k in 0..config.nearest {
        for f in &OBSTACLE {
            names.push(format!("obstacle_{k}_{}", f.name));
        }
    }
    names
}

/// The buffers [`Task::observe`] (and the experts) fill each step, kept so that stepping
/// allocates nothing.
#[derive(Debug, Clone)]
pub(super) struct Scratch {
    /// Every obstacle and ship as a circle, for the rays.
    circles: Vec<(Vec2, f64)>,
    rays: Vec<f64>,
    pub views: Vec<ObstacleView>,
    /// The views within sensor range, by gap, nearest first.
    order: Vec<(f64, usize)>,
}

impl Scratch {
    pub fn new(config: &TaskConfig) -> Scratch {
        Scratch {
            circles: Vec::new(),
            rays: vec![0.0; config.rays],
            views: Vec::new(),
            order: Vec::new(),
        }
    }

    /// Asks the cache for the buffers a step fills.
    pub fn prefetch(&self) {
        crate::prefetch::room(&self.circles);
        crate::prefetch::slice(&self.rays);
        crate::prefetch::room(&self.views);
        crate::prefetch::room(&self.order);
    }

    /// Room for `things` obstacles and ships.
    pub fn reserve(&mut self, things: usize) {
        reserve_total(&mut self.circles, things);
        reserve_total(&mut self.views, things);
        reserve_total(&mut self.order, things);
    }
}

impl Task {
    /// Names of the observation slots, in order.
    pub fn observation_names(&self) -> Vec<String> {
        observation_names(&self.config)
    }

    /// Writes the observation into `out` (length [`Task::observation_size`]).
    pub fn observe(&mut self, out: &mut [f32]) {
        observe(&self.config, &self.world, 0, &self.tally, &mut self.scratch, out);
    }
}

/// Writes agent `own`'s observation (0 the ASV, `i + 1` target ship `i`; see
/// [`World::agents`]) into `out`, its own tally `tally` and `scratch` the reused buffers. For a
/// vessel bound upstream, the channel's direction, its offset's sign, its port and starboard
/// and the station are its own: the slots mean for it what they mean for the ASV.
pub(super) fn observe(
    config: &TaskConfig,
    world: &World,
    own: usize,
    tally: &Tally,
    scratch: &mut Scratch,
    out: &mut [f32],
) {
    debug_assert_eq!(out.len(), config.observation_size());
    let river = world.river();
    let asv = world.vessel(own);
    let st = asv.state;
    let p = st.position();
    let probe = world.probe_of(own);
    let f = probe.frame;
    let vel = world.own_velocity(own);
    let way = way_of(world, own, &f);
    let sensor = world.sim().bank_sensor;
    let banks = match way.to_left {
        None => measure_banks(river, probe, st.psi, vel, world.downstream(own), sensor),
        Some(to_left) => measure_banks_across(river, probe, st.psi, vel, to_left, sensor),
    };
    let err = wrap_angle(st.psi - way.heading);
    // The same cosine and sine as the velocity's, so that still water reads exactly zero.
    let current = vel - asv.ground_velocity(Vec2::ZERO);
    let bearing = asv.bearing();
    let (sn, cs) = (bearing.sin(), bearing.cos());
    let to_body = |v: Vec2| Vec2::new(v.x * cs + v.y * sn, -v.x * sn + v.y * cs);
    let c_body = to_body(current);
    let stand_on = world.stand_on_record_of(own);
    // In OWN's order; each divided by its slot's constant divisor (1 where it has none).
    let own_slots = [
        st.u,
        st.v,
        st.r,
        err.sin(),
        err.cos(),
        (way.offset / way.half).clamp(-2.0, 2.0),
        banks.left,
        banks.right,
        banks.rate,
        c_body.x,
        c_body.y,
        way.progress,
        tally.last_action,
        // Rules 15 and 17: whether it must stand on now, and how far it has drifted from the
        // track it must hold, in stand-on tolerances.
        if stand_on.is_some() { 1.0 } else { 0.0 },
        stand_on.map_or(0.0, |r| {
            (way.sense * (r.departure(&f) / STAND_ON_TOLERANCE)).clamp(-2.0, 2.0)
        }),
    ];
    for ((o, v), slot) in out.iter_mut().zip(own_slots).zip(&OWN) {
        *o = (v / slot.scale.divisor()) as f32;
    }

    let Scratch {
        circles,
        rays,
        views,
        order,
    } = scratch;
    circles.clear();
    circles.extend(world.obstacles().iter().map(|o| (o.position, o.radius)));
    circles.extend(world.others_present(own).map(|v| (v.state.position(), v.radius)));
    let finder = config.rangefinder();
    finder.scan(river, p, st.psi, circles, rays);
    for (o, d) in out[OWN_SLOTS..].iter_mut().zip(rays.iter()) {
        *o = (d / finder.range) as f32;
    }

    let base = OWN_SLOTS + config.rays;
    out[base..].fill(0.0);
    world.obstacle_views_of_into(own, views);
    order.clear();
    order.extend(
        views
            .iter()
            .enumerate()
            .map(|(i, v)| ((v.position - p).length() - v.radius - asv.radius, i))
            .filter(|(gap, _)| *gap <= config.sensor_range),
    );
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (slot, (_, i)) in order.iter().take(config.nearest).enumerate() {
        let v = views[*i];
        let rel = to_body(v.position - p);
        let rel_v = to_body(v.velocity - vel);
        let o = &mut out[base + slot * OBSTACLE_SLOTS..base + (slot + 1) * OBSTACLE_SLOTS];
        let r = config.sensor_range;
        let values = [rel.x / r, rel.y / r, rel_v.x, rel_v.y, v.radius, 1.0];
        for ((o, v), slot) in o.iter_mut().zip(values).zip(&OBSTACLE) {
            *o = (v / slot.scale.divisor()) as f32;
        }
    }
    for o in out.iter_mut() {
        *o = o.clamp(-OBS_BOUND, OBS_BOUND);
    }
}

/// Where an agent is on its way, in its own sense: along the channel in its direction of
/// travel, or, for a ferry, along its [`crate::traffic::Route`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Way {
    /// 1 downstream (and for a ferry), −1 upstream: turns a river offset (positive to the left
    /// looking downstream) into one positive to its own port.
    pub sense: f64,
    /// Offset from its lane, or from its route's line, m, positive to its own port.
    pub offset: f64,
    /// What scales the offset: the half-width on that side, or half the crossing's length, m.
    pub half: f64,
    /// How far it has come: the station, or the distance along its route, m.
    pub station: f64,
    /// Share of the way covered in its direction: of the reach (from its upstream end for a ship
    /// bound downstream, from its downstream end for one bound upstream), or of the crossing.
    pub progress: f64,
    /// The way's heading: the channel's in its direction of travel, or the route's, rad.
    pub heading: f64,
    /// For a ferry, whether it crosses towards the river's left bank; `None` on a lane.
    pub to_left: Option<bool>,
}

/// Agent `own`'s [`Way`] at frame `f` (its own last probe's).
pub(super) fn way_of(world: &World, own: usize, f: &Frame) -> Way {
    if let Some(route) = world.route(own) {
        let p = world.vessel(own).state.position();
        let (length, station) = (route.length().max(1e-9), route.along(p));
        return Way {
            sense: 1.0,
            offset: route.offset(p),
            half: length / 2.0,
            station,
            progress: station / length,
            heading: route.heading(),
            to_left: Some(route.towards_left(f)),
        };
    }
    let down = world.downstream(own);
    let sense = if down { 1.0 } else { -1.0 };
    let offset = sense * f.offset - world.lane(own);
    let (port, starboard) = if down {
        (f.half_left, f.half_right)
    } else {
        (f.half_right, f.half_left)
    };
    let station = f.s / world.river().length();
    Way {
        sense,
        offset,
        half: if offset >= 0.0 { port } else { starboard },
        station: f.s,
        progress: if down { station } else { 1.0 - station },
        heading: if down {
            f.tangent_heading
        } else {
            f.tangent_heading + PI
        },
        to_left: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_scale_is_written_as_the_divisor_it_applies() {
        let by = |name: &str| OWN.iter().chain(&OBSTACLE).find(|s| s.name == name).unwrap().scale;
        assert_eq!(by("surge").to_string(), "/ 5 m/s");
        assert_eq!(by("surge").divisor(), 5.0);
        assert_eq!(by("yaw_rate").to_string(), "/ 10°/s");
        assert_eq!(by("yaw_rate").divisor(), crate::geom::deg(10.0));
        assert_eq!(by("bank_left").to_string(), "/ 100 m");
        assert_eq!(by("radius").divisor(), 10.0);
        assert_eq!(by("present").divisor(), 1.0);
        assert_eq!(by("offset").to_string(), "/ local half-width, within ±2");
        assert_eq!(by("offset").divisor(), 1.0);
    }
}
