//! Resin (MSLA) output: a mesh placed on the platform, supported, cut into
//! layers, rasterised into anti-aliased 8-bit images and packed into a Prusa
//! `.sl1` archive that the printer, PrusaSlicer and UVtools open.
//!
//! Stages, each a function of its input and [`SlaOptions`]:
//! [`plan`] (placement → support points → support tree → layer regions),
//! [`render`] (layer regions → PNG images, in parallel) and
//! [`archive::write_sl1`] (images + statistics → zip).
//!
//! Conventions: printer coordinates in mm, origin at the display (platform)
//! centre, z up from the platform; layer k spans [k·h, (k+1)·h] and is cut at
//! its middle; the pad occupies [0, pad thickness]; the part's lowest point is
//! lifted to pad thickness + elevation (elevation is measured from the pad top).
pub mod archive;
pub mod display;
mod error;
pub mod placement;
pub mod points;
pub mod preview;
pub mod raster;
pub mod tree;

use dualtile_geom::{Point, Region};
use dualtile_mesh::Mesh;
use dualtile_profiles::SlaPrinter;
use rayon::prelude::*;

pub use display::DisplayMap;
pub use error::SlaError;
pub use placement::{Orient, Placed};
pub use points::SupportPoint;
pub use raster::GreyImage;
pub use tree::SupportTree;

/// Choices of the SLA stage beyond the printer profile.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SlaOptions {
    /// Keep the user's orientation (default) or choose the least-supported one.
    pub orient: Orient,
    /// Generate supports and a pad (default true). Without, the part sits on the platform.
    pub supports: bool,
    /// Surfaces tilted less than this from horizontal need support (default 45°).
    pub critical_angle_deg: f64,
    /// Height of the tapered contact tip (default 1 mm).
    pub tip_length_mm: f64,
    /// How far tips reach into the part (default 0.2 mm).
    pub penetration_mm: f64,
    /// Gap kept between a pillar or brace and the part (default 0.2 mm).
    pub clearance_mm: f64,
    /// Height of the cone that spreads a pillar onto the pad (default 1 mm).
    pub base_height_mm: f64,
    /// Longest brace between two pillars (default 10 mm).
    pub max_brace_length_mm: f64,
    /// Polygon sides of a cut pillar (default 24).
    pub pillar_segments: usize,
    /// Gaps in a broken mesh's sections closed up to this length (default 0.5 mm).
    pub close_gaps_mm: f64,
}

impl Default for SlaOptions {
    fn default() -> Self {
        Self {
            orient: Orient::Keep,
            supports: true,
            critical_angle_deg: 45.0,
            tip_length_mm: 1.0,
            penetration_mm: 0.2,
            clearance_mm: 0.2,
            base_height_mm: 1.0,
            max_brace_length_mm: 10.0,
            pillar_segments: 24,
            close_gaps_mm: 0.5,
        }
    }
}

impl SlaOptions {
    pub fn validate(&self) -> Result<(), SlaError> {
        let check = |name: &'static str, value: f64, lo: f64, hi: f64| {
            if value.is_finite() && (lo..=hi).contains(&value) {
                Ok(())
            } else {
                Err(SlaError::Option { name, message: format!("must be within {lo}..={hi}, got {value}") })
            }
        };
        check("critical_angle_deg", self.critical_angle_deg, 5.0, 89.0)?;
        check("tip_length_mm", self.tip_length_mm, 0.05, 20.0)?;
        check("penetration_mm", self.penetration_mm, 0.0, 2.0)?;
        check("clearance_mm", self.clearance_mm, 0.0, 10.0)?;
        check("base_height_mm", self.base_height_mm, 0.0, 20.0)?;
        check("max_brace_length_mm", self.max_brace_length_mm, 0.0, 100.0)?;
        check("close_gaps_mm", self.close_gaps_mm, 0.0, 10.0)?;
        if !(6..=256).contains(&self.pillar_segments) {
            return Err(SlaError::Option {
                name: "pillar_segments",
                message: format!("must be within 6..=256, got {}", self.pillar_segments),
            });
        }
        Ok(())
    }
}

/// One layer's solids in printer coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct SlaLayer {
    /// Height the layer is cut at (its middle), mm.
    pub z_mm: f64,
    pub part: Region,
    pub supports: Region,
}

impl SlaLayer {
    /// Part ∪ supports: what the display lights. Computed on demand: the
    /// rasteriser does not need it (see [`rasterize_layer`]).
    pub fn solid(&self) -> Region {
        if self.supports.is_empty() { self.part.clone() } else { self.part.union(&self.supports) }
    }
}

/// Everything decided before rasterising.
#[derive(Debug, Clone)]
pub struct SlaPlan {
    pub placed: Placed,
    pub points: Vec<SupportPoint>,
    pub tree: SupportTree,
    pub layers: Vec<SlaLayer>,
    pub map: DisplayMap,
    pub layer_height_mm: f64,
}

/// Places the part, finds and builds its supports and cuts every layer.
pub fn plan(mesh: &Mesh, printer: &SlaPrinter, options: &SlaOptions) -> Result<SlaPlan, SlaError> {
    options.validate()?;
    if mesh.triangles.is_empty() || mesh.bounds().is_none() {
        return Err(SlaError::EmptyMesh);
    }
    let map = DisplayMap::new(&printer.display);
    let platform = map.platform_size_mm();
    let s = &printer.supports;
    let h = printer.layers.layer_height_mm;
    let bottom_z = if options.supports { s.pad_thickness_mm + s.elevation_mm } else { 0.0 };
    let max_z = printer.display.max_print_height_mm;
    let fits = |footprint: Point, height: f64| {
        footprint.x <= platform.x && footprint.y <= platform.y && bottom_z + height <= max_z
    };
    let rotation = placement::choose_rotation(mesh, options.orient, options.critical_angle_deg, fits);
    let placed = placement::place(mesh, rotation, bottom_z).ok_or(SlaError::EmptyMesh)?;
    if placed.footprint.x > platform.x || placed.footprint.y > platform.y {
        return Err(SlaError::TooWide {
            need_x: placed.footprint.x,
            need_y: placed.footprint.y,
            have_x: platform.x,
            have_y: platform.y,
            what: "",
        });
    }
    if placed.top_z > max_z {
        return Err(SlaError::TooTall { need: placed.top_z, have: max_z });
    }
    // Layers from the platform up, every one h thick and cut at its middle:
    // the layers under the part are empty (pad and supports only).
    let clock = std::time::Instant::now();
    let stack = dualtile_slice::layers::slice_mesh(&placed.mesh, h, h, options.close_gaps_mm);
    let heights: Vec<f64> = stack.layers.iter().map(|l| l.slice_z_mm).collect();
    let part: Vec<Region> = stack.layers.into_iter().map(|l| l.region).collect();
    if part.iter().all(Region::is_empty) {
        return Err(SlaError::EmptyMesh);
    }
    tracing::debug!(layers = part.len(), seconds = clock.elapsed().as_secs_f64(), "sla: sections");
    let (points, tree) = if options.supports { supports(&part, printer, options) } else { Default::default() };
    if options.supports {
        let b = tree.bbox();
        let extent = Point::new(b.max.x.max(-b.min.x), b.max.y.max(-b.min.y)) * 2.0;
        if !b.is_empty() && (extent.x > platform.x || extent.y > platform.y) {
            return Err(SlaError::TooWide {
                need_x: extent.x,
                need_y: extent.y,
                have_x: platform.x,
                have_y: platform.y,
                what: " with its supports and pad",
            });
        }
    }
    let layers = part
        .into_par_iter()
        .zip(heights.into_par_iter())
        .map(|(part, z)| {
            let supports = if options.supports { tree.slice(z) } else { Region::empty() };
            SlaLayer { z_mm: z, part, supports }
        })
        .collect();
    tracing::debug!(seconds = clock.elapsed().as_secs_f64(), "sla: layer regions");
    Ok(SlaPlan { placed, points, tree, layers, map, layer_height_mm: h })
}

fn supports(part: &[Region], printer: &SlaPrinter, options: &SlaOptions) -> (Vec<SupportPoint>, SupportTree) {
    let s = &printer.supports;
    let h = printer.layers.layer_height_mm;
    let first_part_layer = part.iter().position(|r| !r.is_empty()).unwrap_or(0);
    // A part resting on the pad needs no points under its first layer.
    let first_layer = if s.elevation_mm <= 0.0 { first_part_layer + 1 } else { 0 };
    let rules = points::PointRules {
        self_support_mm: h / options.critical_angle_deg.to_radians().tan(),
        cover_radius_mm: s.max_spacing_mm / 2.0,
        min_area_mm2: (s.tip_diameter_mm / 2.0).powi(2),
        layer_height_mm: h,
        first_layer,
    };
    let clock = std::time::Instant::now();
    let points = points::support_points(part, &rules);
    tracing::debug!(points = points.len(), seconds = clock.elapsed().as_secs_f64(), "sla: support points");
    let rules = tree::TreeRules {
        layer_height: h,
        tip_radius: s.tip_diameter_mm / 2.0,
        pillar_radius: s.pillar_diameter_mm / 2.0,
        base_radius: s.base_diameter_mm / 2.0,
        base_height: options.base_height_mm,
        tip_length: options.tip_length_mm,
        penetration: options.penetration_mm,
        clearance: options.clearance_mm,
        brace_above: s.brace_above_mm,
        brace_radius: s.pillar_diameter_mm / 4.0,
        max_brace_length: options.max_brace_length_mm,
        pad_thickness: s.pad_thickness_mm,
        pad_margin: s.pad_margin_mm,
        pad_merge: 2.0 * s.max_spacing_mm,
        segments: options.pillar_segments,
    };
    let tree = tree::build_tree(&points, part, &rules);
    tracing::debug!(
        pillars = tree.pillars.len(),
        braces = tree.braces.len(),
        seconds = clock.elapsed().as_secs_f64(),
        "sla: support tree"
    );
    (points, tree)
}

/// One layer's image, encoded.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedLayer {
    pub png: Vec<u8>,
    /// Σ grey / 255 over the image.
    pub lit_pixels: f64,
}

/// The layer's image at the display's resolution.
///
/// Part and supports are drawn together without a boolean union: both follow
/// the geometry's orientation rule, so where they overlap the winding is 2
/// and the rasteriser's clamp lights the pixel once. Only pixels that an edge
/// of each crosses can come out brighter than the union's exact coverage.
pub fn rasterize_layer(plan: &SlaPlan, layer: &SlaLayer) -> GreyImage {
    let map = &plan.map;
    let rings: Vec<Vec<Point>> = layer
        .part
        .rings()
        .chain(layer.supports.rings())
        .map(|ring| ring.points().iter().map(|&p| map.to_pixel(p)).collect())
        .collect();
    raster::rasterize(rings.iter().map(Vec::as_slice), map.width_px, map.height_px)
}

/// Every layer rasterised and PNG-encoded, in parallel.
pub fn render(plan: &SlaPlan) -> Result<Vec<RenderedLayer>, SlaError> {
    plan.layers
        .par_iter()
        .map(|layer| {
            let image = rasterize_layer(plan, layer);
            Ok(RenderedLayer { lit_pixels: image.lit_pixels(), png: archive::encode_grey_png(&image)? })
        })
        .collect()
}
