//! The move plan: typed moves per layer, the only thing the G-code writer reads.
use dualtile_geom::Point;

/// What an extrusion is, named as PrusaSlicer's `;TYPE:` annotations name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    ExternalPerimeter,
    Perimeter,
    GapFill,
    InternalInfill,
    SolidInfill,
    TopSolidInfill,
    BridgeInfill,
    SupportMaterial,
    SupportMaterialInterface,
    SkirtBrim,
}

impl Role {
    pub const ALL: [Self; 10] = [
        Self::ExternalPerimeter,
        Self::Perimeter,
        Self::GapFill,
        Self::InternalInfill,
        Self::SolidInfill,
        Self::TopSolidInfill,
        Self::BridgeInfill,
        Self::SupportMaterial,
        Self::SupportMaterialInterface,
        Self::SkirtBrim,
    ];

    /// The `;TYPE:` name viewers and analysers know.
    pub fn annotation(self) -> &'static str {
        match self {
            Self::ExternalPerimeter => "External perimeter",
            Self::Perimeter => "Perimeter",
            Self::GapFill => "Gap fill",
            Self::InternalInfill => "Internal infill",
            Self::SolidInfill => "Solid infill",
            Self::TopSolidInfill => "Top solid infill",
            Self::BridgeInfill => "Bridge infill",
            Self::SupportMaterial => "Support material",
            Self::SupportMaterialInterface => "Support material interface",
            Self::SkirtBrim => "Skirt/Brim",
        }
    }

    pub fn from_annotation(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.annotation() == name)
    }

    pub fn is_support(self) -> bool {
        matches!(self, Self::SupportMaterial | Self::SupportMaterialInterface)
    }
}

/// One thing the machine does.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// Move without extruding. With `retract`, the writer retracts (and lifts
    /// by the profile's z-hop) before and restores after.
    Travel { to: Point, retract: bool },
    /// Extrude along `path` from the current position (which is `path[0]`).
    Extrude { path: Vec<Point>, role: Role, width_mm: f64, speed_mm_s: f64 },
    /// Part-cooling fan, 0–100 %.
    Fan { percent: f64 },
}

/// The moves of one layer.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerPlan {
    pub index: usize,
    pub z_mm: f64,
    pub height_mm: f64,
    pub steps: Vec<Step>,
}

/// Everything to print, bottom layer first.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MovePlan {
    pub layers: Vec<LayerPlan>,
}

/// Cross-section of a line `width_mm` wide and `height_mm` high (see the crate docs).
pub fn cross_section_mm2(width_mm: f64, height_mm: f64) -> f64 {
    height_mm * (width_mm - height_mm * (1.0 - std::f64::consts::FRAC_PI_4)).max(0.0)
}

impl MovePlan {
    /// Extruded volume in mm³.
    pub fn volume_mm3(&self) -> f64 {
        self.layers
            .iter()
            .flat_map(|l| l.steps.iter().map(move |s| (l.height_mm, s)))
            .map(|(h, step)| match step {
                Step::Extrude { path, width_mm, .. } => {
                    cross_section_mm2(*width_mm, h) * path.windows(2).map(|w| w[0].distance(w[1])).sum::<f64>()
                }
                _ => 0.0,
            })
            .sum()
    }
}
