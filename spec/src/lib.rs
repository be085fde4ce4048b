//! Job specs as data. A spec arrives as TOML or JSON text, is decoded with
//! unknown fields refused, then checked field by field; every problem is
//! reported with the dotted path of the field it concerns.
//!
//! This crate holds what the job queue needs of a spec (its types, farm
//! fields, upload file names) and the checks that need no fabrication stage,
//! so that the queue does not compile the geometry stack. What only a stage
//! can judge (a library shape's name, a primitive's text, a stage's options,
//! FEM supports and loads) is checked by `dualtile_pipeline::spec`, whose
//! `parse` and `validate` run both; the daemon and `dualtile run` use those.
use std::collections::BTreeMap;
use std::fmt;

use dualtile_profiles::ProfileSet;
use serde::{Deserialize, Serialize};

/// Most copies one job may ask for: a typo (`copies = 1000`) should be an
/// error, not a week of printing.
pub const MAX_COPIES: u32 = 100;
/// Longest job name we accept; names are shown in lists and logs.
pub const MAX_NAME_CHARS: usize = 120;

/// The `[options.<stage>]` sections a design job may carry: exactly the
/// stages that read options. A section no stage reads is refused, never
/// accepted and ignored.
pub const STAGES: [&str; 6] = ["tiling", "pattern", "panel", "shell", "slice", "sla"];

/// Sections people reach for that no stage reads, with where the setting
/// really lives.
const NOT_STAGES: [(&str, &str); 3] = [
    ("fem", "the strength check is configured in the top-level [fem] table, not [options.fem]"),
    ("gcode", "G-code settings come from the printer and material profiles; there are no per-job G-code options"),
    ("laser", "the laser sheet takes its size from target.size_mm and its cuts from the cutter and material profiles"),
];

/// One problem with one field (`field` is a dotted path such as
/// `target.primitive.size_mm`, or empty for the document as a whole).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FieldError {
    pub field: String,
    pub message: String,
}

impl FieldError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { field: field.into(), message: message.into() }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() { f.write_str(&self.message) } else { write!(f, "{}: {}", self.field, self.message) }
    }
}

/// Every problem found in one spec.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct SpecErrors(pub Vec<FieldError>);

impl fmt::Display for SpecErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

/// A job: compute something from shapes, or print a G-code file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum JobSpec {
    Design(DesignSpec),
    Print(PrintSpec),
}

/// What to make from which shapes, for which machine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    pub name: String,
    /// One or two shapes: a shape-library name, or the file name of a shape
    /// uploaded with the job (`file:camel.svg`). With one shape the tiling
    /// stage suggests the second from the library.
    pub shapes: Vec<String>,
    pub target: Target,
    /// Machine profile name (`prusa-mk3s`, `generic-co2-40w`, …).
    pub profile: String,
    pub material: String,
    /// Send the result to a printer once computed.
    #[serde(default)]
    pub print: bool,
    /// A printer of the farm by name; default any idle compatible printer.
    #[serde(default)]
    pub printer: Option<String>,
    #[serde(default = "one")]
    pub copies: u32,
    #[serde(default)]
    pub priority: i32,
    /// Options per stage (`options.tiling`, `options.slice`, …), passed to
    /// the stage, which validates its own section.
    #[serde(default)]
    pub options: BTreeMap<String, serde_json::Value>,
    /// A strength check of the part (panel or shell), run by the FEM stage
    /// on its mid-surface.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fem: Option<Box<FemSpec>>,
}

/// `[fem]`: supports and loads as `dualtile fem --fix/--load` take them,
/// in the part's own coordinates (mm; a panel lies in z = 0..thickness).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FemSpec {
    /// Fixed regions: `z<=2`, `x<=1:xy`, …
    pub fix: Vec<String>,
    /// Loads: `force=FX,FY,FZ@REGION`, `pressure=P@REGION`, `gravity`.
    pub load: Vec<String>,
    /// Required yield / max von Mises (default 1).
    #[serde(default)]
    pub safety_factor: Option<f64>,
    /// Thicken the wall where it is too weak (Liu Eq. 4) instead of only checking.
    #[serde(default)]
    pub optimize: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    pub kind: TargetKind,
    /// For `shell`: the file name of an uploaded model (STL/OBJ/3MF).
    #[serde(default)]
    pub model: Option<String>,
    /// For `shell`: a primitive instead of a model, as the shell stage
    /// names it (`sphere:100`, `cylinder:80x120`, `bowl:100x30`, `vase:80x150`).
    #[serde(default)]
    pub primitive: Option<PrimitiveSpec>,
    /// For `panel` and `laser`: the finished size, width × height in mm.
    #[serde(default)]
    pub size_mm: Option<[f64; 2]>,
    /// For `panel` and `laser`: scale the pattern so that about this many solid tiles fall inside the outline
    /// (default 16 when `[options.pattern] scale` is not given either).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tiles: Option<u32>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TargetKind {
    /// A flat printed panel of the tiling.
    Panel,
    /// A laser-cut sheet (SVG/DXF cut files).
    Laser,
    /// The tiling as a shell on a 3D model or primitive.
    Shell,
    /// The tiling alone: tiling.json and its previews.
    Tiling,
}

impl TargetKind {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Panel => "panel",
            Self::Laser => "laser",
            Self::Shell => "shell",
            Self::Tiling => "tiling",
        }
    }
}

impl fmt::Display for TargetKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A shell primitive: the shell stage's text (`sphere:100`), or the older
/// table form `{ shape, size_mm }`, accepted so that old specs get a clear
/// answer instead of a type error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PrimitiveSpec {
    Text(String),
    Table { shape: String, size_mm: Vec<f64> },
}

impl PrimitiveSpec {
    /// The primitive as the shell stage parses it.
    pub fn text(&self) -> Result<String, String> {
        match self {
            Self::Text(t) => Ok(t.clone()),
            Self::Table { shape, size_mm } => match (shape.as_str(), size_mm.as_slice()) {
                ("sphere", [d, ..]) => Ok(format!("sphere:{d}")),
                ("cylinder", [d, _, h]) => Ok(format!("cylinder:{d}x{h}")),
                _ => Err(format!(
                    "the shell stage lays the tiling on `sphere:D`, `cylinder:DxH`, `bowl:D[xDEPTH]` or `vase:DxH`; \
                     `{shape}` with {size_mm:?} is not one of them"
                )),
            },
        }
    }
}

/// Print an existing G-code file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrintSpec {
    pub name: String,
    /// File name of the G-code uploaded with the job.
    pub gcode: String,
    #[serde(default)]
    pub printer: Option<String>,
    #[serde(default = "one")]
    pub copies: u32,
    #[serde(default)]
    pub priority: i32,
    /// The filament the file was sliced for (`pla`); only printers with it
    /// loaded (or that do not say) take the job. Default: any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
}

fn one() -> u32 {
    1
}

/// Which text format a spec is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Toml,
    Json,
}

impl JobSpec {
    /// Decode a spec and run the checks that need no stage (see the crate
    /// docs). TOML or JSON is told apart by the first non-blank character
    /// (`{` means JSON).
    pub fn parse(text: &str) -> Result<Self, SpecErrors> {
        let spec = Self::decode(text)?;
        spec.validate()?;
        Ok(spec)
    }

    /// [`JobSpec::parse`] in a given format.
    pub fn parse_as(text: &str, format: Format) -> Result<Self, SpecErrors> {
        let spec = Self::decode_as(text, format)?;
        spec.validate()?;
        Ok(spec)
    }

    /// [`JobSpec::parse`] of a decoded JSON value.
    pub fn from_value(value: serde_json::Value) -> Result<Self, SpecErrors> {
        let spec = Self::decode_value(value)?;
        spec.validate()?;
        Ok(spec)
    }

    /// Decode a spec, refusing unknown fields and wrong types, but check no
    /// more: for a caller that adds its own checks to [`JobSpec::validate`]
    /// and reports them all at once.
    pub fn decode(text: &str) -> Result<Self, SpecErrors> {
        let format = if text.trim_start().starts_with('{') { Format::Json } else { Format::Toml };
        Self::decode_as(text, format)
    }

    pub fn decode_as(text: &str, format: Format) -> Result<Self, SpecErrors> {
        let value: serde_json::Value = match format {
            Format::Json => serde_json::from_str(text)
                .map_err(|e| SpecErrors(vec![FieldError::new("", format!("not valid JSON: {e}"))]))?,
            Format::Toml => {
                let table: toml::Table =
                    toml::from_str(text).map_err(|e| SpecErrors(vec![FieldError::new("", toml_message(&e))]))?;
                serde_json::to_value(table)
                    .map_err(|e| SpecErrors(vec![FieldError::new("", format!("cannot read TOML: {e}"))]))?
            }
        };
        Self::decode_value(value)
    }

    pub fn decode_value(mut value: serde_json::Value) -> Result<Self, SpecErrors> {
        let one = |field: &str, message: String| SpecErrors(vec![FieldError::new(field, message)]);
        let Some(object) = value.as_object_mut() else {
            return Err(one("", "a job spec must be a table (an object)".into()));
        };
        // Decoded per kind, not through the tagged enum: serde buffers a
        // tagged enum's content and would lose the path of a bad field.
        let kind = object.remove("kind");
        match kind.as_ref().and_then(serde_json::Value::as_str) {
            Some("design") => Ok(Self::Design(decode(value)?)),
            Some("print") => Ok(Self::Print(decode(value)?)),
            Some(other) => Err(one("kind", format!("unknown job kind `{other}`; expected `design` or `print`"))),
            None => Err(one("kind", "missing or not a string; expected `design` or `print`".into())),
        }
    }

    /// Field-level checks that types alone do not express.
    pub fn validate(&self) -> Result<(), SpecErrors> {
        let mut errors = Vec::new();
        check_name(self.name(), &mut errors);
        let (copies, printer) = match self {
            Self::Design(d) => (d.copies, d.printer.as_deref()),
            Self::Print(p) => (p.copies, p.printer.as_deref()),
        };
        if copies == 0 || copies > MAX_COPIES {
            errors.push(FieldError::new("copies", format!("must be 1 to {MAX_COPIES}, got {copies}")));
        }
        if let Some(printer) = printer {
            check_slug("printer", printer, &mut errors);
        }
        match self {
            Self::Print(p) => {
                if let Some(material) = &p.material {
                    check_slug("material", material, &mut errors);
                }
                if let Some(why) = file_name_problem(&p.gcode) {
                    errors.push(FieldError::new("gcode", bad_file(&p.gcode, why)));
                } else if !has_gcode_extension(&p.gcode) {
                    errors.push(FieldError::new("gcode", "must name a `.gcode`, `.gco` or `.g` file"));
                }
            }
            Self::Design(d) => d.validate(&mut errors),
        }
        if errors.is_empty() { Ok(()) } else { Err(SpecErrors(errors)) }
    }

    pub fn name(&self) -> &str {
        match self {
            Self::Design(d) => &d.name,
            Self::Print(p) => &p.name,
        }
    }

    pub fn kind(&self) -> &'static str {
        match self {
            Self::Design(_) => "design",
            Self::Print(_) => "print",
        }
    }

    pub fn copies(&self) -> u32 {
        match self {
            Self::Design(d) => d.copies,
            Self::Print(p) => p.copies,
        }
    }

    pub fn priority(&self) -> i32 {
        match self {
            Self::Design(d) => d.priority,
            Self::Print(p) => p.priority,
        }
    }

    /// The farm printer the job asks for, if any.
    pub fn printer(&self) -> Option<&str> {
        match self {
            Self::Design(d) => d.printer.as_deref(),
            Self::Print(p) => p.printer.as_deref(),
        }
    }

    /// Names of files that must be uploaded together with this spec.
    pub fn required_files(&self) -> Vec<&str> {
        match self {
            Self::Print(p) => vec![p.gcode.as_str()],
            Self::Design(d) => {
                let mut files: Vec<&str> = d.shapes.iter().filter_map(|s| s.strip_prefix("file:")).collect();
                files.extend(d.target.model.as_deref());
                files
            }
        }
    }
}

impl DesignSpec {
    fn validate(&self, errors: &mut Vec<FieldError>) {
        if self.shapes.is_empty() || self.shapes.len() > 2 {
            errors.push(FieldError::new("shapes", format!("must list one or two shapes, got {}", self.shapes.len())));
        }
        for (i, shape) in self.shapes.iter().enumerate() {
            let field = format!("shapes[{i}]");
            if let Some(file) = shape.strip_prefix("file:") {
                if let Some(why) = file_name_problem(file) {
                    errors.push(FieldError::new(field, bad_file(file, why)));
                }
            } else {
                check_slug(&field, shape, errors);
            }
        }
        check_slug("profile", &self.profile, errors);
        check_slug("material", &self.material, errors);
        let t = &self.target;
        if t.tiles.is_some() && matches!(t.kind, TargetKind::Shell | TargetKind::Tiling) {
            errors.push(FieldError::new(
                "target.tiles",
                "belongs to a `panel` or `laser` target (a shell's count is `options.shell.tiles`)",
            ));
        }
        match t.kind {
            TargetKind::Shell => match (&t.model, &t.primitive) {
                (None, None) => errors.push(FieldError::new("target", "a `shell` target needs `model` or `primitive`")),
                (Some(_), Some(_)) => {
                    errors.push(FieldError::new("target", "give either `model` or `primitive`, not both"));
                }
                (Some(model), None) => {
                    if let Some(why) = file_name_problem(model) {
                        errors.push(FieldError::new("target.model", bad_file(model, why)));
                    }
                }
                (None, Some(p)) => {
                    if let Err(message) = p.text() {
                        errors.push(FieldError::new("target.primitive", message));
                    }
                }
            },
            TargetKind::Tiling => {
                if t.model.is_some() || t.primitive.is_some() || t.size_mm.is_some() {
                    errors.push(FieldError::new(
                        "target",
                        "a `tiling` target takes no `model`, `primitive` or `size_mm`",
                    ));
                }
                if self.print {
                    errors
                        .push(FieldError::new("print", "a `tiling` job makes tiling files only; it cannot be printed"));
                }
            }
            TargetKind::Panel | TargetKind::Laser => {
                if t.model.is_some() || t.primitive.is_some() {
                    errors.push(FieldError::new("target", "`model` and `primitive` belong to a `shell` target"));
                }
                if let Some(n) = t.tiles {
                    // The upper bound is the pattern stage's to set.
                    if n == 0 {
                        errors.push(FieldError::new("target.tiles", "must be at least 1, got 0"));
                    }
                    let scale = self.options.get("pattern").and_then(|p| p.get("scale"));
                    if scale.is_some() {
                        errors.push(FieldError::new(
                            "target.tiles",
                            "give either `target.tiles` or `options.pattern.scale`, not both",
                        ));
                    }
                }
                if let Some(size) = t.size_mm {
                    for (axis, v) in ["width", "height"].iter().zip(size) {
                        if !(v.is_finite() && v > 0.0) {
                            errors.push(FieldError::new(
                                "target.size_mm",
                                format!("{axis} must be a positive number of mm, got {v}"),
                            ));
                        }
                    }
                }
            }
        }
        if let Some(fem) = &self.fem {
            fem.validate(t.kind, errors);
        }
        if self.print && t.kind == TargetKind::Laser {
            errors.push(FieldError::new("print", "a laser job produces cut files to download; it cannot be printed"));
        }
        for (stage, value) in &self.options {
            if let Some((_, why)) = NOT_STAGES.iter().find(|(name, _)| *name == stage) {
                errors
                    .push(FieldError::new(format!("options.{stage}"), format!("no stage reads these options: {why}")));
            } else if !STAGES.contains(&stage.as_str()) {
                errors.push(FieldError::new(
                    format!("options.{stage}"),
                    format!("unknown stage; expected one of {}", STAGES.join(", ")),
                ));
            } else if !value.is_object() {
                errors.push(FieldError::new(format!("options.{stage}"), "must be a table of options"));
            }
        }
    }
}

impl DesignSpec {
    /// The profile and material must exist and suit the target: a laser
    /// target needs a cutter and a sheet, a panel or shell an FDM or SLA
    /// printer and its filament or resin; only FDM jobs can be printed.
    /// (Whether the material is elastic enough for a `[fem]` check is the
    /// FEM stage's to say: `dualtile_pipeline::validate`.)
    pub fn check_profiles(&self, profiles: &ProfileSet) -> Result<(), SpecErrors> {
        let one = |field: &str, message: String| Err(SpecErrors(vec![FieldError::new(field, message)]));
        let printer = match profiles.printer(&self.profile) {
            Ok(p) => p,
            Err(e) => return one("profile", e.to_string()),
        };
        let material = match profiles.material(&self.material) {
            Ok(m) => m,
            Err(e) => return one("material", e.to_string()),
        };
        let kind = printer.profile.kind();
        let fits = match self.target.kind {
            TargetKind::Laser => kind == "laser",
            TargetKind::Panel | TargetKind::Shell => kind == "fdm" || kind == "sla",
            TargetKind::Tiling => true,
        };
        if !fits {
            return one(
                "profile",
                format!("`{}` is a {kind} profile; it cannot make a `{}` target", self.profile, self.target.kind),
            );
        }
        let wanted = match kind {
            "fdm" => "filament",
            "sla" => "resin",
            _ => "sheet",
        };
        if material.profile.kind() != wanted {
            return one(
                "material",
                format!(
                    "`{}` is a {} material; a {kind} profile needs {wanted}",
                    self.material,
                    material.profile.kind()
                ),
            );
        }
        if self.print && kind != "fdm" {
            return one("print", format!("only FDM jobs can be printed; `{}` is {kind}", self.profile));
        }
        Ok(())
    }
}

impl FemSpec {
    fn validate(&self, target: TargetKind, errors: &mut Vec<FieldError>) {
        if matches!(target, TargetKind::Tiling | TargetKind::Laser) {
            errors.push(FieldError::new("fem", format!("a `{target}` target makes no solid part to check")));
        }
        if self.fix.is_empty() {
            errors.push(FieldError::new("fem.fix", "at least one support, such as `z<=2`"));
        }
        if self.load.is_empty() {
            errors.push(FieldError::new("fem.load", "at least one load, such as `force=0,0,-10@z>=90`"));
        }
        if let Some(sf) = self.safety_factor
            && !(sf.is_finite() && sf > 0.0)
        {
            errors.push(FieldError::new("fem.safety_factor", format!("must be a positive number, got {sf}")));
        }
    }
}

fn decode<T: serde::de::DeserializeOwned>(value: serde_json::Value) -> Result<T, SpecErrors> {
    decode_at("", value)
}

/// Decode `value`, naming a bad field by its path under `prefix`.
pub fn decode_at<T: serde::de::DeserializeOwned>(prefix: &str, value: serde_json::Value) -> Result<T, SpecErrors> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let field = match (prefix.is_empty(), path == ".") {
            (true, true) => String::new(),
            (true, false) => path,
            (false, true) => prefix.to_owned(),
            (false, false) => format!("{prefix}.{path}"),
        };
        SpecErrors(vec![FieldError::new(field, e.into_inner().to_string())])
    })
}

fn check_name(name: &str, errors: &mut Vec<FieldError>) {
    if name.trim().is_empty() {
        errors.push(FieldError::new("name", "must not be empty"));
    } else if name.chars().count() > MAX_NAME_CHARS {
        errors.push(FieldError::new("name", format!("longer than {MAX_NAME_CHARS} characters")));
    } else if name.chars().any(char::is_control) {
        errors.push(FieldError::new("name", "must not contain control characters"));
    }
}

/// Profile, material, printer and library names: lower-case words joined by
/// `-`, `_` or `.`, so they can never be read as paths.
pub fn is_valid_name(value: &str) -> bool {
    !value.is_empty()
        && value.len() <= 64
        && value.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || matches!(c, '-' | '_' | '.'))
        && value.starts_with(|c: char| c.is_ascii_alphanumeric())
}

fn check_slug(field: &str, value: &str, errors: &mut Vec<FieldError>) {
    if !is_valid_name(value) {
        errors.push(FieldError::new(
            field,
            format!("`{value}` is not a valid name (lower-case letters, digits, `-`, `_`, `.`; at most 64)"),
        ));
    }
}

pub fn has_gcode_extension(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    [".gcode", ".gco", ".g"].iter().any(|ext| lower.ends_with(ext))
}

/// Why `name` cannot be the name of a file from outside (an upload, a
/// spec), or `None` if it can: one plain path component, no separators, no
/// `..`, no leading dot, no control characters.
pub fn file_name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("it is empty")
    } else if name.len() > MAX_FILE_NAME {
        Some("it is too long")
    } else if name.contains(['/', '\\']) {
        Some("it contains a path separator")
    } else if name.starts_with('.') {
        Some("it starts with a dot")
    } else if name.chars().any(|c| c.is_control() || c == ':') {
        Some("it contains control characters or `:`")
    } else {
        None
    }
}

/// Longest file name we accept.
pub const MAX_FILE_NAME: usize = 128;

fn bad_file(name: &str, why: &str) -> String {
    format!("file name `{name}` is not allowed: {why}")
}

fn toml_message(e: &toml::de::Error) -> String {
    format!("not valid TOML: {}", e.message())
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAMEL_DOG: &str = r#"
kind = "design"
name = "camel and dog panel"
shapes = ["camel", "dog"]
profile = "prusa-mk3s"
material = "pla"
print = true
[target]
kind = "panel"
size_mm = [150.0, 150.0]
[options.tiling]
rule = "rotation"
"#;

    #[test]
    fn a_toml_design_spec_decodes_and_json_says_the_same() {
        let spec = JobSpec::parse(CAMEL_DOG).unwrap();
        let JobSpec::Design(d) = &spec else { panic!("not a design job: {spec:?}") };
        assert_eq!(d.shapes, ["camel", "dog"]);
        assert_eq!(d.target.kind, TargetKind::Panel);
        assert_eq!(spec.copies(), 1);
        let json = serde_json::to_string(&spec).unwrap();
        assert_eq!(JobSpec::parse(&json).unwrap(), spec);
    }

    #[test]
    fn tile_counts_and_a_scale_exclude_each_other() {
        let with = |extra: &str| CAMEL_DOG.replace("[target]\n", &format!("[target]\n{extra}\n"));
        let fields = |text: &str| -> Vec<String> {
            JobSpec::parse(text).map_or_else(|e| e.0.into_iter().map(|f| f.field).collect(), |_| vec![])
        };
        assert_eq!(fields(&with("tiles = 24")), Vec::<String>::new());
        for bad in ["tiles = -3", "tiles = 0", "tiles = \"many\""] {
            assert_eq!(fields(&with(bad)), ["target.tiles"], "{bad}");
        }
        let both = format!("{}\n[options.pattern]\nscale = 0.5\n", with("tiles = 24"));
        assert_eq!(fields(&both), ["target.tiles"]);
    }

    #[test]
    fn stage_names_and_sections_no_stage_reads_are_refused_by_name() {
        for (section, word) in [("fem", "[fem]"), ("gcode", "profiles"), ("laser", "size_mm"), ("colour", "unknown")] {
            let errors = JobSpec::parse(&format!("{CAMEL_DOG}\n[options.{section}]\nx = 1\n")).unwrap_err();
            assert_eq!(errors.0.len(), 1, "{errors}");
            assert_eq!(errors.0[0].field, format!("options.{section}"));
            assert!(errors.0[0].message.contains(word), "{errors}");
        }
    }

    #[test]
    fn decode_checks_types_only_and_parse_adds_the_field_checks() {
        let text = CAMEL_DOG.replace("name = \"camel and dog panel\"", "name = \"\"\ncopies = 0");
        let spec = JobSpec::decode(&text).unwrap();
        let errors = spec.validate().unwrap_err();
        assert_eq!(JobSpec::parse(&text).unwrap_err(), errors);
        let fields: Vec<_> = errors.0.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(fields, ["name", "copies"]);
        assert_eq!(JobSpec::decode("copies = 1").unwrap_err().0[0].field, "kind");
    }

    #[test]
    fn unknown_fields_are_named_with_their_path() {
        let text = CAMEL_DOG.replace("size_mm", "sise_mm");
        let errors = JobSpec::parse(&text).unwrap_err();
        assert_eq!(errors.0.len(), 1);
        assert_eq!(errors.0[0].field, "target.sise_mm");
        assert!(errors.0[0].message.contains("sise_mm"), "{errors}");
    }

    #[test]
    fn every_semantic_problem_is_reported_at_once() {
        let text = r#"{"kind": "design", "name": "", "shapes": ["Camel", "file:../x.svg", "c"],
            "target": {"kind": "shell"}, "profile": "prusa-mk3s", "material": "pla",
            "copies": 0, "options": {"magic": {}}}"#;
        let errors = JobSpec::parse(text).unwrap_err();
        let fields: Vec<_> = errors.0.iter().map(|e| e.field.as_str()).collect();
        for expected in ["name", "copies", "shapes", "shapes[0]", "shapes[1]", "target", "options.magic"] {
            assert!(fields.contains(&expected), "{expected} missing from {fields:?}");
        }
    }

    #[test]
    fn print_specs_need_a_plain_gcode_file_name() {
        for (gcode, ok) in
            [("part.gcode", true), ("../part.gcode", false), ("dir/part.gcode", false), ("part.stl", false)]
        {
            let text = format!(r#"{{"kind": "print", "name": "p", "gcode": "{gcode}"}}"#);
            assert_eq!(JobSpec::parse(&text).is_ok(), ok, "{gcode}");
        }
    }

    #[test]
    fn unknown_kinds_and_broken_text_are_explained() {
        assert_eq!(JobSpec::parse("kind = \"sculpt\"").unwrap_err().0[0].field, "kind");
        assert!(JobSpec::parse("{ nope").unwrap_err().to_string().contains("JSON"));
        assert!(JobSpec::parse("kind = ").unwrap_err().to_string().contains("TOML"));
    }
}
