//! Printer, cutter and material profiles as data.
//!
//! Profiles are TOML files under `profiles/printers/` and `profiles/materials/`
//! (shipped ones are embedded in the library). Every field carries its unit in
//! its name, unknown fields are refused, ranges are checked at load, and a
//! profile may start from another with `inherits = "name"`. Every error names
//! the file and the field to fix:
//!
//! ```text
//! profiles/printers/x.toml: extruder.nozzle_diameter_mm: must be > 0, got -0.4
//! ```
mod decode;
mod error;
mod fabrication;
mod material;
mod printer;
mod source;
mod validate;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use error::{NotFound, ProfileError, ProfileErrors};
pub use fabrication::Fabrication;
pub use material::{Cooling, Exposure, Filament, FilamentTemperatures, Material, Mechanical, Resin, Sheet};
pub use printer::{
    Bed, DisplayOrientation, Extruder, FdmPrinter, Firmware, FirmwareFlavor, FlowControl, GCODE_PLACEHOLDERS,
    GcodeTemplates, InfillPattern, LaserBed, LaserCutter, LaserMaterial, LaserOperation, Layers, MachineLimits,
    OperationColors, PrintDefaults, Printer, Retraction, SlaDisplay, SlaLayers, SlaPrinter, SlaSupports, SlaTiming,
    Speeds,
};
pub use source::Source;

include!(concat!(env!("OUT_DIR"), "/builtin.rs"));

/// A loaded profile with its name and the file it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Named<T> {
    pub name: String,
    pub file: PathBuf,
    pub profile: T,
}

/// A consistent set of machine and material profiles.
#[derive(Debug, Clone, Default)]
pub struct ProfileSet {
    printers: BTreeMap<String, Named<Printer>>,
    materials: BTreeMap<String, Named<Material>>,
}

impl ProfileSet {
    /// The profiles shipped with dualtile.
    pub fn builtin() -> Result<Self, ProfileErrors> {
        Self::from_sources(&builtin_sources())
    }

    /// Profiles from a file or a folder (searched recursively for `*.toml`),
    /// layered over the shipped ones: a file named like a shipped profile
    /// replaces it, and `inherits` may name shipped profiles.
    pub fn load_over_builtin(path: &Path) -> Result<Self, ProfileErrors> {
        let user = read_sources(path)?;
        let mut sources: Vec<Source> =
            builtin_sources().into_iter().filter(|b| !user.iter().any(|u| u.name == b.name)).collect();
        sources.extend(user);
        Self::from_sources(&sources)
    }

    /// Loads the given sources, reporting every problem in all of them.
    pub fn from_sources(sources: &[Source]) -> Result<Self, ProfileErrors> {
        let (resolved, mut errors) = source::resolve_all(sources);
        let mut set = Self::default();
        for mut profile in resolved {
            let kind = match profile.table.remove("kind") {
                Some(toml::Value::String(kind)) => kind,
                Some(other) => {
                    errors.push(ProfileError::new(
                        profile.blame("kind"),
                        Some("kind".into()),
                        format!("must be a string, got {}", other.type_str()),
                    ));
                    continue;
                }
                None => {
                    errors.push(ProfileError::new(
                        &profile.path,
                        Some("kind".into()),
                        "missing: say what this profile is (fdm, sla, laser, filament, resin or sheet)",
                    ));
                    continue;
                }
            };
            let table = std::mem::take(&mut profile.table);
            let decoded = match kind.as_str() {
                "fdm" => decode::decode(&profile, table).map(|p| Kind::Printer(Printer::Fdm(p))),
                "sla" => decode::decode(&profile, table).map(|p| Kind::Printer(Printer::Sla(p))),
                "laser" => decode::decode(&profile, table).map(|p| Kind::Printer(Printer::Laser(p))),
                "filament" => decode::decode(&profile, table).map(|m| Kind::Material(Material::Filament(m))),
                "resin" => decode::decode(&profile, table).map(|m| Kind::Material(Material::Resin(m))),
                "sheet" => decode::decode(&profile, table).map(|m| Kind::Material(Material::Sheet(m))),
                other => Err(vec![ProfileError::new(
                    profile.blame("kind"),
                    Some("kind".into()),
                    format!("unknown kind `{other}`; expected one of: fdm, sla, laser, filament, resin, sheet"),
                )]),
            };
            match decoded {
                Ok(Kind::Printer(p)) => {
                    set.printers
                        .insert(profile.name.clone(), Named { name: profile.name, file: profile.path, profile: p });
                }
                Ok(Kind::Material(m)) => {
                    set.materials
                        .insert(profile.name.clone(), Named { name: profile.name, file: profile.path, profile: m });
                }
                Err(e) => errors.extend(e),
            }
        }
        set.check_cross_references(&mut errors);
        if errors.is_empty() {
            Ok(set)
        } else {
            errors.sort_by(|a, b| (&a.file, &a.field).cmp(&(&b.file, &b.field)));
            Err(ProfileErrors(errors))
        }
    }

    /// A laser profile's material table must name sheet materials that exist.
    fn check_cross_references(&self, errors: &mut Vec<ProfileError>) {
        for named in self.printers.values() {
            let Printer::Laser(laser) = &named.profile else { continue };
            for material in laser.materials.keys() {
                match self.materials.get(material).map(|m| &m.profile) {
                    Some(Material::Sheet(_)) => {}
                    Some(other) => errors.push(ProfileError::new(
                        &named.file,
                        Some(format!("materials.{material}")),
                        format!("`{material}` is a {} profile, not a sheet", other.kind()),
                    )),
                    None => errors.push(ProfileError::new(
                        &named.file,
                        Some(format!("materials.{material}")),
                        format!("no sheet material profile named `{material}`"),
                    )),
                }
            }
        }
    }

    pub fn printers(&self) -> impl Iterator<Item = &Named<Printer>> {
        self.printers.values()
    }

    pub fn materials(&self) -> impl Iterator<Item = &Named<Material>> {
        self.materials.values()
    }

    pub fn printer(&self, name: &str) -> Result<&Named<Printer>, NotFound> {
        self.printers.get(name).ok_or_else(|| NotFound {
            what: "printer",
            name: name.to_owned(),
            available: self.printers.keys().cloned().collect(),
        })
    }

    pub fn material(&self, name: &str) -> Result<&Named<Material>, NotFound> {
        self.materials.get(name).ok_or_else(|| NotFound {
            what: "material",
            name: name.to_owned(),
            available: self.materials.keys().cloned().collect(),
        })
    }

    /// An FDM printer by name, or an error that says what it is instead.
    pub fn fdm_printer(&self, name: &str) -> Result<&FdmPrinter, NotFound> {
        match &self.printer(name)?.profile {
            Printer::Fdm(p) => Ok(p),
            _ => Err(self.not_of_kind(name, "fdm")),
        }
    }

    pub fn sla_printer(&self, name: &str) -> Result<&SlaPrinter, NotFound> {
        match &self.printer(name)?.profile {
            Printer::Sla(p) => Ok(p),
            _ => Err(self.not_of_kind(name, "sla")),
        }
    }

    pub fn laser_cutter(&self, name: &str) -> Result<&LaserCutter, NotFound> {
        match &self.printer(name)?.profile {
            Printer::Laser(p) => Ok(p),
            _ => Err(self.not_of_kind(name, "laser")),
        }
    }

    fn not_of_kind(&self, name: &str, kind: &'static str) -> NotFound {
        NotFound {
            what: kind,
            name: name.to_owned(),
            available: self.printers.values().filter(|p| p.profile.kind() == kind).map(|p| p.name.clone()).collect(),
        }
    }
}

#[expect(clippy::large_enum_variant, reason = "short-lived, one per profile at load")]
enum Kind {
    Printer(Printer),
    Material(Material),
}

fn builtin_sources() -> Vec<Source> {
    BUILTIN.iter().map(|(path, text)| Source::new(*path, *text)).collect()
}

/// Reads one `.toml` file, or every `.toml` file below a folder.
fn read_sources(path: &Path) -> Result<Vec<Source>, ProfileErrors> {
    let fail =
        |p: &Path, e: std::io::Error| ProfileErrors(vec![ProfileError::new(p, None, format!("cannot read: {e}"))]);
    let meta = std::fs::metadata(path).map_err(|e| fail(path, e))?;
    let mut files = Vec::new();
    if meta.is_dir() {
        collect_toml(path, &mut files).map_err(|e| fail(path, e))?;
        if files.is_empty() {
            return Err(ProfileErrors(vec![ProfileError::new(path, None, "contains no .toml profile")]));
        }
    } else {
        files.push(path.to_path_buf());
    }
    files.sort();
    files
        .into_iter()
        .map(|file| std::fs::read_to_string(&file).map(|text| Source::new(&file, text)).map_err(|e| fail(&file, e)))
        .collect()
}

fn collect_toml(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            collect_toml(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "toml") {
            out.push(path);
        }
    }
    Ok(())
}
