//! The Otter's two propellers: their thrust–speed curves, speed limits and time constant, and
//! the control allocation from a surge force and a yaw moment to their commanded speeds, as in
//! `otter.py` (Fossen's Python Vehicle Simulator, commit c717e07; bollard-pull data of the
//! Maritime Robotics Otter).

use super::hull::G;

/// The pair of propellers, port and starboard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Propellers {
    /// Thrust per `n|n|` ahead and astern, N·s² (half the bollard coefficients 0.02216 and
    /// 0.01289 of the pair).
    pub k_ahead: f64,
    pub k_astern: f64,
    /// Shaft-speed limits, rad/s: the speeds of 24.4 kg·g of bollard thrust ahead and 13.6 kg·g
    /// astern for the pair.
    pub n_max: f64,
    pub n_min: f64,
    /// Distance of each propeller from the centreline, m.
    pub arm: f64,
    /// Time constant of the shaft speed, s.
    pub time_constant: f64,
}

impl Default for Propellers {
    fn default() -> Self {
        let (k_ahead, k_astern) = (0.02216 / 2.0, 0.01289 / 2.0);
        Propellers {
            k_ahead,
            k_astern,
            n_max: (0.5 * 24.4 * G / k_ahead).sqrt(),
            n_min: -(0.5 * 13.6 * G / k_astern).sqrt(),
            arm: 0.395,
            time_constant: 0.1,
        }
    }
}

impl Propellers {
    /// Thrust of one propeller turning at `n` rad/s (held to its limits), N.
    pub fn thrust(&self, n: f64) -> f64 {
        let n = n.clamp(self.n_min, self.n_max);
        if n > 0.0 {
            self.k_ahead * n * n
        } else {
            -self.k_astern * n * n
        }
    }

    /// Surge force and yaw moment (positive to port) of the port and starboard propellers at
    /// `n = [port, starboard]`.
    pub fn force(&self, n: [f64; 2]) -> (f64, f64) {
        let (port, starboard) = (self.thrust(n[0]), self.thrust(n[1]));
        (port + starboard, self.arm * (starboard - port))
    }

    /// The shaft speeds `[port, starboard]` that give surge force `x` and yaw moment `n`:
    /// `otter.py`'s allocation (the two thrusts from the force and moment, each shaft speed from
    /// its thrust curve — here ahead or astern, where `otter.py` inverts both with the ahead one),
    /// with the yaw moment first where a shaft would pass its limit: the thrust they share is
    /// moved until both fit, keeping their difference (so a hard turn costs speed, not the turn),
    /// and only a difference larger than the two can give at all is cut. Never past the limits,
    /// whatever `x` and `n`.
    pub fn allocate(&self, x: f64, n: f64) -> [f64; 2] {
        let most = self.k_ahead * self.n_max * self.n_max;
        let least = -self.k_astern * self.n_min * self.n_min;
        let span = 0.5 * (most - least);
        // `max` and `min`, not `clamp`: the bounds meet at the largest moment, and rounding
        // must not leave them crossed (nor a NaN panic).
        let half = (0.5 * n / self.arm).max(-span).min(span);
        let (lo, hi) = (least + half.abs(), most - half.abs());
        let mean = (0.5 * x).max(lo).min(hi.max(lo));
        let each = |t: f64| {
            let n = if t >= 0.0 {
                (t / self.k_ahead).sqrt()
            } else {
                -(-t / self.k_astern).sqrt()
            };
            n.max(self.n_min).min(self.n_max)
        };
        [each(mean - half), each(mean + half)]
    }
}
