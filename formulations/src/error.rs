//! The crate's error type.

/// Everything that can go wrong in `smpc-formulations`.
///
/// How a solve *ended* (optimal, time-limited, fallback, ...) is not an error: it is a
/// [`crate::report::SolveStatus`]. Errors are reserved for input that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A field of the input has a value that cannot be used.
    #[error("invalid `{field}`: {problem}")]
    InvalidField {
        /// Dotted path of the offending field, e.g. `robots[2].x_m`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// The solver could not be set up (not a failed solve: see `SolveStatus`).
    #[error("solver set-up failed: {0}")]
    Solver(String),
    /// A remote planner could not be reached or failed to answer (network, server): neither
    /// the input's fault nor a solve's outcome.
    #[error("planner unavailable: {0}")]
    Unavailable(String),
    /// A broken invariant of this crate: a bug of ours, not of the input.
    #[error("internal error: {0}")]
    Internal(String),
}

impl Error {
    /// Shorthand for [`Error::InvalidField`].
    pub fn invalid(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Error::InvalidField {
            field: field.into(),
            problem: problem.into(),
        }
    }

    /// The same error with a field that starts with `from` named from `to` instead
    /// (`path[3].x_m` as `tracks[1].path[3].x_m`); other errors unchanged.
    pub fn renamed(self, from: &str, to: &str) -> Self {
        match self {
            Error::InvalidField { field, problem } => match field.strip_prefix(from) {
                Some(rest) => Error::invalid(format!("{to}{rest}"), problem),
                None => Error::InvalidField { field, problem },
            },
            other => other,
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite.
pub fn check_finite(field: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be a finite number, got {value}"),
        ))
    }
}

/// Largest magnitude of a coordinate, a length or an angle the crate takes (1000 km, or as
/// many radians): far beyond any arena, and far from where squared distances overflow.
pub const MAX_MAGNITUDE: f64 = 1e6;

/// Checks that a coordinate, length or angle is finite and at most [`MAX_MAGNITUDE`] in
/// magnitude.
pub fn check_coordinate(field: &str, value: f64) -> Result<()> {
    check_finite(field, value)?;
    if value.abs() <= MAX_MAGNITUDE {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be at most {MAX_MAGNITUDE:e} in magnitude, got {value}"),
        ))
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<()> {
    check_finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be > 0, got {value}")))
    }
}

/// Checks that `value` is finite and lies in `lo..=hi` (a physical quantity's plausible
/// range, in the field's unit).
pub fn check_between(field: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    check_finite(field, value)?;
    check_range(field, value, lo, hi)
}

/// Checks that a count (or any value) lies in `lo..=hi`.
pub fn check_range<T: PartialOrd + Copy + std::fmt::Display>(
    field: &str,
    value: T,
    lo: T,
    hi: T,
) -> Result<()> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be in {lo}..={hi}, got {value}"),
        ))
    }
}

/// Checks that `value` is finite and not negative.
pub fn check_non_negative(field: &str, value: f64) -> Result<()> {
    check_finite(field, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be >= 0, got {value}")))
    }
}
