//! Flat panels (window blinds, light panels, halftone plates): a pattern
//! clipped to an outline with a solid border and extruded.
//!
//! Hollow islands the border would cut are **dropped**: they stay solid. An
//! island is cut through only when it lies wholly inside the outline shrunk by
//! the border, so the border is at least `border_mm` wide everywhere and no
//! through-hole is ever open to the edge or thinner than the border there.
use std::path::Path;

use dualtile_geom::tolerance::AREA_EPS_MM2;
use dualtile_geom::{BoundingBox, Join, Point, Polygon, Region};
use dualtile_mesh::Mesh;
use dualtile_profiles::Printer;
use serde::Serialize;

use crate::Pattern;
use crate::connectors::disc;
use crate::extrude::{ExtrudeError, extrude};

/// How far an elliptic outline's chords may stray from the true curve.
const OUTLINE_ERROR_MM: f64 = 0.01;

/// The panel's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outline {
    /// A `width_mm × height_mm` rectangle.
    #[default]
    Rect,
    /// The ellipse inscribed in `width_mm × height_mm`: a circle when they are equal.
    Circle,
}

/// Options of [`panel`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PanelOptions {
    pub outline: Outline,
    /// Outline size, mm (default 150 × 100).
    pub width_mm: f64,
    pub height_mm: f64,
    /// Extrusion height, mm (default 1.2, Liu's shell and the shipped profiles' `wall_thickness_mm`).
    pub thickness_mm: f64,
    /// Solid rim inside the outline, mm (default 5); at least the pattern's narrowest connector.
    pub border_mm: f64,
    /// Where the pattern sits: this point of the pattern's plane goes to the
    /// outline's centre (default: the centroid of the period's first solid tile).
    pub pattern_centre: Option<Point>,
}

impl Default for PanelOptions {
    fn default() -> Self {
        Self {
            outline: Outline::Rect,
            width_mm: 150.0,
            height_mm: 100.0,
            thickness_mm: 1.2,
            border_mm: 5.0,
            pattern_centre: None,
        }
    }
}

impl PanelOptions {
    /// A `width_mm × height_mm` panel of the given outline, other options default.
    pub fn sized(outline: Outline, width_mm: f64, height_mm: f64) -> Self {
        Self { outline, width_mm, height_mm, ..Self::default() }
    }

    /// The machine's wall thickness as the panel thickness.
    #[must_use]
    pub fn for_profile(mut self, printer: &Printer) -> Self {
        self.thickness_mm = printer.fabrication().wall_thickness_mm;
        self
    }
}

/// Why a panel could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PanelError {
    #[error("{field}: {message}")]
    Field { field: &'static str, message: String },
    #[error(
        "no hollow island fits wholly inside the {width_mm}×{height_mm} mm outline within its {border_mm} mm border; \
         make the panel larger or the border narrower"
    )]
    NoHoles { width_mm: f64, height_mm: f64, border_mm: f64 },
    #[error("the panel came out in {0} pieces instead of one")]
    NotOneBody(usize),
    #[error("extrusion failed: {0}")]
    Extrude(#[from] ExtrudeError),
}

fn field(field: &'static str, message: impl Into<String>) -> PanelError {
    PanelError::Field { field, message: message.into() }
}

/// A flat panel: the 2D solid, its holes and the extruded mesh, in panel
/// coordinates (the outline's bounding box from (0, 0) to (W, H), z from 0 to the thickness).
#[derive(Debug, Clone)]
pub struct Panel {
    /// The requested outline size, W × H mm.
    pub size_mm: Point,
    pub outline: Polygon,
    /// The solid: the outline minus the holes, one part.
    pub solid: Region,
    /// The hollow islands cut through.
    pub holes: Vec<Polygon>,
    /// Islands the border would have cut, left solid.
    pub dropped: usize,
    pub thickness_mm: f64,
    pub mesh: Mesh,
    pub outline_kind: Outline,
    /// The pattern's connector sites that fell inside the solid, in panel
    /// coordinates (the FEM stage's connectors, see [`Panel::mid_surface`]).
    pub connectors: Vec<Point>,
    /// The pattern's solid tiles that overlap the outline, in panel coordinates (for the previews).
    pub solid_tiles: Vec<Polygon>,
}

/// What panel.json says about a panel.
#[derive(Debug, Clone, Serialize)]
pub struct PanelSummary {
    pub outline: Outline,
    pub width_mm: f64,
    pub height_mm: f64,
    pub thickness_mm: f64,
    pub holes: usize,
    pub dropped_islands: usize,
    pub solid_area_mm2: f64,
    pub volume_mm3: f64,
    pub triangles: usize,
}

fn validate(options: &PanelOptions, pattern: &Pattern) -> Result<(), PanelError> {
    let positive = |name: &'static str, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(field(name, format!("must be a positive length in mm, got {value}")))
        }
    };
    positive("width_mm", options.width_mm)?;
    positive("height_mm", options.height_mm)?;
    positive("thickness_mm", options.thickness_mm)?;
    positive("border_mm", options.border_mm)?;
    let largest = options.width_mm.max(options.height_mm);
    if largest > 2.0 * dualtile_geom::tolerance::MAX_COORDINATE_MM / 4.0 {
        return Err(field("width_mm", format!("{largest} mm is beyond the supported size")));
    }
    let narrowest = pattern.min_connector_width_mm();
    if options.border_mm < narrowest {
        return Err(field(
            "border_mm",
            format!("{} mm is narrower than the pattern's {narrowest} mm connectors", options.border_mm),
        ));
    }
    if 2.0 * options.border_mm >= options.width_mm.min(options.height_mm) {
        return Err(field(
            "border_mm",
            format!(
                "{} mm on each side leaves nothing inside a {}×{} mm outline",
                options.border_mm, options.width_mm, options.height_mm
            ),
        ));
    }
    if let Some(c) = options.pattern_centre.filter(|c| !c.is_finite()) {
        return Err(field("pattern_centre", format!("must be finite, got {c}")));
    }
    Ok(())
}

fn outline_polygon(kind: Outline, size: Point) -> Polygon {
    let centre = size / 2.0;
    match kind {
        Outline::Rect => {
            Polygon::from_points_unchecked(vec![Point::ZERO, Point::new(size.x, 0.0), size, Point::new(0.0, size.y)])
        }
        Outline::Circle => {
            // A circle of the larger radius squashed onto the ellipse keeps the chord error within bounds.
            let r = size.max_element() / 2.0;
            let circle = disc(Point::ZERO, r, OUTLINE_ERROR_MM);
            let scale = size / (2.0 * r);
            Polygon::from_points_unchecked(circle.points().iter().map(|p| centre + *p * scale).collect())
        }
    }
}

/// Clips `pattern` to the outline, keeps a solid border and extrudes the result.
pub fn panel(pattern: &Pattern, options: &PanelOptions) -> Result<Panel, PanelError> {
    validate(options, pattern)?;
    let size = Point::new(options.width_mm, options.height_mm);
    let outline = outline_polygon(options.outline, size);
    let centre =
        options.pattern_centre.unwrap_or_else(|| pattern.solid_tiles.first().map_or(Point::ZERO, Polygon::centroid));
    // Pattern coordinates → panel coordinates.
    let shift = size / 2.0 - centre;
    let outline_region = Region::from_polygon(&outline);
    let inner = outline_region.offset(-options.border_mm, Join::Miter { min_angle_rad: 0.1 });
    let window = BoundingBox { min: -shift, max: size - shift };
    let mut holes = Vec::new();
    let mut dropped = 0;
    for island in pattern.hollows_within(window) {
        let placed = island.translated(shift);
        if Region::from_polygon(&placed).difference(&inner).area() <= AREA_EPS_MM2 {
            holes.push(placed);
        } else if Region::from_polygon(&placed).intersection(&outline_region).area() > AREA_EPS_MM2 {
            dropped += 1;
        }
    }
    if holes.is_empty() {
        return Err(PanelError::NoHoles {
            width_mm: options.width_mm,
            height_mm: options.height_mm,
            border_mm: options.border_mm,
        });
    }
    let solid = outline_region.difference(&Region::union_of(&holes));
    if solid.parts.len() != 1 {
        return Err(PanelError::NotOneBody(solid.parts.len()));
    }
    let mesh = extrude(&solid, options.thickness_mm)?;
    let connectors = pattern
        .connectors_within(window)
        .into_iter()
        .map(|c| c.position + shift)
        .filter(|&p| solid.contains(p))
        .collect();
    let solid_tiles = pattern.solid_tiles_within(window).iter().map(|t| t.translated(shift)).collect();
    Ok(Panel {
        connectors,
        solid_tiles,
        size_mm: size,
        outline,
        solid,
        holes,
        dropped,
        thickness_mm: options.thickness_mm,
        mesh,
        outline_kind: options.outline,
    })
}

impl Panel {
    pub fn size(&self) -> Point {
        self.size_mm
    }

    pub fn summary(&self) -> PanelSummary {
        PanelSummary {
            outline: self.outline_kind,
            width_mm: self.size().x,
            height_mm: self.size().y,
            thickness_mm: self.thickness_mm,
            holes: self.holes.len(),
            dropped_islands: self.dropped,
            solid_area_mm2: self.solid.area(),
            volume_mm3: self.mesh.volume(),
            triangles: self.mesh.triangles.len(),
        }
    }

    /// Writes panel.stl, panel.3mf, panel.svg, panel.png and panel.json into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("panel.stl"), self.mesh.to_binary_stl())?;
        std::fs::write(dir.join("panel.3mf"), self.mesh.to_3mf())?;
        std::fs::write(dir.join("panel.svg"), self.svg())?;
        std::fs::write(dir.join("panel.png"), self.png().map_err(std::io::Error::other)?)?;
        let json = serde_json::to_string_pretty(&self.summary()).map_err(std::io::Error::other)? + "\n";
        std::fs::write(dir.join("panel.json"), json)
    }
}
