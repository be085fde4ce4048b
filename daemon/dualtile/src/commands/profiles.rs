//! `dualtile profiles list|show|check`.
use std::io::Write as _;
use std::path::Path;

use anyhow::Context as _;
use dualtile_profiles::ProfileSet;

use crate::cli::ProfilesCommand;
use crate::failure::Failure;

pub fn run(command: ProfilesCommand) -> Result<(), Failure> {
    match command {
        ProfilesCommand::List { dir } => list(&load(dir.as_deref())?),
        ProfilesCommand::Show { name, dir } => show(&load(dir.as_deref())?, &name),
        ProfilesCommand::Check { path } => check(path.as_deref()),
    }
}

/// Shipped profiles, or `dir` layered over them.
pub fn load(dir: Option<&Path>) -> Result<ProfileSet, Failure> {
    match dir {
        None => ProfileSet::builtin(),
        Some(dir) => ProfileSet::load_over_builtin(dir),
    }
    .map_err(Failure::user)
}

fn list(set: &ProfileSet) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    let rows = set
        .printers()
        .map(|p| (p.name.as_str(), p.profile.kind(), p.profile.display_name()))
        .chain(set.materials().map(|m| (m.name.as_str(), m.profile.kind(), m.profile.display_name())));
    writeln!(out, "{:<20} {:<9} DESCRIPTION", "NAME", "KIND").context("writing to stdout")?;
    for (name, kind, display) in rows {
        writeln!(out, "{name:<20} {kind:<9} {display}").context("writing to stdout")?;
    }
    Ok(())
}

fn show(set: &ProfileSet, name: &str) -> Result<(), Failure> {
    let text = if let Ok(printer) = set.printer(name) {
        toml::to_string_pretty(&printer.profile)
    } else {
        let material = set.material(name).map_err(|_| {
            let mut names: Vec<&str> = set.printers().map(|p| p.name.as_str()).collect();
            names.extend(set.materials().map(|m| m.name.as_str()));
            Failure::user(format!("no profile named `{name}` (available: {})", names.join(", ")))
        })?;
        toml::to_string_pretty(&material.profile)
    }
    .context("serialising the profile")?;
    print!("{text}");
    Ok(())
}

fn check(path: Option<&Path>) -> Result<(), Failure> {
    let set = load(path)?;
    let printers = set.printers().count();
    let materials = set.materials().count();
    println!("ok: {printers} machine profiles and {materials} material profiles are valid");
    Ok(())
}
