//! What a backend setting may be: the error naming a refused setting and the range
//! checks every backend's `validate` uses (below the backends, so each can use them).

use crate::BackendKind;
use thermofrac_model::SolverError;

/// A setting a backend's `validate` refuses ([`crate::BackendSettings::validate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsError {
    /// Backend name.
    pub backend: &'static str,
    /// The setting (its field's name).
    pub setting: &'static str,
    /// Its value, as written.
    pub value: String,
    /// What it must be.
    pub expected: &'static str,
}

impl SettingsError {
    pub(crate) fn new(
        backend: BackendKind,
        setting: &'static str,
        value: impl std::fmt::Display,
        expected: &'static str,
    ) -> Self {
        Self {
            backend: backend.name(),
            setting,
            value: value.to_string(),
            expected,
        }
    }
}

impl std::fmt::Display for SettingsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "backend {}: setting {} = {} must be {}",
            self.backend, self.setting, self.value, self.expected
        )
    }
}

impl std::error::Error for SettingsError {}

/// A backend refused for its settings, as the [`SolverError`] that
/// [`BackendKind::create_with`] returns.
impl From<SettingsError> for SolverError {
    fn from(e: SettingsError) -> Self {
        SolverError::Factorisation {
            backend: e.backend,
            reason: format!("setting {} = {} must be {}", e.setting, e.value, e.expected),
        }
    }
}

/// A tolerance: in `(0, 1)`.
pub(crate) fn fraction(
    backend: BackendKind,
    setting: &'static str,
    value: f64,
) -> Result<(), SettingsError> {
    if value > 0.0 && value < 1.0 {
        Ok(())
    } else {
        Err(SettingsError::new(backend, setting, value, "in (0, 1)"))
    }
}

/// A count or a size: at least 1.
pub(crate) fn positive(
    backend: BackendKind,
    setting: &'static str,
    value: usize,
) -> Result<(), SettingsError> {
    if value > 0 {
        Ok(())
    } else {
        Err(SettingsError::new(backend, setting, value, "at least 1"))
    }
}
