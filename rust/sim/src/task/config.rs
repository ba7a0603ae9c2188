//! The task's settings: everything but the scenario.

use crate::error::{Error, Result, non_negative, positive, within};
use crate::geom::deg;
use crate::sensors::Rangefinder;
use serde::{Deserialize, Serialize};

use super::observation::{OBSTACLE_SLOTS, OWN_SLOTS};
use super::reward::{MAX_REWARD_WEIGHT, RewardWeights};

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

    /// The rangefinder these settings describe.
    pub fn rangefinder(&self) -> Rangefinder {
        Rangefinder {
            count: self.rays,
            fov: deg(self.ray_fov_deg),
            range: self.ray_range,
        }
    }
}
