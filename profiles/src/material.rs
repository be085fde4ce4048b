//! Material profiles: filaments, resins and sheets for the laser.
use serde::{Deserialize, Serialize};

use crate::validate::{Checker, Validate};

/// Linear-elastic properties used by the strength check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mechanical {
    pub youngs_modulus_mpa: f64,
    pub poisson_ratio: f64,
    /// Von Mises stress the part must stay below (PLA: 20 MPa, as in Liu et al. 2020).
    pub yield_strength_mpa: f64,
}

impl Validate for Mechanical {
    fn validate(&self, check: &mut Checker) {
        check.within("youngs_modulus_mpa", self.youngs_modulus_mpa, 1.0, 1.0e6);
        // Below 0.5 strictly: an incompressible material makes the FEM singular.
        check.within("poisson_ratio", self.poisson_ratio, 0.0, 0.499);
        check.within("yield_strength_mpa", self.yield_strength_mpa, 0.01, 1.0e4);
    }
}

/// An FDM filament.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Filament {
    pub display_name: String,
    #[serde(default)]
    pub description: String,
    pub density_g_cm3: f64,
    #[serde(default)]
    pub cost_per_kg: f64,
    pub mechanical: Mechanical,
    pub temperatures: FilamentTemperatures,
    pub cooling: Cooling,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilamentTemperatures {
    pub nozzle_c: f64,
    pub first_layer_nozzle_c: f64,
    pub bed_c: f64,
    pub first_layer_bed_c: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cooling {
    pub fan_min_percent: f64,
    pub fan_max_percent: f64,
    pub bridge_fan_percent: f64,
    /// The fan stays off for this many layers at the start.
    pub disable_fan_first_layers: u32,
    /// Layers faster than this get full fan and slow down to it.
    pub slowdown_below_layer_time_s: f64,
    pub min_print_speed_mm_s: f64,
}

impl Validate for Filament {
    fn validate(&self, check: &mut Checker) {
        check.within("density_g_cm3", self.density_g_cm3, 0.1, 25.0);
        check.non_negative("cost_per_kg", self.cost_per_kg);
        check.section("mechanical", |c| self.mechanical.validate(c));
        check.section("temperatures", |c| {
            let t = &self.temperatures;
            c.within("nozzle_c", t.nozzle_c, 0.0, 500.0);
            c.within("first_layer_nozzle_c", t.first_layer_nozzle_c, 0.0, 500.0);
            c.within("bed_c", t.bed_c, 0.0, 150.0);
            c.within("first_layer_bed_c", t.first_layer_bed_c, 0.0, 150.0);
        });
        check.section("cooling", |c| {
            let f = &self.cooling;
            c.within("fan_min_percent", f.fan_min_percent, 0.0, 100.0);
            c.within("fan_max_percent", f.fan_max_percent, 0.0, 100.0);
            c.within("bridge_fan_percent", f.bridge_fan_percent, 0.0, 100.0);
            if f.fan_min_percent > f.fan_max_percent {
                c.fail(
                    "fan_min_percent",
                    format!("must not exceed fan_max_percent ({}), got {}", f.fan_max_percent, f.fan_min_percent),
                );
            }
            c.non_negative("slowdown_below_layer_time_s", f.slowdown_below_layer_time_s);
            c.positive("min_print_speed_mm_s", f.min_print_speed_mm_s);
        });
    }
}

/// A photopolymer resin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resin {
    pub display_name: String,
    #[serde(default)]
    pub description: String,
    pub density_g_cm3: f64,
    #[serde(default)]
    pub cost_per_kg: f64,
    pub mechanical: Mechanical,
    pub exposure: Exposure,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Exposure {
    pub exposure_s: f64,
    pub first_layer_exposure_s: f64,
    /// Layers over which exposure fades from the first-layer time to the normal one.
    pub fade_layers: u32,
}

impl Validate for Resin {
    fn validate(&self, check: &mut Checker) {
        check.within("density_g_cm3", self.density_g_cm3, 0.1, 25.0);
        check.non_negative("cost_per_kg", self.cost_per_kg);
        check.section("mechanical", |c| self.mechanical.validate(c));
        check.section("exposure", |c| {
            let e = &self.exposure;
            c.within("exposure_s", e.exposure_s, 0.1, 120.0);
            c.within("first_layer_exposure_s", e.first_layer_exposure_s, 0.1, 600.0);
            c.within_int("fade_layers", u64::from(e.fade_layers), 0, 200);
        });
    }
}

/// A sheet for the laser cutter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sheet {
    pub display_name: String,
    #[serde(default)]
    pub description: String,
    pub thickness_mm: f64,
    pub density_g_cm3: f64,
    /// Narrowest bridge that survives cutting and handling in this material.
    pub min_bridge_width_mm: f64,
}

impl Validate for Sheet {
    fn validate(&self, check: &mut Checker) {
        check.within("thickness_mm", self.thickness_mm, 0.01, 100.0);
        check.within("density_g_cm3", self.density_g_cm3, 0.01, 25.0);
        check.within("min_bridge_width_mm", self.min_bridge_width_mm, 0.01, 50.0);
    }
}

/// Any material profile.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Material {
    Filament(Filament),
    Resin(Resin),
    Sheet(Sheet),
}

impl Material {
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Filament(_) => "filament",
            Self::Resin(_) => "resin",
            Self::Sheet(_) => "sheet",
        }
    }

    pub fn display_name(&self) -> &str {
        match self {
            Self::Filament(m) => &m.display_name,
            Self::Resin(m) => &m.display_name,
            Self::Sheet(m) => &m.display_name,
        }
    }

    /// Elastic properties, for materials that make load-bearing parts.
    pub fn mechanical(&self) -> Option<&Mechanical> {
        match self {
            Self::Filament(m) => Some(&m.mechanical),
            Self::Resin(m) => Some(&m.mechanical),
            Self::Sheet(_) => None,
        }
    }
}
