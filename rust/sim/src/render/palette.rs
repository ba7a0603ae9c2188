//! The project's colours, declared once: the frames draw with them, and the Python figures
//! (trajectories, the benchmark report) read them from `_core.palette()`, so that a
//! ship that must give way is the same colour in a frame, a still and a chart.

use serde::Serialize;

/// A named colour and what it marks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Swatch {
    pub name: &'static str,
    pub rgb: [u8; 3],
    pub marks: &'static str,
}

const fn swatch(name: &'static str, rgb: [u8; 3], marks: &'static str) -> Swatch {
    Swatch { name, rgb, marks }
}

pub const LAND: Swatch = swatch("land", [214, 200, 160], "land");
pub const WATER: Swatch = swatch("water", [150, 196, 230], "water");
pub const BANK: Swatch = swatch("bank", [120, 80, 40], "a bank");
pub const CENTRELINE: Swatch = swatch("centreline", [110, 140, 170], "the river's centreline");
pub const ASV: Swatch = swatch("asv", [20, 60, 220], "the ASV");
pub const TRACK: Swatch = swatch("track", [30, 80, 200], "the ASV's track");
pub const GIVE_WAY: Swatch = swatch("give_way", [235, 140, 0], "a ship that must keep out of the ASV's way");
pub const STAND_ON: Swatch = swatch("stand_on", [200, 30, 60], "a ship the ASV must keep out of the way of");
pub const NO_DUTY: Swatch = swatch("no_duty", [120, 100, 140], "a ship with no encounter decided");
pub const OBSTACLE: Swatch = swatch("obstacle", [55, 55, 55], "a static obstacle");
pub const NEAR_MISS: Swatch = swatch(
    "near_miss",
    [90, 90, 90],
    "the ring inside which the ASV's centre is a near miss (d_0 beyond both hulls)",
);
pub const RAY: Swatch = swatch("ray", [40, 150, 70], "a rangefinder ray, to what it hit");
pub const KEPT: Swatch = swatch("kept", [0, 120, 40], "a rule kept");
pub const BROKEN: Swatch = swatch("broken", [200, 0, 0], "a rule broken");
pub const INK: Swatch = swatch("ink", [20, 20, 30], "text");
pub const PAPER: Swatch = swatch("paper", [255, 255, 255], "the panel behind text");

/// Every colour, in the order of a legend.
pub const PALETTE: [Swatch; 16] = [
    ASV, TRACK, GIVE_WAY, STAND_ON, NO_DUTY, OBSTACLE, NEAR_MISS, RAY, KEPT, BROKEN, BANK, CENTRELINE, WATER, LAND,
    INK, PAPER,
];
