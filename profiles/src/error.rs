//! Errors that point at the file and the field a person has to fix.
use std::fmt;
use std::path::PathBuf;

/// One problem in one profile file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct ProfileError {
    /// The file to open, as a person would type it (`profiles/printers/x.toml`).
    pub file: PathBuf,
    /// Dotted path of the offending field (`extruder.nozzle_diameter_mm`), if any.
    pub field: Option<String>,
    /// What is wrong, in words.
    pub message: String,
}

impl ProfileError {
    pub(crate) fn new(file: impl Into<PathBuf>, field: Option<String>, message: impl Into<String>) -> Self {
        Self { file: file.into(), field, message: message.into() }
    }
}

impl fmt::Display for ProfileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.file.display())?;
        if let Some(field) = &self.field {
            write!(f, "{field}: ")?;
        }
        f.write_str(&self.message)
    }
}

/// Every problem found while loading a set of profiles: loading does not stop
/// at the first bad file, so one `profiles check` run lists everything to fix.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct ProfileErrors(pub Vec<ProfileError>);

impl fmt::Display for ProfileErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, error) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{error}")?;
        }
        Ok(())
    }
}

/// A lookup by name that found nothing.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no {what} profile named `{name}` (available: {})", available.join(", "))]
pub struct NotFound {
    pub what: &'static str,
    pub name: String,
    pub available: Vec<String>,
}
