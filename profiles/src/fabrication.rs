//! What every fabrication stage reads from a machine profile before its own options.
use serde::{Deserialize, Serialize};

use crate::validate::{Checker, Validate};

/// Fabrication defaults of one machine (Liu et al. 2020 §4.3: a 1.2 mm shell,
/// connectors wide enough to print).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fabrication {
    /// Shell and panel wall thickness.
    pub wall_thickness_mm: f64,
    /// Narrowest feature the machine makes reliably (FDM: about two extrusion
    /// widths; SLA: a few pixels; laser: a bridge that survives cutting).
    pub min_feature_mm: f64,
    /// Width of the connectors grown at the tiling vertices.
    pub connector_width_mm: f64,
}

impl Validate for Fabrication {
    fn validate(&self, check: &mut Checker) {
        check.within("wall_thickness_mm", self.wall_thickness_mm, 0.1, 50.0);
        check.within("min_feature_mm", self.min_feature_mm, 0.01, 20.0);
        check.within("connector_width_mm", self.connector_width_mm, 0.01, 50.0);
        if self.connector_width_mm.is_finite()
            && self.min_feature_mm.is_finite()
            && self.connector_width_mm < self.min_feature_mm
        {
            check.fail(
                "connector_width_mm",
                format!("must be at least min_feature_mm ({}), got {}", self.min_feature_mm, self.connector_width_mm),
            );
        }
    }
}
