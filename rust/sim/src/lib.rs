//! `asv-sim`: the simulation core of asv-gym.
//!
//! An autonomous surface vessel (ASV) sails a river among static obstacles and target ships. The
//! crate holds everything that simulates: river geometry and its arc-length frame ([`river`]),
//! vessel dynamics and the heading autopilot ([`vessel`]), traffic ([`traffic`]), on-board
//! measurements ([`sensors`]), the artificial potential field planners of the source paper
//! ([`planners`]), COLREGs encounter analysis ([`colreg`]), scenario specifications ([`scenario`])
//! and one episode's state ([`world`]). It knows nothing of Python; `asv-py` wraps it.
//!
//! Conventions used everywhere: positions in metres with x east and y north; headings in radians,
//! counter-clockwise positive from east (so a positive heading change turns to port, a negative
//! one to starboard); lateral offsets positive to the left of the river's downstream direction.

pub mod batch;
pub mod colreg;
pub mod error;
pub mod geom;
pub mod planners;
pub mod render;
pub mod river;
pub mod scenario;
pub mod sensors;
pub mod task;
pub mod traffic;
pub mod vessel;
pub mod world;

pub use error::{Error, Result};
pub use geom::Vec2;
