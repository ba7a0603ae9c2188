//! The vessel models' parameters by name, for scenarios that set them and for the random family
//! that draws them (domain randomisation): each parameter is declared once in the `parameters!`
//! table below — its name, the models it belongs to, its unit, its bounds and what it is — and
//! [`Dynamics`] (values), [`DynamicsRanges`] (ranges to draw from) and [`PARAMETERS`] (the
//! table as data, in `_core.schema()`) are made from it. A parameter left unset keeps the
//! model's default (docs/vessels.md).

use super::ModelKind;
use crate::error::{Error, Result, within};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// One model parameter as the table declares it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Parameter {
    pub name: &'static str,
    /// The models it belongs to.
    pub models: &'static [ModelKind],
    pub unit: &'static str,
    /// The values it may take.
    pub bounds: [f64; 2],
    pub doc: &'static str,
}

macro_rules! parameters {
    ($($(#[doc = $doc:expr])+ $name:ident: [$($model:ident),+], $unit:expr, [$lo:expr, $hi:expr];)+) => {
        /// Values of the vessel model's parameters; `None` keeps the model's default.
        #[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct Dynamics {
            $($(#[doc = $doc])+ #[serde(skip_serializing_if = "Option::is_none")] pub $name: Option<f64>,)+
        }

        /// Ranges `[low, high]` to draw the vessel model's parameters from, uniformly, each
        /// episode; `None` keeps the model's default.
        #[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct DynamicsRanges {
            $($(#[doc = $doc])+ #[serde(skip_serializing_if = "Option::is_none")] pub $name: Option<[f64; 2]>,)+
        }

        /// Number of parameters.
        const COUNT: usize = [$(stringify!($name)),+].len();

        /// Every parameter, in the table's order.
        pub const PARAMETERS: [Parameter; COUNT] = [$(Parameter {
            name: stringify!($name),
            models: &[$(ModelKind::$model),+],
            unit: $unit,
            bounds: [$lo, $hi],
            doc: concat!($($doc),+),
        },)+];

        impl Dynamics {
            /// The values in the order of [`PARAMETERS`].
            fn values(&self) -> [Option<f64>; COUNT] {
                [$(self.$name),+]
            }
        }

        impl DynamicsRanges {
            /// The ranges in the order of [`PARAMETERS`].
            fn ranges(&self) -> [Option<[f64; 2]>; COUNT] {
                [$(self.$name),+]
            }

            /// One draw: each range's value, uniform, in the table's order (nothing is drawn
            /// where no range is set, so a family without ranges draws as before).
            pub fn draw<R: Rng>(&self, rng: &mut R) -> Dynamics {
                let mut pick = |r: Option<[f64; 2]>| r.map(|[lo, hi]| lo + (hi - lo) * rng.random::<f64>());
                Dynamics { $($name: pick(self.$name)),+ }
            }
        }
    };
}

parameters! {
    /// Nomoto gain `K` from yaw-rate demand to yaw rate.
    gain: [Nomoto, Nomoto2], "1", [0.2, 5.0];
    /// First-order Nomoto time constant `T`.
    time_constant: [Nomoto], "s", [0.1, 20.0];
    /// Second-order Nomoto `T₁ T₂`.
    t1_t2: [Nomoto2], "s²", [0.01, 100.0];
    /// Second-order Nomoto `T₁ + T₂`.
    t1_plus_t2: [Nomoto2], "s", [0.1, 40.0];
    /// Second-order Nomoto zero `T₃`.
    t3: [Nomoto2], "s", [0.0, 20.0];
    /// The Otter's hull mass.
    mass: [Otter], "kg", [20.0, 200.0];
    /// The Otter's payload.
    payload: [Otter], "kg", [0.0, 100.0];
    /// The Otter's top speed at full bollard thrust, which sets its surge damping.
    top_speed: [Otter], "m/s", [1.0, 6.0];
    /// The Otter's sway time constant, which sets its sway damping.
    sway_time_constant: [Otter], "s", [0.2, 5.0];
    /// The Otter's yaw time constant, which sets its yaw damping.
    yaw_time_constant: [Otter], "s", [0.2, 5.0];
    /// The Otter's shaft-speed time constant.
    shaft_time_constant: [Otter], "s", [0.01, 1.0];
    /// A factor on both propellers' thrust at every shaft speed.
    thrust_scale: [Otter], "1", [0.3, 3.0];
    /// The Otter's surge-speed loop time constant.
    surge_loop_time_constant: [Otter], "s", [0.5, 10.0];
    /// The Otter's yaw-rate loop time constant.
    yaw_loop_time_constant: [Otter], "s", [0.2, 5.0];
}

/// Checks that `name` belongs to `kind`.
fn belongs(p: &Parameter, kind: ModelKind, field: impl std::fmt::Display) -> Result<()> {
    if p.models.contains(&kind) {
        return Ok(());
    }
    let models: Vec<&str> = p.models.iter().map(|m| m.name()).collect();
    Err(Error::invalid(
        field,
        p.name,
        format!(
            "is a parameter of {}, not of the `{}` model",
            models.join(" and "),
            kind.name()
        ),
    ))
}

impl Dynamics {
    /// Checks each value set: a parameter of `kind`, within its bounds (`prefix` names the
    /// section, e.g. `asv.dynamics.`).
    pub fn validate(&self, kind: ModelKind, prefix: &str) -> Result<()> {
        for (p, v) in PARAMETERS.iter().zip(self.values()) {
            if let Some(v) = v {
                // Written out only for an error: a check that passes allocates nothing.
                belongs(p, kind, format_args!("{prefix}{}", p.name))?;
                within(format_args!("{prefix}{}", p.name), v, p.bounds[0], p.bounds[1])?;
            }
        }
        Ok(())
    }

    /// Whether any parameter of `kind` is set.
    pub fn sets_any(&self, kind: ModelKind) -> bool {
        PARAMETERS
            .iter()
            .zip(self.values())
            .any(|(p, v)| v.is_some() && p.models.contains(&kind))
    }
}

impl DynamicsRanges {
    /// Checks each range set: a parameter of `kind`, `low ≤ high`, both within its bounds.
    pub fn validate(&self, kind: ModelKind, prefix: &str) -> Result<()> {
        for (p, r) in PARAMETERS.iter().zip(self.ranges()) {
            if let Some([lo, hi]) = r {
                let field = format!("{prefix}{}", p.name);
                belongs(p, kind, &field)?;
                within(format_args!("{field}[0]"), lo, p.bounds[0], p.bounds[1])?;
                within(format_args!("{field}[1]"), hi, p.bounds[0], p.bounds[1])?;
                if lo > hi {
                    return Err(Error::invalid(
                        field,
                        format!("[{lo}, {hi}]"),
                        "the low end is above the high end",
                    ));
                }
            }
        }
        Ok(())
    }
}
