//! Traffic: static circular obstacles and target ships.
//!
//! A target ship follows a lane (the centreline plus a lateral offset, positive to its own port)
//! by balance control at constant speed, downstream or upstream. By default it does not avoid
//! anything, as in the source paper's scenarios; it may be given an APF method to avoid the other
//! vessels and obstacles instead.

use crate::geom::Vec2;
use crate::planner::Method;
use crate::vessel::Vessel;

/// A static circular obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre, m.
    pub position: Vec2,
    /// Radius, m.
    pub radius: f64,
}

/// A ship sailing a lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetShip {
    pub vessel: Vessel,
    /// Lane offset from the centreline, m, positive to the ship's own port side.
    pub lane_offset: f64,
    /// Whether it sails downstream (towards increasing station).
    pub downstream: bool,
    /// How it avoids others; `Method::Balance` keeps its lane and ignores them.
    pub avoidance: Method,
    /// False once it has left the reach, run aground or hit an obstacle: it then stays put.
    pub active: bool,
}
