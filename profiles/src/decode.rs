//! Typed decoding of a resolved table, with serde's messages rewritten into
//! ones that name the field and, where the type was wrong, the unit expected.
use std::fmt::Write as _;

use serde::de::DeserializeOwned;

use crate::error::ProfileError;
use crate::source::Resolved;
use crate::validate::{Checker, Validate};

/// Decodes `table` as `T` and runs its range checks.
pub(crate) fn decode<T: DeserializeOwned + Validate>(
    profile: &Resolved,
    table: toml::Table,
) -> Result<T, Vec<ProfileError>> {
    let value: T = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let (field, message) = explain(&path, &e.inner().to_string());
        vec![ProfileError::new(profile.blame(&field), non_empty(field), message)]
    })?;
    let mut checker = Checker::default();
    value.validate(&mut checker);
    let problems = checker.into_problems();
    if problems.is_empty() {
        Ok(value)
    } else {
        Err(problems
            .into_iter()
            .map(|(field, message)| ProfileError::new(profile.blame(&field), non_empty(field), message))
            .collect())
    }
}

fn non_empty(s: String) -> Option<String> {
    (!s.is_empty()).then_some(s)
}

/// `path.key`, unless serde's path already ends in `key` (it does for unknown fields).
fn join(path: &str, key: &str) -> String {
    if path.is_empty() || path == key {
        key.to_owned()
    } else if path.ends_with(&format!(".{key}")) {
        path.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

/// Turns serde's wording into (field path, message).
fn explain(path: &str, raw: &str) -> (String, String) {
    let raw = raw.trim();
    if let Some(rest) = raw.strip_prefix("missing field `") {
        let key = rest.split('`').next().unwrap_or_default();
        return (join(path, key), "missing: this field is required".into());
    }
    if let Some(rest) = raw.strip_prefix("unknown field `") {
        let key = rest.split('`').next().unwrap_or_default();
        let expected: Vec<&str> =
            rest.split('`').skip(1).filter(|s| !s.contains(',') && !s.trim().is_empty()).map(str::trim).collect();
        let expected: Vec<&str> = expected.into_iter().filter(|s| !s.starts_with("expected")).collect();
        let mut message = "unknown field".to_owned();
        if let Some(similar) = same_stem(key, &expected) {
            let _ = write!(
                message,
                "; did you mean `{similar}`? (the unit is part of the field name: {})",
                unit_of(similar).unwrap_or("see the field name")
            );
        } else if !expected.is_empty() {
            let _ = write!(message, "; expected one of: {}", expected.join(", "));
        }
        return (join(path, key), message);
    }
    if let Some(rest) = raw.strip_prefix("invalid type: ") {
        let got = rest.split(", expected").next().unwrap_or(rest);
        let key = path.rsplit('.').next().unwrap_or(path);
        let message = match unit_of(key) {
            Some(unit)
                if rest.contains("expected f64") || rest.contains("expected u") || rest.contains("expected i") =>
            {
                format!("expected a plain number in {unit} (the unit is in the field name), got {got}")
            }
            _ => format!(
                "wrong type: got {got}, expected{}",
                rest.split(", expected").nth(1).unwrap_or(" something else")
            ),
        };
        return (path.to_owned(), message);
    }
    (path.to_owned(), raw.to_owned())
}

/// A field that differs from `key` only in its unit suffix, e.g.
/// `nozzle_diameter_in` for `nozzle_diameter_mm`.
fn same_stem<'a>(key: &str, expected: &[&'a str]) -> Option<&'a str> {
    let stem = |s: &str| -> String {
        let mut s = s.to_owned();
        for unit in UNITS.iter().map(|(suffix, _)| *suffix) {
            if let Some(stripped) = s.strip_suffix(unit) {
                s = stripped.to_owned();
                break;
            }
        }
        s
    };
    let key_stem = stem(key);
    let key_prefix = key.rsplit_once('_').map_or(key, |(head, _)| head);
    expected.iter().copied().find(|candidate| {
        *candidate != key
            && (stem(candidate) == key_stem
                || stem(candidate) == key_prefix
                || candidate.starts_with(&format!("{key}_")))
    })
}

/// Unit suffixes in field names, longest first so `_mm_s2` wins over `_s2`.
const UNITS: &[(&str, &str)] = &[
    ("_mm_s2", "mm/s²"),
    ("_mm_s", "mm/s"),
    ("_g_cm3", "g/cm³"),
    ("_mm3", "mm³"),
    ("_mpa", "MPa"),
    ("_gpa", "GPa"),
    ("_percent", "percent"),
    ("_deg", "degrees"),
    ("_mm", "mm"),
    ("_um", "µm"),
    ("_c", "°C"),
    ("_s", "seconds"),
    ("_ms", "milliseconds"),
    ("_w", "W"),
    ("_n", "N"),
];

fn unit_of(key: &str) -> Option<&'static str> {
    UNITS.iter().find(|(suffix, _)| key.ends_with(suffix)).map(|(_, unit)| *unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_suffixes_are_recognised() {
        assert_eq!(unit_of("nozzle_diameter_mm"), Some("mm"));
        assert_eq!(unit_of("travel_mm_s"), Some("mm/s"));
        assert_eq!(unit_of("print_acceleration_mm_s2"), Some("mm/s²"));
        assert_eq!(unit_of("baud_rate"), None);
    }

    #[test]
    fn a_field_with_another_unit_is_matched_to_ours() {
        assert_eq!(
            same_stem("nozzle_diameter_in", &["nozzle_diameter_mm", "filament_diameter_mm"]),
            Some("nozzle_diameter_mm")
        );
        assert_eq!(same_stem("nozzle_diameter", &["nozzle_diameter_mm"]), Some("nozzle_diameter_mm"));
        assert_eq!(same_stem("colour", &["nozzle_diameter_mm"]), None);
    }
}
