//! Machine profiles: FDM printers, resin printers and laser cutters.
use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::fabrication::Fabrication;
use crate::validate::{Checker, Validate};

/// An FDM printer running Marlin-flavoured firmware.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FdmPrinter {
    pub display_name: String,
    #[serde(default)]
    pub description: String,
    pub firmware: Firmware,
    pub bed: Bed,
    pub extruder: Extruder,
    pub layers: Layers,
    pub speeds: Speeds,
    pub machine_limits: MachineLimits,
    pub retraction: Retraction,
    pub print: PrintDefaults,
    pub gcode: GcodeTemplates,
    pub fabrication: Fabrication,
}

/// How to talk to the firmware.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Firmware {
    /// Only `marlin` for now.
    pub flavor: FirmwareFlavor,
    pub baud_rate: u32,
    /// Marlin's BUFSIZE: commands the firmware queues before it stops answering `ok`.
    pub command_buffer_lines: u32,
    /// Marlin's MAX_CMD_SIZE: longer framed lines are truncated by the firmware.
    pub max_line_bytes: u32,
    /// How the host streams: `send_ahead` (default) keeps up to
    /// `command_buffer_lines` lines in flight and counts the `ok`s, so a lost
    /// line is caught by the next line's error at once; `ping_pong` sends one
    /// line and waits for its `ok`, for firmware whose buffer size is unknown.
    #[serde(default)]
    pub flow_control: FlowControl,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlowControl {
    #[default]
    SendAhead,
    PingPong,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FirmwareFlavor {
    Marlin,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bed {
    pub size_x_mm: f64,
    pub size_y_mm: f64,
    pub max_height_mm: f64,
    pub heated: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Extruder {
    pub nozzle_diameter_mm: f64,
    pub filament_diameter_mm: f64,
    /// Nominal line width; about 1.125 × the nozzle by PrusaSlicer's convention.
    pub extrusion_width_mm: f64,
    pub max_nozzle_temperature_c: f64,
    pub max_bed_temperature_c: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layers {
    pub layer_height_mm: f64,
    pub first_layer_height_mm: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Speeds {
    pub perimeter_mm_s: f64,
    pub external_perimeter_mm_s: f64,
    pub infill_mm_s: f64,
    pub solid_infill_mm_s: f64,
    pub top_solid_infill_mm_s: f64,
    pub support_mm_s: f64,
    pub bridge_mm_s: f64,
    pub gap_fill_mm_s: f64,
    pub travel_mm_s: f64,
    pub first_layer_mm_s: f64,
}

/// Firmware motion limits, used for time estimates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MachineLimits {
    pub max_feedrate_x_mm_s: f64,
    pub max_feedrate_y_mm_s: f64,
    pub max_feedrate_z_mm_s: f64,
    pub max_feedrate_e_mm_s: f64,
    pub max_acceleration_x_mm_s2: f64,
    pub max_acceleration_y_mm_s2: f64,
    pub max_acceleration_z_mm_s2: f64,
    pub max_acceleration_e_mm_s2: f64,
    pub print_acceleration_mm_s2: f64,
    pub retract_acceleration_mm_s2: f64,
    pub travel_acceleration_mm_s2: f64,
    pub max_jerk_xy_mm_s: f64,
    pub max_jerk_z_mm_s: f64,
    pub max_jerk_e_mm_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Retraction {
    pub length_mm: f64,
    pub speed_mm_s: f64,
    pub deretract_speed_mm_s: f64,
    pub z_hop_mm: f64,
    /// Travels shorter than this do not retract.
    pub min_travel_mm: f64,
}

/// Print settings a job starts from unless it says otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrintDefaults {
    pub perimeters: u32,
    pub top_solid_layers: u32,
    pub bottom_solid_layers: u32,
    pub infill_density_percent: f64,
    pub infill_pattern: InfillPattern,
    /// Overhangs steeper than this (measured from vertical) need support.
    pub support_overhang_threshold_deg: f64,
    pub support_xy_gap_mm: f64,
    pub support_z_gap_layers: u32,
    pub support_interface_layers: u32,
    pub support_spacing_mm: f64,
    /// Bridges up to this length print as bridges instead of being supported.
    pub max_bridge_length_mm: f64,
    pub skirt_loops: u32,
    pub skirt_distance_mm: f64,
    pub brim_width_mm: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InfillPattern {
    Rectilinear,
    Grid,
}

/// G-code the printer needs around a print. `{placeholder}`s are filled in by
/// the G-code writer; see [`GCODE_PLACEHOLDERS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GcodeTemplates {
    /// Extrusion axis in relative mode (M83) instead of absolute (M82).
    pub relative_e: bool,
    pub start: String,
    pub end: String,
    /// Sent when a print is paused, e.g. to park the head.
    #[serde(default)]
    pub pause: String,
    #[serde(default)]
    pub resume: String,
    /// Sent when a print is cancelled: must leave the machine safe (heaters and motors off).
    pub cancel: String,
}

/// Names that `{…}` in start/end/pause/resume/cancel G-code may use.
pub const GCODE_PLACEHOLDERS: &[&str] = &[
    "nozzle_temperature_c",
    "first_layer_nozzle_temperature_c",
    "bed_temperature_c",
    "first_layer_bed_temperature_c",
    "bed_size_x_mm",
    "bed_size_y_mm",
    "max_height_mm",
    "layer_height_mm",
    "first_layer_height_mm",
    "nozzle_diameter_mm",
    "filament_diameter_mm",
    "max_z_mm",
];

impl FdmPrinter {
    /// The G-code that must bring the machine to a safe stop.
    pub fn cancel_gcode(&self) -> &str {
        &self.gcode.cancel
    }
}

impl Validate for FdmPrinter {
    fn validate(&self, check: &mut Checker) {
        check.section("firmware", |c| {
            let f = &self.firmware;
            if !STANDARD_BAUD_RATES.contains(&f.baud_rate) {
                c.fail("baud_rate", format!("must be one of {STANDARD_BAUD_RATES:?}, got {}", f.baud_rate));
            }
            c.within_int("command_buffer_lines", u64::from(f.command_buffer_lines), 1, 256);
            c.within_int("max_line_bytes", u64::from(f.max_line_bytes), 32, 1024);
        });
        check.section("bed", |c| {
            c.within("size_x_mm", self.bed.size_x_mm, 10.0, 2000.0);
            c.within("size_y_mm", self.bed.size_y_mm, 10.0, 2000.0);
            c.within("max_height_mm", self.bed.max_height_mm, 10.0, 2000.0);
        });
        check.section("extruder", |c| {
            let e = &self.extruder;
            c.within("nozzle_diameter_mm", e.nozzle_diameter_mm, 0.05, 3.0);
            c.within("filament_diameter_mm", e.filament_diameter_mm, 1.0, 3.5);
            c.within("extrusion_width_mm", e.extrusion_width_mm, 0.05, 5.0);
            if e.extrusion_width_mm.is_finite()
                && e.nozzle_diameter_mm > 0.0
                && !(0.6 * e.nozzle_diameter_mm..=2.5 * e.nozzle_diameter_mm).contains(&e.extrusion_width_mm)
            {
                c.fail(
                    "extrusion_width_mm",
                    format!(
                        "must be between 0.6 and 2.5 × nozzle_diameter_mm ({}), got {}",
                        e.nozzle_diameter_mm, e.extrusion_width_mm
                    ),
                );
            }
            c.within("max_nozzle_temperature_c", e.max_nozzle_temperature_c, 100.0, 500.0);
            c.within("max_bed_temperature_c", e.max_bed_temperature_c, 0.0, 150.0);
        });
        check.section("layers", |c| {
            let l = &self.layers;
            c.positive("layer_height_mm", l.layer_height_mm);
            c.positive("first_layer_height_mm", l.first_layer_height_mm);
            let nozzle = self.extruder.nozzle_diameter_mm;
            for (name, h) in
                [("layer_height_mm", l.layer_height_mm), ("first_layer_height_mm", l.first_layer_height_mm)]
            {
                if h > 0.0 && nozzle > 0.0 && h > 0.8 * nozzle {
                    c.fail(name, format!("must not exceed 0.8 × nozzle_diameter_mm ({nozzle}), got {h}"));
                }
            }
        });
        check.section("speeds", |c| {
            let s = &self.speeds;
            for (name, v) in [
                ("perimeter_mm_s", s.perimeter_mm_s),
                ("external_perimeter_mm_s", s.external_perimeter_mm_s),
                ("infill_mm_s", s.infill_mm_s),
                ("solid_infill_mm_s", s.solid_infill_mm_s),
                ("top_solid_infill_mm_s", s.top_solid_infill_mm_s),
                ("support_mm_s", s.support_mm_s),
                ("bridge_mm_s", s.bridge_mm_s),
                ("gap_fill_mm_s", s.gap_fill_mm_s),
                ("travel_mm_s", s.travel_mm_s),
                ("first_layer_mm_s", s.first_layer_mm_s),
            ] {
                c.within(name, v, 0.1, 1000.0);
            }
        });
        check.section("machine_limits", |c| {
            let m = &self.machine_limits;
            for (name, v) in [
                ("max_feedrate_x_mm_s", m.max_feedrate_x_mm_s),
                ("max_feedrate_y_mm_s", m.max_feedrate_y_mm_s),
                ("max_feedrate_z_mm_s", m.max_feedrate_z_mm_s),
                ("max_feedrate_e_mm_s", m.max_feedrate_e_mm_s),
                ("max_acceleration_x_mm_s2", m.max_acceleration_x_mm_s2),
                ("max_acceleration_y_mm_s2", m.max_acceleration_y_mm_s2),
                ("max_acceleration_z_mm_s2", m.max_acceleration_z_mm_s2),
                ("max_acceleration_e_mm_s2", m.max_acceleration_e_mm_s2),
                ("print_acceleration_mm_s2", m.print_acceleration_mm_s2),
                ("retract_acceleration_mm_s2", m.retract_acceleration_mm_s2),
                ("travel_acceleration_mm_s2", m.travel_acceleration_mm_s2),
            ] {
                c.positive(name, v);
            }
            c.non_negative("max_jerk_xy_mm_s", m.max_jerk_xy_mm_s);
            c.non_negative("max_jerk_z_mm_s", m.max_jerk_z_mm_s);
            c.non_negative("max_jerk_e_mm_s", m.max_jerk_e_mm_s);
        });
        check.section("retraction", |c| {
            let r = &self.retraction;
            c.within("length_mm", r.length_mm, 0.0, 20.0);
            c.positive("speed_mm_s", r.speed_mm_s);
            c.positive("deretract_speed_mm_s", r.deretract_speed_mm_s);
            c.within("z_hop_mm", r.z_hop_mm, 0.0, 10.0);
            c.non_negative("min_travel_mm", r.min_travel_mm);
        });
        check.section("print", |c| {
            let p = &self.print;
            c.within_int("perimeters", u64::from(p.perimeters), 1, 20);
            c.within_int("top_solid_layers", u64::from(p.top_solid_layers), 0, 50);
            c.within_int("bottom_solid_layers", u64::from(p.bottom_solid_layers), 0, 50);
            c.within("infill_density_percent", p.infill_density_percent, 0.0, 100.0);
            c.within("support_overhang_threshold_deg", p.support_overhang_threshold_deg, 0.0, 90.0);
            c.non_negative("support_xy_gap_mm", p.support_xy_gap_mm);
            c.within_int("support_z_gap_layers", u64::from(p.support_z_gap_layers), 0, 10);
            c.within_int("support_interface_layers", u64::from(p.support_interface_layers), 0, 20);
            c.within("support_spacing_mm", p.support_spacing_mm, 0.2, 50.0);
            c.non_negative("max_bridge_length_mm", p.max_bridge_length_mm);
            c.within_int("skirt_loops", u64::from(p.skirt_loops), 0, 20);
            c.non_negative("skirt_distance_mm", p.skirt_distance_mm);
            c.non_negative("brim_width_mm", p.brim_width_mm);
        });
        check.section("gcode", |c| {
            let g = &self.gcode;
            for (name, text) in [
                ("start", &g.start),
                ("end", &g.end),
                ("pause", &g.pause),
                ("resume", &g.resume),
                ("cancel", &g.cancel),
            ] {
                check_placeholders(c, name, text);
            }
            if !mentions_heaters_off(&g.cancel) {
                c.fail("cancel", "must turn the heaters off (M104 S0 and, with a heated bed, M140 S0)");
            }
        });
        check.section("fabrication", |c| self.fabrication.validate(c));
    }
}

const STANDARD_BAUD_RATES: &[u32] =
    &[9600, 19200, 38400, 57600, 115_200, 230_400, 250_000, 460_800, 500_000, 921_600, 1_000_000];

fn check_placeholders(check: &mut Checker, field: &str, text: &str) {
    let mut rest = text;
    while let Some(open) = rest.find('{') {
        let after = &rest[open + 1..];
        let Some(close) = after.find('}') else {
            check.fail(field, "has a `{` without a closing `}`");
            return;
        };
        let name = &after[..close];
        if !GCODE_PLACEHOLDERS.contains(&name) {
            check.fail(field, format!("unknown placeholder `{{{name}}}`; known: {}", GCODE_PLACEHOLDERS.join(", ")));
        }
        rest = &after[close + 1..];
    }
}

fn mentions_heaters_off(gcode: &str) -> bool {
    gcode.lines().any(|line| {
        let code: Vec<&str> = line.split(';').next().unwrap_or("").split_whitespace().collect();
        code.first().is_some_and(|c| c.eq_ignore_ascii_case("M104"))
            && code.iter().any(|w| w.eq_ignore_ascii_case("S0"))
    })
}

/// A masked-SLA (MSLA) resin printer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlaPrinter {
    pub display_name: String,
    #[serde(default)]
    pub description: String,
    /// What the printer expects in its archive (`printerModel` in `config.ini`).
    pub printer_model: String,
    pub display: SlaDisplay,
    pub layers: SlaLayers,
    pub supports: SlaSupports,
    /// Tilt/peel timing for estimates.
    pub timing: SlaTiming,
    pub fabrication: Fabrication,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlaDisplay {
    pub pixels_x: u32,
    pub pixels_y: u32,
    pub width_mm: f64,
    pub height_mm: f64,
    pub orientation: DisplayOrientation,
    #[serde(default)]
    pub mirror_x: bool,
    #[serde(default)]
    pub mirror_y: bool,
    pub max_print_height_mm: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DisplayOrientation {
    Portrait,
    Landscape,
}

impl SlaDisplay {
    pub fn pixel_size_x_mm(&self) -> f64 {
        self.width_mm / f64::from(self.pixels_x)
    }
    pub fn pixel_size_y_mm(&self) -> f64 {
        self.height_mm / f64::from(self.pixels_y)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlaLayers {
    pub layer_height_mm: f64,
    /// Layers exposed slowly (the `numSlow` of the archive) before fast tilts.
    pub slow_layers: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlaSupports {
    pub elevation_mm: f64,
    pub tip_diameter_mm: f64,
    pub pillar_diameter_mm: f64,
    pub base_diameter_mm: f64,
    pub pad_thickness_mm: f64,
    pub pad_margin_mm: f64,
    /// Pillars taller than this get cross-bracing.
    pub brace_above_mm: f64,
    pub max_spacing_mm: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlaTiming {
    pub fast_tilt_s: f64,
    pub slow_tilt_s: f64,
}

impl Validate for SlaPrinter {
    fn validate(&self, check: &mut Checker) {
        if self.printer_model.trim().is_empty() {
            check.fail("printer_model", "must not be empty");
        }
        check.section("display", |c| {
            let d = &self.display;
            c.within_int("pixels_x", u64::from(d.pixels_x), 16, 32_768);
            c.within_int("pixels_y", u64::from(d.pixels_y), 16, 32_768);
            c.within("width_mm", d.width_mm, 1.0, 1000.0);
            c.within("height_mm", d.height_mm, 1.0, 1000.0);
            c.within("max_print_height_mm", d.max_print_height_mm, 1.0, 2000.0);
        });
        check.section("layers", |c| {
            c.within("layer_height_mm", self.layers.layer_height_mm, 0.005, 0.5);
            c.within_int("slow_layers", u64::from(self.layers.slow_layers), 0, 1000);
        });
        check.section("supports", |c| {
            let s = &self.supports;
            c.within("elevation_mm", s.elevation_mm, 0.0, 50.0);
            c.within("tip_diameter_mm", s.tip_diameter_mm, 0.05, 5.0);
            c.within("pillar_diameter_mm", s.pillar_diameter_mm, 0.1, 10.0);
            c.within("base_diameter_mm", s.base_diameter_mm, 0.1, 20.0);
            c.within("pad_thickness_mm", s.pad_thickness_mm, 0.0, 10.0);
            c.non_negative("pad_margin_mm", s.pad_margin_mm);
            c.positive("brace_above_mm", s.brace_above_mm);
            c.within("max_spacing_mm", s.max_spacing_mm, 0.5, 50.0);
            if s.tip_diameter_mm > s.pillar_diameter_mm {
                c.fail(
                    "tip_diameter_mm",
                    format!("must not exceed pillar_diameter_mm ({}), got {}", s.pillar_diameter_mm, s.tip_diameter_mm),
                );
            }
        });
        check.section("timing", |c| {
            c.non_negative("fast_tilt_s", self.timing.fast_tilt_s);
            c.non_negative("slow_tilt_s", self.timing.slow_tilt_s);
        });
        check.section("fabrication", |c| self.fabrication.validate(c));
    }
}

/// A CO2 (or diode) laser cutter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaserCutter {
    pub display_name: String,
    #[serde(default)]
    pub description: String,
    pub power_w: f64,
    pub bed: LaserBed,
    pub travel_speed_mm_s: f64,
    /// Colours of the operations in `cut.svg` (LightBurn and VisiCut map layers by colour).
    pub colors: OperationColors,
    /// Settings per sheet material, keyed by the material profile's name.
    pub materials: BTreeMap<String, LaserMaterial>,
    pub fabrication: Fabrication,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaserBed {
    pub size_x_mm: f64,
    pub size_y_mm: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperationColors {
    pub cut: String,
    pub score: String,
    pub engrave: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaserMaterial {
    pub kerf_mm: f64,
    pub cut: LaserOperation,
    pub score: LaserOperation,
    pub engrave: LaserOperation,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaserOperation {
    pub speed_mm_s: f64,
    pub power_percent: f64,
    pub passes: u32,
}

impl Validate for LaserCutter {
    fn validate(&self, check: &mut Checker) {
        check.within("power_w", self.power_w, 0.1, 10_000.0);
        check.positive("travel_speed_mm_s", self.travel_speed_mm_s);
        check.section("bed", |c| {
            c.within("size_x_mm", self.bed.size_x_mm, 10.0, 5000.0);
            c.within("size_y_mm", self.bed.size_y_mm, 10.0, 5000.0);
        });
        check.section("colors", |c| {
            for (name, colour) in
                [("cut", &self.colors.cut), ("score", &self.colors.score), ("engrave", &self.colors.engrave)]
            {
                if !is_hex_colour(colour) {
                    c.fail(name, format!("must be a colour like \"#ff0000\", got {colour:?}"));
                }
            }
        });
        if self.materials.is_empty() {
            check.fail("materials", "must list at least one sheet material");
        }
        for (name, material) in &self.materials {
            let kerf_field = format!("materials.{name}.kerf_mm");
            check.within(&kerf_field, material.kerf_mm, 0.0, 2.0);
            for (op, settings) in [("cut", &material.cut), ("score", &material.score), ("engrave", &material.engrave)] {
                check.positive(&format!("materials.{name}.{op}.speed_mm_s"), settings.speed_mm_s);
                check.within(&format!("materials.{name}.{op}.power_percent"), settings.power_percent, 0.0, 100.0);
                check.within_int(&format!("materials.{name}.{op}.passes"), u64::from(settings.passes), 1, 20);
            }
        }
        check.section("fabrication", |c| self.fabrication.validate(c));
    }
}

fn is_hex_colour(s: &str) -> bool {
    s.len() == 7 && s.starts_with('#') && s[1..].chars().all(|c| c.is_ascii_hexdigit())
}

/// Any machine profile.
#[expect(clippy::large_enum_variant, reason = "a handful of profiles are loaded once; boxing buys nothing")]
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Printer {
    Fdm(FdmPrinter),
    Sla(SlaPrinter),
    Laser(LaserCutter),
}

impl Printer {
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Fdm(_) => "fdm",
            Self::Sla(_) => "sla",
            Self::Laser(_) => "laser",
        }
    }

    pub fn display_name(&self) -> &str {
        match self {
            Self::Fdm(p) => &p.display_name,
            Self::Sla(p) => &p.display_name,
            Self::Laser(p) => &p.display_name,
        }
    }

    pub fn fabrication(&self) -> &Fabrication {
        match self {
            Self::Fdm(p) => &p.fabrication,
            Self::Sla(p) => &p.fabrication,
            Self::Laser(p) => &p.fabrication,
        }
    }
}
