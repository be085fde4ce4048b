//! Dual tilings on 3D models (Liu et al. 2020 §4.3): a surface with a 2D map, the tiling's hollow tiles laid
//! over the map and cut out, the rest re-meshed and mapped back to 3D, then thickened into one closed shell.
//!
//! Stages, each a function of its input and options:
//! 1. a [`MappedSurface`]: a built-in surface of revolution with its exact, seamless map ([`Primitive`]), or (once
//!    a user's model, loaded and repaired by [`load_model`] and flattened by [`map_model`] (cut open along a
//!    seam if closed, and zipped shut again after the cut);
//! 2. a [`Placement`] of the tiling in the map's plane, from a target tile count or a period, snapped so that the
//!    pattern wraps around a surface of revolution with no seam;
//! 3. the connector stage's fabricable pattern at the placement's scale ([`pattern::placed_pattern`]), its hollow
//!    islands cut by [`cut()`];
//! 4. [`thicken()`] into a closed body; [`check`] verifies it.
//!
//! [`make_shell`] runs 2–4; [`Shell::write`] writes shell.stl, shell.3mf, shell.json, shell.png and
//! midsurface.json.
pub mod check;
pub mod coverage;
pub mod cut;
pub mod design;
pub mod from_model;
mod model;
pub mod output;
pub mod pattern;
pub mod placement;
pub mod render;
mod revolve;
pub mod surface;
pub mod thicken;
pub mod widen;

use dualtile_geom::{BoundingBox, DAffine2, PeriodicPattern, Point, Polygon, lattice_translations};
use dualtile_mesh::{Mesh, Vec3};
use dualtile_tiling::Tiling;
use serde::Serialize;

pub use check::{BodyReport, body_report, min_thickness};
pub use cut::{CutOptions, CutSurface, cut};
pub use design::{OptimizeError, Optimized, ShellDesign, optimize_model_shell, optimize_shell};
pub use dualtile_param::ParamOptions;
pub use from_model::{
    ModelSummary, ModelSurface, make_model_shell, map_model, model_param_options, model_shell_options,
    parse_seam_direction,
};
pub use model::{ModelReport, load_model, repair};
pub use output::{DistortionSummary, ShellReport};
pub use placement::{Placement, Scale};
pub use revolve::{Primitive, revolve};
pub use surface::{FaceStretch, MappedSurface};
pub use thicken::{Thickened, thicken};

/// Why a shell could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ShellError {
    #[error("model: {0}")]
    Model(String),
    #[error("primitive {0}")]
    Primitive(String),
    #[error("surface map: {0}")]
    Surface(String),
    #[error("placement: {0}")]
    Placement(String),
    #[error("pattern: {0}")]
    Pattern(String),
    #[error("options: {0}")]
    Options(String),
    #[error("shell: {0}")]
    Shell(String),
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("internal: {0}")]
    Internal(String),
    #[error("the shell stage was cancelled")]
    Cancelled,
}

/// Options of [`make_shell`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ShellOptions {
    /// Wall thickness (mm). Default 1.2 (Liu §4.3); the CLI takes it from the printer profile.
    pub wall_mm: f64,
    /// Width of the solid bridges between hollow tiles, where the map does not stretch (mm). Default 1.0.
    pub connector_width_mm: f64,
    /// How big the tiling is laid. Default: about 150 hollow tiles.
    pub scale: Scale,
    pub cut: CutOptions,
    /// Side of each view in shell.png (px). Default 400.
    pub render_px: u32,
    /// Polled between placement, cut and thickening; once set, the shell stage returns
    /// [`ShellError::Cancelled`]. Default: never.
    #[serde(skip)]
    pub cancel: dualtile_cancel::Cancel,
}

impl Default for ShellOptions {
    fn default() -> Self {
        Self {
            wall_mm: 1.2,
            connector_width_mm: 1.0,
            scale: Scale::Tiles(150),
            cut: CutOptions::default(),
            render_px: 400,
            cancel: dualtile_cancel::Cancel::never(),
        }
    }
}

impl ShellOptions {
    pub(crate) fn validate(&self) -> Result<(), ShellError> {
        let positive = |name: &str, v: f64, max: f64| {
            if v.is_finite() && v > 0.0 && v <= max {
                Ok(())
            } else {
                Err(ShellError::Options(format!("{name} must be in (0, {max}], got {v}")))
            }
        };
        positive("wall_mm", self.wall_mm, 50.0)?;
        positive("connector_width_mm", self.connector_width_mm, 50.0)?;
        positive("cut.edge_mm", self.cut.edge_mm, 100.0)?;
        if !(self.cut.bridge_mm.is_finite() && (0.0..=50.0).contains(&self.cut.bridge_mm)) {
            return Err(ShellError::Options(format!("cut.bridge_mm must be in [0, 50], got {}", self.cut.bridge_mm)));
        }
        match self.scale {
            Scale::Tiles(0) => Err(ShellError::Options("the tile count must be at least 1".into())),
            Scale::Tiles(n) if n > 20_000 => Err(ShellError::Options(format!("{n} tiles is more than 20000"))),
            Scale::PeriodMm(p) => positive("period", p, 10_000.0),
            Scale::Tiles(_) => Ok(()),
        }
    }
}

/// The shell and everything the later stages and the report need.
#[derive(Debug, Clone)]
pub struct Shell {
    /// The closed, outward body.
    pub mesh: Mesh,
    /// The cut mid-surface the body was thickened from.
    pub mid: Mesh,
    /// Wall thickness per mid-surface vertex (mm).
    pub thickness_mm: Vec<f64>,
    /// Connector sites on the mid-surface: the copies over the surface of the tiling vertices (a wrapping map's
    /// seam copies counted once) that lie on the boundary of at least one hole actually cut, and where the map is
    /// faithful enough to cut holes. "On the boundary" is: within [`CONNECTOR_REACH_WIDTHS`] connector widths of
    /// it in the map's plane (the widest connector, or `ShellOptions::connector_width_mm` if wider), since a site
    /// sits at the holes' corners, up to about two widths from an acute one. Sites in solid zones (by a sphere's
    /// polar caps, along a rim or a model's seam, where every hole around them was left solid) join nothing and
    /// are left out.
    pub connectors: Vec<Vec3>,
    /// For each of `connectors`, which site it is a copy of: the tiling vertex index (`Tiling::tiling_vertices`,
    /// `Pattern::connectors`, the `widths` of [`shell_with_connector_widths`]) for [`make_shell`] and
    /// [`shell_with_connector_widths`]; the index into `connector_sites` for [`shell_from_pattern`].
    pub connector_vertex: Vec<usize>,
    /// For each of `connectors`, its point in the map's plane (where [`widen::LocalWidening`] widens it).
    pub connector_uv: Vec<Point>,
    pub report: ShellReport,
    /// The tiles in their tones over the map, for shell.png ([`render::render_textured`]).
    pub texture: Option<std::sync::Arc<render::Texture>>,
}

/// Lays `tiling` over `surface`, cuts the fabricable pattern's hollow islands (every connector
/// `options.connector_width_mm` wide) and thickens the rest into a shell.
pub fn make_shell(surface: &MappedSurface, tiling: &Tiling, options: &ShellOptions) -> Result<Shell, ShellError> {
    options.validate()?;
    surface.validate()?;
    let placement = choose_placement(surface, tiling, options)?;
    options.cancel.check().map_err(|_| ShellError::Cancelled)?;
    let widths = vec![options.connector_width_mm; tiling.tiling_vertices.len()];
    shell_with_connector_widths(surface, tiling, placement, &widths, options)
}

/// The shell for a given placement with one connector width per tiling vertex: `widths[i]` (mm, in the plane) is
/// the connector at `Tiling::tiling_vertices[i]` (`Pattern::connectors[i]`) and at every lattice copy of it. This is
/// the re-cut a strength loop asks for: widen the connectors at weak tiling vertices and call again with the same
/// `placement` (from [`choose_placement`] or a previous [`Shell::report`]), so the holes stay where they were.
///
/// In the result, `Shell::connectors[k]` is a copy of tiling vertex `Shell::connector_vertex[k]` on the
/// mid-surface.
pub fn shell_with_connector_widths(
    surface: &MappedSurface,
    tiling: &Tiling,
    placement: Placement,
    widths: &[f64],
    options: &ShellOptions,
) -> Result<Shell, ShellError> {
    options.validate()?;
    surface.validate()?;
    if widths.len() != tiling.tiling_vertices.len() {
        return Err(ShellError::Options(format!(
            "{} connector widths for the tiling's {} tiling vertices",
            widths.len(),
            tiling.tiling_vertices.len()
        )));
    }
    recut_shell(surface, tiling, placement, widths, options, &Some)
}

/// The shell for a given placement with every connector `base_width_mm` wide except the single copies
/// `widening` widens (see [`widen`]): the FEM loop's re-cut when only the connectors near over-stressed nodes are to
/// grow. With no copy widened it is [`shell_with_connector_widths`] at the uniform width, to the byte.
pub fn shell_with_widened_copies(
    surface: &MappedSurface,
    tiling: &Tiling,
    placement: Placement,
    base_width_mm: f64,
    widening: &widen::LocalWidening,
    options: &ShellOptions,
) -> Result<Shell, ShellError> {
    options.validate()?;
    surface.validate()?;
    let widths = vec![base_width_mm; tiling.tiling_vertices.len()];
    if widening.is_empty() {
        return shell_with_connector_widths(surface, tiling, placement, &widths, options);
    }
    recut_shell(surface, tiling, placement, &widths, options, &|hole| widening.apply(hole))
}

fn recut_shell(
    surface: &MappedSurface,
    tiling: &Tiling,
    placement: Placement,
    widths: &[f64],
    options: &ShellOptions,
    edit: &dyn Fn(Polygon) -> Option<Polygon>,
) -> Result<Shell, ShellError> {
    let pattern = pattern::placed_pattern(tiling, &placement, widths)?;
    let (sites, vertex) = replicate(&pattern::connector_sites(&pattern), pattern.lattice, surface);
    let mut options = options.clone();
    options.cut.bridge_mm = pattern.connectors.iter().map(|c| c.width_mm).fold(0.0, f64::max);
    let solids = PeriodicPattern { lattice: pattern.lattice, islands: pattern.solid_tiles.clone() };
    let mut shell = shell_from_holes(surface, &pattern.hollows, &solids, &sites, Some(placement), &options, edit)?;
    shell.connector_vertex = shell.connector_vertex.iter().map(|&k| vertex[k]).collect();
    Ok(shell)
}

/// The shell for holes given as a pattern already in the map's plane (e.g. [`pattern::placed_pattern`]'s, or any
/// other moved by [`pattern::transform_pattern`]); `connector_sites` are plane points reported in 3D (those by a
/// hole cut, see [`Shell::connectors`]), and `Shell::connector_vertex[k]` is the index in `connector_sites` of
/// `Shell::connectors[k]`.
pub fn shell_from_pattern(
    surface: &MappedSurface,
    pattern: &PeriodicPattern,
    connector_sites: &[Point],
    placement: Option<Placement>,
    options: &ShellOptions,
) -> Result<Shell, ShellError> {
    let no_tiles = PeriodicPattern { lattice: pattern.lattice, islands: Vec::new() };
    shell_from_holes(surface, pattern, &no_tiles, connector_sites, placement, options, &Some)
}

fn shell_from_holes(
    surface: &MappedSurface,
    pattern: &PeriodicPattern,
    solid_tiles: &PeriodicPattern,
    connector_sites: &[Point],
    placement: Option<Placement>,
    options: &ShellOptions,
    edit: &dyn Fn(Polygon) -> Option<Polygon>,
) -> Result<Shell, ShellError> {
    options.validate()?;
    options.cancel.check().map_err(|_| ShellError::Cancelled)?;
    let cut = cut::cut_edited(surface, pattern, &options.cut, edit)?;
    options.cancel.check().map_err(|_| ShellError::Cancelled)?;
    let thickness = vec![options.wall_mm; cut.mesh.vertices.len()];
    let thick = thicken(&cut.mesh, &thickness)?;
    // Only sites by a hole actually cut: elsewhere (a sphere's caps, along a rim or a model's seam) the surface is
    // solid and a site there joins nothing.
    let near = cut::near_cut_holes(&cut, surface.u_period, connector_sites, connector_reach_mm(options));
    let kept: Vec<usize> = (0..connector_sites.len()).filter(|&k| near[k]).collect();
    let kept_sites: Vec<Point> = kept.iter().map(|&k| connector_sites[k]).collect();
    let (connector_vertex, connectors): (Vec<usize>, Vec<Vec3>) =
        cut::map_points(surface, &kept_sites, &options.cut).into_iter().map(|(i, p)| (kept[i], p)).unzip();
    let body = body_report(&thick.mesh);
    if !body.is_one_closed_outward_body() {
        return Err(ShellError::Shell(format!("the thickened shell is not one closed outward body: {body:?}")));
    }
    let min_wall = min_thickness(&thick.mesh, 3.0 * options.wall_mm);
    // The side of the square each hollow tile has to itself in the plane.
    let spacing = (pattern.cell_area() / pattern.islands.len().max(1) as f64).sqrt();
    let coverage = coverage::coverage(surface, &cut.holes_uv, spacing);
    let report = ShellReport::new(surface, &cut, &thick, &body, min_wall, placement, options).with_coverage(coverage);
    let connector_uv: Vec<Point> = connector_vertex.iter().map(|&k| connector_sites[k]).collect();
    let widest = options.connector_width_mm.max(options.cut.bridge_mm);
    let texture = render::Texture::new(
        surface,
        solid_tiles,
        &cut.holes_uv,
        connector_sites,
        &connector_uv,
        widest,
        connector_reach_mm(options),
    );
    Ok(Shell {
        mesh: thick.mesh,
        mid: cut.mesh,
        thickness_mm: thickness,
        connectors,
        connector_vertex,
        connector_uv,
        report,
        texture: Some(std::sync::Arc::new(texture)),
    })
}

/// How many connector widths from a hole cut (in the plane) a connector site may be and still be on its edge.
/// A site is a tiling vertex, at the corners of the holes around it: (w/2)/sin(θ/2) from the corner of a hole
/// whose corner there has angle θ (one width at 60°, two at 29°), plus what the cut shrank the hole by for the
/// map's stretch (under 0.41 w at the default `min_stretch`). On the camel–dog tiling the sites by a hole cut are
/// at most 2 w from it, the sites whose every hole was left solid at least 5 w (a tile's width) from any.
pub const CONNECTOR_REACH_WIDTHS: f64 = 3.0;

/// [`CONNECTOR_REACH_WIDTHS`] of the widest connector (or of `connector_width_mm` if wider), in mm.
fn connector_reach_mm(options: &ShellOptions) -> f64 {
    CONNECTOR_REACH_WIDTHS * options.connector_width_mm.max(options.cut.bridge_mm)
}

pub(crate) fn uv_bounds(surface: &MappedSurface) -> BoundingBox {
    BoundingBox::from_points(&surface.uv.iter().map(|p| Point::from_array(*p)).collect::<Vec<_>>())
}

/// Copies of `points` at every lattice translation that lands them on the map, with the index each copies. On a
/// wrapping map a copy on `u = period` is the one on `u = 0` and is left out.
fn replicate(points: &[Point], lattice: [Point; 2], surface: &MappedSurface) -> (Vec<Point>, Vec<usize>) {
    let window = uv_bounds(surface);
    let (mut out, mut index) = (Vec::new(), Vec::new());
    if lattice[0].perp_dot(lattice[1]).abs() < 1e-12 || window.is_empty() {
        return (out, index);
    }
    for (k, &p) in points.iter().enumerate() {
        let reach = BoundingBox { min: window.min - p, max: window.max - p };
        for (_, offset) in lattice_translations(lattice, reach) {
            let q = p + offset;
            let repeated = surface.u_period.is_some_and(|period| q.x >= period - 1e-9);
            if window.contains(q) && !repeated {
                out.push(q);
                index.push(k);
            }
        }
    }
    (out, index)
}

/// The scale (and on a wrapping map, the rotation and wrap vector) that best meets `options.scale`.
pub fn choose_placement(
    surface: &MappedSurface,
    tiling: &Tiling,
    options: &ShellOptions,
) -> Result<Placement, ShellError> {
    let lattice = tiling.lattice();
    let cell_area = lattice[0].perp_dot(lattice[1]).abs();
    let hollows = pattern::hollows_per_period(tiling).max(1) as f64;
    let faithful = cut::faithful_area(surface, &options.cut);
    if faithful <= 0.0 {
        return Err(ShellError::Placement("no part of the surface's map is faithful enough to cut holes in".into()));
    }
    // The holes the cut would take at a placement, counted on the pattern fabricated there, or at a scale within
    // 3 % of it and scaled (connectors then off by at most 3 %, a few hundredths of a mm): fabricating is most of
    // the cost of a candidate, and the candidates' scales cluster.
    let widths = vec![options.connector_width_mm; tiling.tiling_vertices.len()];
    let mut fabricated: Vec<(f64, PeriodicPattern)> = Vec::new();
    let mut count = |p: &Placement| -> Result<usize, ShellError> {
        let near = fabricated.iter().position(|(s, _)| (p.scale / s - 1.0).abs() <= 0.03);
        let k = if let Some(k) = near {
            k
        } else {
            fabricated.push((p.scale, pattern::fabricated_at(tiling, p.scale, &widths)?.hollows));
            fabricated.len() - 1
        };
        let (scale, hollows) = &fabricated[k];
        let transform = p.rest_transform() * DAffine2::from_scale(Point::splat(p.scale / scale));
        Ok(cut::choose_holes(surface, &pattern::transform_pattern(hollows, transform), &options.cut).unique)
    };
    let target_scale = match options.scale {
        Scale::Tiles(n) => (faithful * hollows / (n as f64 * cell_area)).sqrt(),
        Scale::PeriodMm(p) => p / lattice[0].length(),
    };
    match (surface.u_period, options.scale) {
        (Some(period), Scale::PeriodMm(_)) => {
            Ok(placement::wrapping_candidates(lattice, period, target_scale, 1.5)?[0])
        }
        (Some(period), Scale::Tiles(n)) => {
            // Holes near rims and uncut zones are dropped, so the best count often sits at a slightly smaller
            // scale than the area estimate: try the nearest few candidates and keep the closest count.
            let candidates = placement::wrapping_candidates(lattice, period, target_scale * 0.9, 1.5)?;
            // Within a tenth of the target, the least turned tiling wins (its shapes stand upright).
            let mut scored = Vec::new();
            let mut refused = None;
            for p in candidates.into_iter().take(14) {
                // A scale too small for the connectors is no candidate; say why if none is left.
                match count(&p) {
                    Ok(got) => scored.push((got.abs_diff(n), p)),
                    Err(e) => refused = Some(e),
                }
            }
            if let (true, Some(e)) = (scored.is_empty(), refused) {
                return Err(e);
            }
            let close = |miss: usize| miss * 10 <= n.max(20);
            let best = scored
                .iter()
                .filter(|(miss, _)| close(*miss))
                .min_by(|a, b| a.1.rotation_deg.abs().total_cmp(&b.1.rotation_deg.abs()))
                .or_else(|| scored.iter().min_by_key(|(miss, _)| *miss))
                .ok_or_else(|| ShellError::Placement("no lattice vector fits around the surface".into()))?;
            Ok(best.1)
        }
        (None, Scale::PeriodMm(_)) => {
            Ok(Placement { scale: target_scale, rotation_deg: 0.0, wrap: [0, 0], repeats_around: 0 })
        }
        (None, Scale::Tiles(n)) => {
            let mut p = Placement { scale: target_scale, rotation_deg: 0.0, wrap: [0, 0], repeats_around: 0 };
            for _ in 0..4 {
                let got = count(&p)?.max(1);
                if got.abs_diff(n) * 20 <= n {
                    break;
                }
                p.scale *= (got as f64 / n as f64).sqrt();
            }
            Ok(p)
        }
    }
}

/// The similarity of a placement, for callers that move their own pattern with it.
pub fn placement_transform(p: &Placement) -> DAffine2 {
    p.transform()
}
