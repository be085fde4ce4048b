//! Flat panels (window blinds, light panels, halftone plates): a pattern
//! clipped to an outline with a solid border and extruded.
//!
//! Islands wholly inside the *inner outline* (the outline shrunk by the
//! border) are cut through as they are. An island the border cuts is, by
//! default ([`BorderIslands::Clip`]), clipped to the inner outline so the
//! pattern runs up to the frame; [`BorderIslands::Solid`] leaves it solid.
//!
//! What clipping guarantees, and why. Every hole lies inside the inner outline,
//! so the frame is at least `border_mm` wide. Clipping only takes area away
//! from an island, so pieces of *different* islands stay at least the
//! pattern's connector width `w` apart. Two things are new: a clipped piece can
//! be thinner than the machine makes (a sliver where an island grazes the inner
//! outline), and one island can fall into several pieces with a strip of
//! material between them that was a tongue of solid before and now joins the
//! frame, a bridge possibly thinner than `w`. So each clipped island is
//! 1. opened by half the profile's minimum feature `f` (shrunk, then grown back):
//!    what is left is the union of the discs of diameter `f` that fit, so every
//!    piece and every part of it is at least `f` across;
//! 2. separated as the connectors are (see the crate's connector construction):
//!    from each piece, the points within `w/2` of the material *and* within `w`
//!    of another piece of the same island are taken away, which leaves the
//!    pieces at least `w` apart for the same reason the connectors do;
//! 3. rid of crumbs: pieces smaller than a `w × w` square stay solid.
//!
//! Steps 1–2 repeat until the pieces no longer change (separation can leave a
//! new thin part for the opening); a pair of pieces still closer than `w` after
//! that keeps only the larger one. An island with no piece left is dropped.
use std::path::Path;

use dualtile_geom::tolerance::AREA_EPS_MM2;
use dualtile_geom::{BoundingBox, DAffine2, Join, Point, Polygon, Region};
use dualtile_mesh::Mesh;
use dualtile_profiles::Printer;
use dualtile_tiling::{TileKind, Tiling};
use serde::Serialize;

use crate::Pattern;
use crate::connectors::disc;
use crate::extrude::{ExtrudeError, extrude};
use crate::gap::boundary_distance_below;
use crate::tolerance::GAP_TOLERANCE_MM;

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

/// What happens to a hollow island the panel's border cuts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum BorderIslands {
    /// Clipped to the inner outline, so the pattern runs to the frame; only
    /// pieces that break the minimum feature or the connector width stay solid.
    #[default]
    Clip,
    /// Left solid whole: only islands wholly inside the inner outline are cut.
    Solid,
}

/// How many solid tiles a panel or sheet aims for when neither a scale nor a
/// tile count is given: a pattern a person would choose, with each shape still
/// large enough to read.
pub const DEFAULT_SOLID_TILES: usize = 16;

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
    /// Islands the border cuts: clipped (default) or left solid.
    pub border_islands: BorderIslands,
    /// The narrowest hole the machine makes, mm (default 0.9, the shipped FDM
    /// profiles' `min_feature_mm`; [`PanelOptions::for_profile`] takes the profile's).
    pub min_feature_mm: f64,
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
            border_islands: BorderIslands::Clip,
            min_feature_mm: 0.9,
        }
    }
}

impl PanelOptions {
    /// A `width_mm × height_mm` panel of the given outline, other options default.
    pub fn sized(outline: Outline, width_mm: f64, height_mm: f64) -> Self {
        Self { outline, width_mm, height_mm, ..Self::default() }
    }

    /// The machine's wall thickness as the panel thickness, its minimum feature as the narrowest hole.
    #[must_use]
    pub fn for_profile(mut self, printer: &Printer) -> Self {
        self.thickness_mm = printer.fabrication().wall_thickness_mm;
        self.min_feature_mm = printer.fabrication().min_feature_mm;
        self
    }
}

/// Why a panel could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PanelError {
    #[error("{field}: {message}")]
    Field { field: &'static str, message: String },
    #[error(
        "no hole fits inside the {width_mm}×{height_mm} mm outline within its {border_mm} mm border; \
         make the panel larger, the pattern smaller or the border narrower"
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
    /// The through-holes: islands inside the inner outline, then the pieces of clipped ones.
    pub holes: Vec<Polygon>,
    /// Islands the border cuts that were clipped and kept (as one or more holes).
    pub clipped: usize,
    /// Islands the border cuts that were left solid.
    pub dropped: usize,
    pub thickness_mm: f64,
    pub mesh: Mesh,
    pub outline_kind: Outline,
    pub border_islands: BorderIslands,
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
    pub border_islands: BorderIslands,
    pub clipped_islands: usize,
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
    positive("min_feature_mm", options.min_feature_mm)?;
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

/// Chord error of the round corners the opening and the separation give clipped holes (mm): far below any
/// printable feature, and coarse enough to keep the rings small.
const CLIP_ARC_ERROR_MM: f64 = 0.01;

/// Most solid tiles a tile count may ask for (the laser's and the shell's guard too).
pub const MAX_TILES: usize = 20_000;

/// The scale for [`crate::PatternOptions::scale`] at which about `n` solid tiles of `tiling` have their centroid
/// inside the outline of `options`, the pattern placed as [`panel`] places it; with the count at that scale.
/// See [`dualtile_geom::scale_for_count`] for how the scale is found.
pub fn scale_for_tiles(tiling: &Tiling, options: &PanelOptions, n: usize) -> Result<(f64, usize), PanelError> {
    if !(1..=MAX_TILES).contains(&n) {
        return Err(field("tiles", format!("must be 1 to {MAX_TILES}, got {n}")));
    }
    let size = Point::new(options.width_mm, options.height_mm);
    if !(size.is_finite() && size.min_element() > 0.0) {
        return Err(field("width_mm", format!("the outline {}×{} mm has no area", size.x, size.y)));
    }
    let solids: Vec<Polygon> =
        tiling.period_polygons().into_iter().filter(|(k, _)| *k == TileKind::Solid).map(|(_, p)| p).collect();
    let sites: Vec<Point> = solids.iter().map(Polygon::centroid).collect();
    let anchor = sites.first().copied().unwrap_or(Point::ZERO);
    let outline = Region::from_polygon(&outline_polygon(options.outline, size));
    let placement = |s: f64| {
        let centre = options.pattern_centre.unwrap_or(anchor * s);
        DAffine2::from_translation(size / 2.0 - centre) * DAffine2::from_scale(Point::splat(s))
    };
    dualtile_geom::scale_for_count(tiling.lattice(), &sites, &outline, n, placement)
        .ok_or_else(|| field("tiles", "the tiling has no solid tiles or a degenerate lattice".to_owned()))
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
    let mut clipped_pieces = Vec::new();
    let (mut clipped, mut dropped) = (0, 0);
    let width = pattern.min_connector_width_mm();
    for island in pattern.hollows_within(window) {
        let placed = island.translated(shift);
        let region = Region::from_polygon(&placed);
        if region.difference(&inner).area() <= AREA_EPS_MM2 {
            holes.push(placed);
        } else if region.intersection(&outline_region).area() > AREA_EPS_MM2 {
            let pieces = match options.border_islands {
                BorderIslands::Clip => clip_island(&region, &inner, width, options.min_feature_mm),
                BorderIslands::Solid => Vec::new(),
            };
            if pieces.is_empty() {
                dropped += 1;
            } else {
                clipped += 1;
                clipped_pieces.extend(pieces);
            }
        }
    }
    holes.extend(clipped_pieces);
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
        clipped,
        dropped,
        thickness_mm: options.thickness_mm,
        mesh,
        outline_kind: options.outline,
        border_islands: options.border_islands,
    })
}

/// A ring that touches itself at a vertex (the booleans' output where an opening pinches a piece to a point) as
/// the simple counter-clockwise loops it is made of; clockwise loops (material it would enclose) are left out, so
/// the loops are filled. Touching loops are then closer than any connector and the caller keeps the larger.
fn split_at_repeats(ring: &Polygon) -> Vec<Polygon> {
    let key = |p: Point| (p.x.to_bits(), p.y.to_bits());
    let mut seen = std::collections::HashMap::new();
    let mut stack: Vec<Point> = Vec::with_capacity(ring.len());
    let mut loops = Vec::new();
    for &p in ring.points() {
        if let Some(&k) = seen.get(&key(p)) {
            let tail: Vec<Point> = stack.drain(k + 1..).collect();
            for q in &tail {
                seen.remove(&key(*q));
            }
            let mut points = vec![p];
            points.extend(tail);
            loops.push(points);
        } else {
            seen.insert(key(p), stack.len());
            stack.push(p);
        }
    }
    loops.push(stack);
    loops
        .into_iter()
        .filter(|points| points.len() >= 3)
        .map(Polygon::from_points_unchecked)
        .filter(|p| p.signed_area() > 0.0)
        .collect()
}

/// The holes an island cut by the border leaves inside `inner`, each at least `min_feature` across and at least
/// `width` from the others (see the module docs for the three steps and why they hold). Empty when nothing that
/// wide is left.
fn clip_island(island: &Region, inner: &Region, width: f64, min_feature: f64) -> Vec<Polygon> {
    let join = Join::Round { max_error_mm: CLIP_ARC_ERROR_MM };
    let cutoff = width - GAP_TOLERANCE_MM;
    let mut pieces = island.intersection(inner);
    // The opening is idempotent, so one round settles an island that stays one piece or whose pieces are apart
    // already; separation can leave a new thin part for the next opening, and a few rounds settle that.
    for _ in 0..4 {
        let opened = pieces.offset(-min_feature / 2.0, join).offset(min_feature / 2.0, join).intersection(&pieces);
        let parts: Vec<Region> = opened
            .parts
            .into_iter()
            .map(|p| Region::from_polygon(&p.outer))
            .filter(|p| p.area() >= width * width)
            .collect();
        let close = |i: usize, j: usize| {
            parts[i]
                .parts
                .iter()
                .any(|a| parts[j].parts.iter().any(|b| boundary_distance_below(&a.outer, &b.outer, cutoff).is_some()))
        };
        let crowded = (0..parts.len()).any(|i| (i + 1..parts.len()).any(|j| close(i, j)));
        if !crowded {
            pieces = parts.iter().fold(Region::empty(), |acc, p| acc.union(p));
            break;
        }
        let separated: Vec<Region> = (0..parts.len())
            .map(|i| {
                let others =
                    parts.iter().enumerate().filter(|&(j, _)| j != i).fold(Region::empty(), |acc, (_, o)| acc.union(o));
                let part = &parts[i];
                part.offset(-width / 2.0, join).union(&part.difference(&others.offset(width, join)))
            })
            .collect();
        pieces = separated.iter().fold(Region::empty(), |acc, p| acc.union(p));
    }
    let mut candidates: Vec<Polygon> = pieces
        .parts
        .into_iter()
        .flat_map(|p| split_at_repeats(&p.outer))
        .filter(|p| {
            p.area() >= width * width
                && p.is_simple()
                && !Region::from_polygon(p).offset(-min_feature / 2.0 + CLIP_ARC_ERROR_MM, join).is_empty()
        })
        .collect();
    candidates.sort_by(|a, b| b.area().total_cmp(&a.area()));
    let mut kept: Vec<Polygon> = Vec::new();
    for piece in candidates {
        if kept.iter().all(|k| boundary_distance_below(k, &piece, cutoff).is_none()) {
            kept.push(piece);
        }
    }
    kept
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
            border_islands: self.border_islands,
            clipped_islands: self.clipped,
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
