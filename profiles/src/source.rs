//! From TOML text to resolved tables: parsing, `inherits`, and remembering
//! which file each value came from so that errors blame the right file.
use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::error::ProfileError;

/// One profile file's text and where it came from.
#[derive(Debug, Clone)]
pub struct Source {
    /// Path as shown in messages.
    pub path: PathBuf,
    /// Profile name (the file stem); what `inherits` and the CLI refer to.
    pub name: String,
    pub text: String,
}

impl Source {
    /// A source named after its file stem.
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        let path = path.into();
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Self { path, name, text: text.into() }
    }
}

/// A profile after inheritance: the merged table and the file each leaf came from.
#[derive(Debug, Clone)]
pub(crate) struct Resolved {
    pub name: String,
    pub path: PathBuf,
    pub table: toml::Table,
    origins: BTreeMap<String, PathBuf>,
}

impl Resolved {
    /// The file that set `field` (or the profile's own file when it set
    /// nothing there, e.g. for a missing field).
    pub fn blame(&self, field: &str) -> PathBuf {
        let mut key = field;
        loop {
            if let Some(file) = self.origins.get(key) {
                return file.clone();
            }
            match key.rfind('.') {
                Some(dot) => key = &key[..dot],
                None => return self.path.clone(),
            }
        }
    }
}

struct Parsed {
    path: PathBuf,
    table: toml::Table,
    inherits: Option<String>,
}

/// Parses every source and resolves `inherits` chains. Returns the profiles
/// that resolved and the errors of those that did not.
pub(crate) fn resolve_all(sources: &[Source]) -> (Vec<Resolved>, Vec<ProfileError>) {
    let mut errors = Vec::new();
    let mut parsed: BTreeMap<String, Parsed> = BTreeMap::new();
    for source in sources {
        if let Some(problem) = name_problem(&source.name) {
            errors.push(ProfileError::new(&source.path, None, problem));
            continue;
        }
        if let Some(existing) = parsed.get(&source.name) {
            errors.push(ProfileError::new(
                &source.path,
                None,
                format!("profile name `{}` is already used by {}", source.name, existing.path.display()),
            ));
            continue;
        }
        match parse(source) {
            Ok(p) => {
                parsed.insert(source.name.clone(), p);
            }
            Err(e) => errors.push(e),
        }
    }

    let mut done: BTreeMap<String, Result<Resolved, ()>> = BTreeMap::new();
    for name in parsed.keys() {
        let mut chain = Vec::new();
        // The outcome is kept in `done`; failures are already in `errors`.
        let _outcome = resolve_one(name, &parsed, &mut done, &mut chain, &mut errors);
    }
    let resolved = done.into_values().filter_map(Result::ok).collect();
    (resolved, errors)
}

fn name_problem(name: &str) -> Option<String> {
    let ok = !name.is_empty()
        && name.chars().next().is_some_and(|c| c.is_ascii_lowercase() || c.is_ascii_digit())
        && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || matches!(c, '-' | '_' | '.'));
    (!ok).then(|| format!("profile file name `{name}` must be lower-case letters, digits, `-`, `_` or `.`"))
}

fn parse(source: &Source) -> Result<Parsed, ProfileError> {
    let mut table: toml::Table = source.text.parse().map_err(|e: toml::de::Error| {
        let at = e.span().map(|span| {
            let line = source.text[..span.start.min(source.text.len())].lines().count().max(1);
            format!(" (line {line})")
        });
        ProfileError::new(&source.path, None, format!("not valid TOML{}: {}", at.unwrap_or_default(), e.message()))
    })?;
    let inherits = match table.remove("inherits") {
        None => None,
        Some(toml::Value::String(parent)) => Some(parent),
        Some(other) => {
            return Err(ProfileError::new(
                &source.path,
                Some("inherits".into()),
                format!("must be the name of another profile as a string, got {}", other.type_str()),
            ));
        }
    };
    Ok(Parsed { path: source.path.clone(), table, inherits })
}

fn resolve_one(
    name: &str,
    parsed: &BTreeMap<String, Parsed>,
    done: &mut BTreeMap<String, Result<Resolved, ()>>,
    chain: &mut Vec<String>,
    errors: &mut Vec<ProfileError>,
) -> Result<Resolved, ()> {
    if let Some(result) = done.get(name) {
        return result.clone();
    }
    let me = &parsed[name];
    if let Some(start) = chain.iter().position(|n| n == name) {
        let mut cycle: Vec<&str> = chain[start..].iter().map(String::as_str).collect();
        cycle.push(name);
        errors.push(ProfileError::new(
            &me.path,
            Some("inherits".into()),
            format!("inheritance cycle: {}", cycle.join(" -> ")),
        ));
        // Every member of the cycle fails; record it so they are not reported twice.
        for member in &chain[start..] {
            done.insert(member.clone(), Err(()));
        }
        return Err(());
    }

    let mut own_origins = BTreeMap::new();
    record_origins(&me.table, "", &me.path, &mut own_origins);
    let result = match &me.inherits {
        None => {
            Ok(Resolved { name: name.to_owned(), path: me.path.clone(), table: me.table.clone(), origins: own_origins })
        }
        Some(parent) if !parsed.contains_key(parent) => {
            let available: Vec<&str> = parsed.keys().map(String::as_str).filter(|n| *n != name).collect();
            errors.push(ProfileError::new(
                &me.path,
                Some("inherits".into()),
                format!("no profile named `{parent}` to inherit from (available: {})", available.join(", ")),
            ));
            Err(())
        }
        Some(parent) => {
            chain.push(name.to_owned());
            let base = resolve_one(parent, parsed, done, chain, errors);
            chain.pop();
            if done.get(name).is_some_and(Result::is_err) {
                // Part of a cycle found further down.
                return Err(());
            }
            base.map(|mut base| {
                merge(&mut base.table, &me.table);
                base.origins.extend(own_origins);
                Resolved { name: name.to_owned(), path: me.path.clone(), table: base.table, origins: base.origins }
            })
        }
    };
    done.insert(name.to_owned(), result.clone());
    result
}

fn record_origins(table: &toml::Table, prefix: &str, file: &PathBuf, out: &mut BTreeMap<String, PathBuf>) {
    for (key, value) in table {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        if let toml::Value::Table(inner) = value {
            record_origins(inner, &path, file, out);
        }
        out.insert(path, file.clone());
    }
}

/// Deep merge: tables merge key by key, anything else in `child` replaces the base.
fn merge(base: &mut toml::Table, child: &toml::Table) {
    for (key, value) in child {
        match (base.get_mut(key), value) {
            (Some(toml::Value::Table(base_inner)), toml::Value::Table(child_inner)) => merge(base_inner, child_inner),
            _ => {
                base.insert(key.clone(), value.clone());
            }
        }
    }
}
