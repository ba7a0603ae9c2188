//! Seeded procedural rivers.
//!
//! The centreline's curvature is a sum of three sinusoids of random wavelength and phase, scaled
//! so that its largest magnitude is `max_curvature`; the width follows knots drawn every
//! `width_knot_spacing` metres, with `w²` eased (cosine) between knots and its slope limited so that the
//! balance controller's geometric feedback `G = w·w′/2` stays below 13 m/rad (docs/design.md §2). The
//! curvature is also capped at `0.5 / half_width`, so the banks, which are offsets of the
//! centreline, never fold over; a final check rejects any crossing and retries with gentler
//! bends.

use super::River;
use crate::error::{Error, Result, within};
use crate::geom::Vec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Largest slope of `w²` along the river, m (`G = slope / 4` ≤ 13 m/rad).
const MAX_WIDTH_SQUARED_SLOPE: f64 = 52.0;

/// Longest generated river, m.
pub const MAX_LENGTH: f64 = 200_000.0;
/// Widest generated river, m.
pub const MAX_WIDTH: f64 = 10_000.0;

/// Parameters of the procedural river generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorParams {
    /// Seed of the river's shape; the same seed gives the same river, bit for bit.
    pub seed: u64,
    /// Centreline length, m.
    pub length: f64,
    /// Narrowest width, m.
    pub width_min: f64,
    /// Widest width, m.
    pub width_max: f64,
    /// Largest centreline curvature, 1/m (further capped by the width).
    pub max_curvature: f64,
    /// Distance between width knots, m.
    pub width_knot_spacing: f64,
    /// Distance between centreline points, m.
    pub spacing: f64,
}

impl Default for GeneratorParams {
    fn default() -> Self {
        GeneratorParams {
            seed: 0,
            length: 1000.0,
            width_min: 60.0,
            width_max: 150.0,
            max_curvature: 1.0 / 150.0,
            width_knot_spacing: 200.0,
            spacing: 1.0,
        }
    }
}

impl GeneratorParams {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let f = |name: &'static str| crate::error::Field(prefix, name);
        within(f("length"), self.length, 1.0, MAX_LENGTH)?;
        within(f("width_min"), self.width_min, 0.1, MAX_WIDTH)?;
        within(f("width_max"), self.width_max, 0.1, MAX_WIDTH)?;
        within(f("max_curvature"), self.max_curvature, 1e-9, 10.0)?;
        within(f("spacing"), self.spacing, 1e-3, MAX_LENGTH)?;
        // One width knot per centreline point at most: the knot count stays bounded by the
        // point count, which is bounded below.
        within(
            f("width_knot_spacing"),
            self.width_knot_spacing,
            self.spacing,
            MAX_LENGTH,
        )?;
        if self.width_max < self.width_min {
            return Err(Error::invalid(
                f("width_max"),
                self.width_max,
                format!("must be at least width_min ({})", self.width_min),
            ));
        }
        if self.length / self.spacing > 1e6 {
            return Err(Error::invalid(
                f("spacing"),
                self.spacing,
                "gives more than a million centreline points",
            ));
        }
        if self.length < 10.0 * self.spacing {
            return Err(Error::invalid(
                f("length"),
                self.length,
                "must be at least ten times `spacing`",
            ));
        }
        Ok(())
    }

    /// Generates the river.
    pub fn generate(&self) -> Result<River> {
        self.validate("")?;
        let mut rng = Pcg64Mcg::seed_from_u64(self.seed);
        let n = (self.length / self.spacing).round() as usize + 1;
        let ds = self.length / (n - 1) as f64;

        // Width knots: w² linear between knots, slope-limited.
        let knots = (self.length / self.width_knot_spacing).ceil().max(1.0) as usize;
        let knot_ds = self.length / knots as f64;
        let mut w2 = Vec::with_capacity(knots + 1);
        let (lo, hi) = (self.width_min.powi(2), self.width_max.powi(2));
        // The eased profile's steepest slope is π/2 times the mean slope between knots.
        let max_step = MAX_WIDTH_SQUARED_SLOPE * knot_ds * 2.0 / std::f64::consts::PI;
        for k in 0..=knots {
            let draw = lo + (hi - lo) * rng.random::<f64>();
            let v = if k == 0 {
                draw
            } else {
                let prev: f64 = w2[k - 1];
                draw.clamp(prev - max_step, prev + max_step)
            };
            w2.push(v);
        }
        let half: Vec<f64> = (0..n)
            .map(|i| {
                let x = i as f64 * ds / knot_ds;
                let k = (x.floor() as usize).min(knots - 1);
                // Cosine easing between knots: no kink in the banks at a knot.
                let t = 0.5 - 0.5 * (std::f64::consts::PI * (x - k as f64)).cos();
                (w2[k] + (w2[k + 1] - w2[k]) * t).sqrt() * 0.5
            })
            .collect();

        // Curvature: three sinusoids, normalised to the cap.
        let waves: Vec<(f64, f64, f64)> = (0..3)
            .map(|_| {
                let wavelength = 200.0 + 600.0 * rng.random::<f64>();
                let phase = TAU * rng.random::<f64>();
                let amp = 0.5 + rng.random::<f64>();
                (TAU / wavelength, phase, amp)
            })
            .collect();
        let raw: Vec<f64> = (0..n)
            .map(|i| {
                let s = i as f64 * ds;
                waves.iter().map(|(k, ph, a)| a * (k * s + ph).sin()).sum()
            })
            .collect();
        let peak = raw.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
        let half_max = half.iter().fold(0.0f64, |m, v| m.max(*v));
        let mut cap = self.max_curvature.min(0.5 / half_max);
        let heading0 = TAU * rng.random::<f64>() - TAU / 2.0;

        for _attempt in 0..6 {
            let mut centre = Vec::with_capacity(n);
            let (mut p, mut psi) = (Vec2::ZERO, heading0);
            for r in &raw {
                centre.push(p);
                let kappa = cap * r / peak;
                // Midpoint rule: the chord of a circular arc of length ds.
                let mid = psi + 0.5 * kappa * ds;
                p += Vec2::new(mid.cos(), mid.sin()) * ds;
                psi += kappa * ds;
            }
            match River::from_centreline(centre, half.clone(), half.clone()) {
                Ok(river) => return Ok(river),
                Err(Error::Invalid { reason, .. }) if reason.contains("cross") => cap *= 0.7,
                Err(e) => return Err(e),
            }
        }
        Err(Error::invalid(
            "max_curvature",
            self.max_curvature,
            "no river without crossing banks could be generated for these parameters",
        ))
    }
}
