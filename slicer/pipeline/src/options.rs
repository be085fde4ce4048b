//! The per-stage sections of a spec (`[options.tiling]`, `[options.slice]`,
//! …) decoded into the stages' own options structs. Each section refuses
//! unknown keys and names a bad one by its full path
//! (`options.slice.infill_density_percent`), at submission as at run time.
use dualtile_profiles::InfillPattern;
use dualtile_sla::{Orient, SlaOptions};
use dualtile_slice::{SliceOptions, SupportMode};
use dualtile_tiling::{Rule, SearchOptions};
use serde::Deserialize;

use crate::spec::{DesignSpec, FieldError, SpecErrors, decode_at};

/// `[options.tiling]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TilingSection {
    /// `auto` (default) searches all four rules.
    #[serde(default)]
    pub rule: Option<RuleChoice>,
    /// λ of Liu's energy: the solid shape's weight, 0 to 1 (default 0.5).
    #[serde(default)]
    pub lambda: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RuleChoice {
    Auto,
    Translation,
    Flip1,
    Flip2,
    Rotation,
}

/// `[options.slice]` (FDM).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SliceSection {
    /// `auto` (default), `off` or `buildplate`.
    #[serde(default)]
    pub supports: Option<SupportChoice>,
    /// Overrides the profile's sparse infill density, 0 to 100.
    #[serde(default)]
    pub infill_density_percent: Option<f64>,
    /// Overrides the profile's infill pattern (`rectilinear`, `grid`).
    #[serde(default)]
    pub infill_pattern: Option<InfillPattern>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SupportChoice {
    Auto,
    Off,
    Buildplate,
}

/// `[options.sla]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlaSection {
    /// `keep` (default) or `auto` (the turn needing the least support).
    #[serde(default)]
    pub orient: Option<OrientChoice>,
    /// Supports and pad (default true).
    #[serde(default)]
    pub supports: Option<bool>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OrientChoice {
    Keep,
    Auto,
}

/// `[options.pattern]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatternSection {
    /// The tiling is scaled by this first (default 1: shapes about 100 mm
    /// across); connector widths are not scaled.
    #[serde(default)]
    pub scale: Option<f64>,
    /// Every connector this wide (default: the profile's `connector_width_mm`).
    #[serde(default)]
    pub connector_width_mm: Option<f64>,
    /// Hollow islands the panel's border (or the sheet's frames) cut: `clip` (default) or `solid`.
    #[serde(default)]
    pub border_islands: Option<dualtile_pattern::BorderIslands>,
}

/// `[options.panel]` (the size is `target.size_mm`).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PanelSection {
    /// Solid rim inside the outline, mm (default 5).
    #[serde(default)]
    pub border_mm: Option<f64>,
    /// `rect` (default) or `circle` (the ellipse inscribed in the size).
    #[serde(default)]
    pub outline: Option<OutlineChoice>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutlineChoice {
    Rect,
    Circle,
}

/// `[options.shell]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShellSection {
    /// About this many hollow tiles cut through the wall (default 150).
    #[serde(default)]
    pub tiles: Option<u32>,
    /// Longest triangle edge of the re-meshed surface, mm (default 2; coarser is faster).
    #[serde(default)]
    pub edge_mm: Option<f64>,
}

/// Every stage's options for one job, decoded and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct StageOptions {
    pub tiling: SearchOptions,
    pub slice: SliceOptions,
    pub sla: SlaOptions,
    pub pattern: PatternSection,
    pub panel: PanelSection,
    pub shell: ShellSection,
}

impl StageOptions {
    /// Decode every section of `spec.options`; all problems at once.
    pub fn from_spec(spec: &DesignSpec) -> Result<Self, SpecErrors> {
        let mut errors = Vec::new();
        let section =
            |name: &str| -> Option<serde_json::Value> { spec.options.get(name).filter(|v| v.is_object()).cloned() };
        let tiling: TilingSection = take(&mut errors, "options.tiling", section("tiling"));
        let slice: SliceSection = take(&mut errors, "options.slice", section("slice"));
        let sla: SlaSection = take(&mut errors, "options.sla", section("sla"));
        let pattern: PatternSection = take(&mut errors, "options.pattern", section("pattern"));
        let panel: PanelSection = take(&mut errors, "options.panel", section("panel"));
        let shell: ShellSection = take(&mut errors, "options.shell", section("shell"));
        if let Some(n) = shell.tiles
            && !(1..=20_000).contains(&n)
        {
            errors.push(FieldError::new("options.shell.tiles", format!("must be 1 to 20000, got {n}")));
        }
        let positive = |errors: &mut Vec<FieldError>, field: &str, v: Option<f64>| {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                errors.push(FieldError::new(field, format!("must be a positive number, got {v}")));
            }
        };
        positive(&mut errors, "options.pattern.scale", pattern.scale);
        positive(&mut errors, "options.pattern.connector_width_mm", pattern.connector_width_mm);
        positive(&mut errors, "options.panel.border_mm", panel.border_mm);
        positive(&mut errors, "options.shell.edge_mm", shell.edge_mm);
        let mut options = Self {
            tiling: SearchOptions::default(),
            slice: SliceOptions::default(),
            sla: SlaOptions::default(),
            pattern,
            panel,
            shell,
        };
        if let Some(rule) = tiling.rule {
            options.tiling.rules = match rule {
                RuleChoice::Auto => Rule::ALL.to_vec(),
                RuleChoice::Translation => vec![Rule::Translation],
                RuleChoice::Flip1 => vec![Rule::Flip1],
                RuleChoice::Flip2 => vec![Rule::Flip2],
                RuleChoice::Rotation => vec![Rule::Rotation],
            };
        }
        if let Some(lambda) = tiling.lambda {
            options.tiling.morph.lambda = lambda;
        }
        if let Err(e) = options.tiling.validate() {
            errors.push(FieldError::new("options.tiling", e.to_string()));
        }
        if let Some(s) = slice.supports {
            options.slice.supports = match s {
                SupportChoice::Auto => SupportMode::Auto,
                SupportChoice::Off => SupportMode::Off,
                SupportChoice::Buildplate => SupportMode::BuildplateOnly,
            };
        }
        if let Some(d) = slice.infill_density_percent {
            if d.is_finite() && (0.0..=100.0).contains(&d) {
                options.slice.infill_density_percent = Some(d);
            } else {
                errors.push(FieldError::new(
                    "options.slice.infill_density_percent",
                    format!("must be 0 to 100, got {d}"),
                ));
            }
        }
        options.slice.infill_pattern = slice.infill_pattern;
        if let Some(o) = sla.orient {
            options.sla.orient = match o {
                OrientChoice::Keep => Orient::Keep,
                OrientChoice::Auto => Orient::Auto,
            };
        }
        if let Some(s) = sla.supports {
            options.sla.supports = s;
        }
        if errors.is_empty() { Ok(options) } else { Err(SpecErrors(errors)) }
    }
}

fn take<T: Default + serde::de::DeserializeOwned>(
    errors: &mut Vec<FieldError>,
    prefix: &str,
    value: Option<serde_json::Value>,
) -> T {
    match value.map(|v| decode_at(prefix, v)) {
        None => T::default(),
        Some(Ok(t)) => t,
        Some(Err(mut e)) => {
            errors.append(&mut e.0);
            T::default()
        }
    }
}
