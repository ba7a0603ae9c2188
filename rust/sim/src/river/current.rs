//! The river's current across the channel.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Along-channel current: zero at the banks, strongest mid-channel.
///
/// The speed at normalised lateral position `η = offset / half_width` (on the side the point
/// lies) is `max_speed · (1 − |η|^exponent)`, directed along the centreline tangent; a negative
/// `max_speed` flows upstream. `exponent = 2` is the parabolic profile of laminar channel flow;
/// larger exponents give a flatter, plug-like profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Current {
    /// Mid-channel speed, m/s, positive downstream.
    pub max_speed: f64,
    /// Shape exponent of the cross-channel profile (≥ 1).
    pub exponent: f64,
}

impl Default for Current {
    fn default() -> Self {
        Current {
            max_speed: 0.0,
            exponent: 2.0,
        }
    }
}

impl Current {
    /// Checks the fields, naming the first bad one.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let max = crate::error::MAX_SPEED;
        crate::error::within(format_args!("{prefix}max_speed"), self.max_speed, -max, max)?;
        if !(self.exponent.is_finite() && (1.0..=100.0).contains(&self.exponent)) {
            return Err(Error::invalid(
                format!("{prefix}exponent"),
                self.exponent,
                "must be a finite number from 1 to 100",
            ));
        }
        Ok(())
    }
}
