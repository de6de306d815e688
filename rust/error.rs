//! The crate's one error type. `python/` (its `mod.rs`) maps it to Python exceptions in one place:
//! [`Error::InvalidInput`] becomes `ValueError`, [`Error::ResetNeeded`] `zagi.ResetNeeded`
//! (a `RuntimeError`), [`Error::Io`] `OSError`, everything else `zagi.ZagiError`.

/// Every failure the flight core reports.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A caller-supplied value is out of its domain; `field` names the argument or field.
    #[error("invalid {field}: {reason}")]
    InvalidInput {
        /// The argument or field that is wrong (e.g. `dt`, `airframe.mass`).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// No trim exists within the airframe's limits; `limit` names the one that binds.
    #[error("no trim within the limits: {limit} would need {required:.4} (limit {bound:.4})")]
    TrimInfeasible {
        /// The limit that the trim would violate (e.g. `delta_t`, `alpha_stall`).
        limit: String,
        /// The value the trim would need.
        required: f64,
        /// The limit's value.
        bound: f64,
    },
    /// A numerical method did not converge or produced a non-finite value.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// An episode was stepped before its first reset or after it ended.
    #[error("reset needed: {0}")]
    ResetNeeded(String),
    /// Reading or writing a file failed.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's or parser's message.
        reason: String,
    },
}

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidInput {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// The one of `all` whose `name` is `s` (exactly); otherwise an error naming `field` and
/// listing the names: the `FromStr` of the crate's name-listed enums.
pub fn by_name<T: Copy>(field: &str, s: &str, all: &[T], name: impl Fn(&T) -> &'static str) -> Result<T> {
    find_name(all, name, s)
        .map_err(|names| Error::invalid(field, format!("unknown {field} '{s}'; expected one of {names}")))
}

/// [`by_name`] for `s` trimmed and in lower case (ASCII); the error calls the value "`what`".
pub fn by_name_ignoring_case<T: Copy>(
    field: &str,
    what: &str,
    s: &str,
    all: &[T],
    name: impl Fn(&T) -> &'static str,
) -> Result<T> {
    let wanted = s.trim().to_ascii_lowercase();
    find_name(all, name, &wanted)
        .map_err(|names| Error::invalid(field, format!("unknown {what} '{s}'; expected one of {names}")))
}

/// The one of `all` named `wanted`; otherwise the names, listed.
fn find_name<T: Copy>(all: &[T], name: impl Fn(&T) -> &'static str, wanted: &str) -> std::result::Result<T, String> {
    match all.iter().find(|t| name(t) == wanted) {
        Some(t) => Ok(*t),
        None => Err(all.iter().map(name).collect::<Vec<_>>().join(", ")),
    }
}

/// Checks that `value` is finite, naming `field` otherwise.
pub fn require_finite(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(field, format!("must be finite, got {value}")))
    }
}

/// `Ok` when `holds`, else an invalid-input error naming `field` with `reason()`.
pub fn require(holds: bool, field: &str, reason: impl FnOnce() -> String) -> Result<()> {
    if holds {
        Ok(())
    } else {
        Err(Error::invalid(field, reason()))
    }
}

/// Checks that `value` is finite and strictly positive, naming `field` otherwise.
pub fn require_positive(field: &str, value: f64) -> Result<f64> {
    require_finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(field, format!("must be positive, got {value}")))
    }
}

/// The field an [`Error::InvalidInput`] names; a panic for any other error (tests only).
#[cfg(test)]
pub(crate) fn field_of(e: Error) -> String {
    match e {
        Error::InvalidInput { field, .. } => field,
        other => panic!("{other}"),
    }
}
