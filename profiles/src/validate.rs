//! Range checks run once at load, after the types have been decoded.
//!
//! Every check names its field by the dotted path a person sees in the TOML
//! file, so an error can say exactly what to change.

/// Collects the problems of one profile.
#[derive(Debug, Default)]
pub struct Checker {
    prefix: Vec<&'static str>,
    problems: Vec<(String, String)>,
}

impl Checker {
    /// Checks the fields of a nested table, with their path prefixed by `name`.
    pub fn section(&mut self, name: &'static str, check: impl FnOnce(&mut Self)) {
        self.prefix.push(name);
        check(self);
        self.prefix.pop();
    }

    /// Records a problem with `field` (relative to the current section).
    pub fn fail(&mut self, field: &str, message: impl Into<String>) {
        let mut path = self.prefix.join(".");
        if !field.is_empty() {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(field);
        }
        self.problems.push((path, message.into()));
    }

    /// `value` must be finite and strictly positive.
    pub fn positive(&mut self, field: &str, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.fail(field, format!("must be > 0, got {value}"));
        }
    }

    /// `value` must be finite and not negative.
    pub fn non_negative(&mut self, field: &str, value: f64) {
        if !(value.is_finite() && value >= 0.0) {
            self.fail(field, format!("must be >= 0, got {value}"));
        }
    }

    /// `value` must lie in `[min, max]`.
    pub fn within(&mut self, field: &str, value: f64, min: f64, max: f64) {
        // A sign slip is the common mistake; say the simplest true thing about it.
        if min > 0.0 && value <= 0.0 {
            self.fail(field, format!("must be > 0, got {value}"));
        } else if min == 0.0 && value < 0.0 {
            self.fail(field, format!("must be >= 0, got {value}"));
        } else if !(value.is_finite() && (min..=max).contains(&value)) {
            self.fail(field, format!("must be between {min} and {max}, got {value}"));
        }
    }

    /// Integer version of [`Checker::within`].
    pub fn within_int(&mut self, field: &str, value: u64, min: u64, max: u64) {
        if !(min..=max).contains(&value) {
            self.fail(field, format!("must be between {min} and {max}, got {value}"));
        }
    }

    pub(crate) fn into_problems(self) -> Vec<(String, String)> {
        self.problems
    }
}

/// Types that know their own valid ranges.
pub trait Validate {
    fn validate(&self, check: &mut Checker);
}
