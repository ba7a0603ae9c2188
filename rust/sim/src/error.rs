//! The one error type of the crate. Every message names the offending field and its value, so
//! that the Python layer can raise it unchanged as a `ValueError`.

use std::fmt::Display;

/// Errors raised while building rivers, scenarios and worlds, or when stepping with bad input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A field holds a value the simulator cannot use.
    #[error("invalid `{field}` = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    /// A document (TOML, JSON, GeoJSON, CSV) could not be parsed.
    #[error("could not parse {what}: {message}")]
    Parse { what: String, message: String },
    /// A file could not be read.
    #[error("could not read `{path}`: {message}")]
    Io { path: String, message: String },
}

/// Result alias used across the crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An [`Error::Invalid`] for `field` holding `value`.
    pub fn invalid(field: impl Display, value: impl Display, reason: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// An [`Error::Parse`] for the document described by `what`.
    pub fn parse(what: impl Into<String>, message: impl Display) -> Self {
        Error::Parse {
            what: what.into(),
            message: message.to_string(),
        }
    }
}

// The checks take the field's name as anything displayable, so that a name built from an index
// or a prefix (`format_args!`) is only written out when the check fails: validation that passes
// allocates nothing, which keeps a reset allocation-free.

/// A field's name under a prefix (`planner.` and `d_0`), written out only when displayed.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a>(pub &'a str, pub &'a str);

impl Display for Field<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}{}", self.0, self.1)
    }
}

/// Checks that `value` is finite.
pub fn finite(field: impl Display, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(field, value, "must be a finite number"))
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn positive(field: impl Display, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(field, value, "must be a finite number greater than 0"))
    }
}

/// Checks that `value` is finite and not negative.
pub fn non_negative(field: impl Display, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(field, value, "must be a finite number of at least 0"))
    }
}

/// Checks that `value` is finite and within `[lo, hi]`. Upper bounds keep every derived quantity
/// (squares of widths, distances travelled, rewards) finite, so a finite input never yields a
/// non-finite observation or reward.
pub fn within(field: impl Display, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(Error::invalid(
            field,
            value,
            format!("must be a finite number from {lo} to {hi}"),
        ))
    }
}

/// Largest coordinate magnitude accepted anywhere, m (a projected CRS spans well under this).
pub const MAX_COORDINATE: f64 = 1e7;
/// Largest speed accepted for any vessel or current, m/s.
pub const MAX_SPEED: f64 = 50.0;

/// Checks that a buffer or list `field` has length `want`.
pub fn check_len(field: &str, got: usize, want: usize) -> Result<()> {
    if got != want {
        return Err(Error::invalid(
            field,
            format!("length {got}"),
            format!("expected length {want}"),
        ));
    }
    Ok(())
}
