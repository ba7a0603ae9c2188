//! `asv-sim`: the simulation core of asv-gym.
//!
//! An autonomous surface vessel (ASV) sails a river among static obstacles and target ships. The
//! crate holds everything that simulates: river geometry and its arc-length frame ([`river`]),
//! vessel dynamics and the heading autopilot ([`vessel`]), traffic ([`traffic`]), on-board
//! measurements ([`sensors`]), the planners ([`planners`]: the source paper's potential fields,
//! velocity obstacles and scenario-based MPC, every [`planners::Method`]), COLREGs encounter
//! analysis and verdicts ([`colreg`]), scenario specifications ([`scenario`]), one episode's state
//! ([`world`]), the reinforcement-learning task and its contract ([`task`], [`task::schema`]), a
//! batch of tasks ([`batch`]) and frames ([`render`]). It knows nothing of Python; `asv-py` wraps
//! it. The modules import downwards only, in the layers `tests/test_layers.py` declares.
//!
//! Conventions used everywhere: positions in metres with x east and y north; headings in radians,
//! counter-clockwise positive from east (so a positive heading change turns to port, a negative
//! one to starboard); lateral offsets positive to the left of the river's downstream direction.

pub mod batch;
pub mod colreg;
pub mod error;
pub mod geom;
pub mod multi_batch;
pub mod planners;
mod prefetch;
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
