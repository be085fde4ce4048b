//! The tiling artifact and its files: tiling.json, tiling.svg, tiling.png.
use std::path::Path;

use dualtile_geom::raster::{Raster, RasterError, Rgba};
use dualtile_geom::svg::{Style, SvgDocument};
use dualtile_geom::{BoundingBox, Point, Polygon};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::rules::{Rule, TileKind};
use crate::search::Candidate;
use crate::tones::{self, SOURCE_RGBA, hex, tone_rgba};

pub use crate::tones::{HOLLOW_TONES, OUTLINE_RGBA, SOLID_TONES, VERTEX_RGBA};
/// The first solid tone, for a picture that paints the solid in one colour.
pub const SOLID_RGBA: Rgba = SOLID_TONES[0];
/// The first hollow tone, far from the teals in lightness.
pub const HOLLOW_RGBA: Rgba = HOLLOW_TONES[0];
/// Preview resolution.
pub const PNG_PX_PER_MM: f64 = 4.0;

/// Eq. 3 fidelity of each tile to its source shape.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fidelity {
    pub solid: f64,
    pub hollow: f64,
}

/// Why a tiling.json could not be used.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TilingFileError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("not a tiling.json: {0}")]
    Json(String),
    #[error("tiling.json: {field}: {message}")]
    Field { field: String, message: String },
}

/// One tile of the period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tile {
    pub kind: TileKind,
    pub points: Vec<[f64; 2]>,
}

impl Tile {
    pub fn polygon(&self) -> Polygon {
        Polygon::from_points_unchecked(self.points.iter().map(|&[x, y]| Point::new(x, y)).collect())
    }
}

/// The tiling as written to tiling.json: `tiles` are one period, already
/// placed; the whole tiling is `tiles` translated by i·a + j·b.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tiling {
    pub rule: Rule,
    pub lattice: [[f64; 2]; 2],
    pub tiles: Vec<Tile>,
    /// Every tiling vertex of the period (the corners of its solid tiles).
    pub tiling_vertices: Vec<[f64; 2]>,
    /// Liu Eq. 1 with λ as given.
    pub energy: f64,
    pub fidelity: Fidelity,
    pub primary: String,
    pub secondary: String,
    /// The hollow matches the secondary shape's mirror image.
    pub secondary_mirrored: bool,
    pub lambda: f64,
    /// The four tiling vertices of the first solid tile, v1..v4.
    pub quad: [[f64; 2]; 4],
    /// TAR/DSW cost of S2 against the uncoupled hollow.
    pub match_cost: f64,
    /// TAR dissimilarity of each tile to its source.
    pub tar: Fidelity,
    /// Weight of S1 in each coupled arc (1 = that arc is S1's, unchanged).
    pub arc_weights: [f64; 4],
    /// Each source shape as aligned onto the period's first tile of its kind
    /// when its φ was measured (fidelity.png draws them). Absent in a
    /// tiling.json written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aligned_sources: Option<AlignedSources>,
}

/// The source shapes in tiling coordinates, placed as their φ was measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlignedSources {
    /// S1 over the first solid tile.
    pub solid: Vec<[f64; 2]>,
    /// S2 (mirrored when `secondary_mirrored`) over the first hollow tile.
    pub hollow: Vec<[f64; 2]>,
}

fn xy(p: Point) -> [f64; 2] {
    [p.x, p.y]
}

impl Tiling {
    pub fn from_candidate(c: &Candidate, primary: &str, secondary: &str, lambda: f64) -> Self {
        let layout = &c.scheme.layout;
        // The period's first placement carries T1 and T2 to the first tiles of tiling.json.
        let first = layout.period.first().copied().unwrap_or(dualtile_geom::DAffine2::IDENTITY);
        let placed = |p: &Polygon| p.transformed(first).points().iter().copied().map(xy).collect();
        let aligned_sources =
            Some(AlignedSources { solid: placed(&c.coupled.s1_aligned), hollow: placed(&c.coupled.s2_aligned) });
        let tiles = layout
            .period_tiles(&c.coupled.t1, &c.coupled.t2)
            .into_iter()
            .map(|(kind, poly)| Tile { kind, points: poly.points().iter().copied().map(xy).collect() })
            .collect();
        Self {
            rule: layout.rule,
            lattice: layout.lattice.map(xy),
            tiles,
            tiling_vertices: layout.period_vertices().into_iter().map(xy).collect(),
            energy: c.coupled.energy,
            fidelity: Fidelity { solid: c.coupled.solid.phi, hollow: c.coupled.hollow.phi },
            primary: primary.to_owned(),
            secondary: secondary.to_owned(),
            secondary_mirrored: c.mirrored,
            lambda,
            quad: layout.vertices.map(xy),
            match_cost: c.match_cost,
            tar: Fidelity { solid: c.coupled.solid.tar, hollow: c.coupled.hollow.tar },
            arc_weights: c.coupled.weights,
            aligned_sources,
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a tiling always serialises") + "\n"
    }

    /// Reads a tiling.json written by [`Tiling::to_json`], checking what downstream stages rely on.
    pub fn from_json(text: &str) -> Result<Self, TilingFileError> {
        let tiling: Self = serde_json::from_str(text).map_err(|e| TilingFileError::Json(e.to_string()))?;
        tiling.validate()?;
        Ok(tiling)
    }

    /// [`Tiling::from_json`] on a file.
    pub fn read(path: &Path) -> Result<Self, TilingFileError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| TilingFileError::Io { path: path.display().to_string(), message: e.to_string() })?;
        Self::from_json(&text)
    }

    fn validate(&self) -> Result<(), TilingFileError> {
        let bad = |field: String, message: &str| Err(TilingFileError::Field { field, message: message.to_owned() });
        let [a, b] = self.lattice();
        if !(a.is_finite() && b.is_finite()) {
            return bad("lattice".into(), "coordinates must be finite");
        }
        if a.perp_dot(b).abs() <= 1e-9 * a.length().max(1.0) * b.length().max(1.0) {
            return bad("lattice".into(), "the two lattice vectors are parallel or zero; a tiling needs a 2D lattice");
        }
        for kind in [TileKind::Solid, TileKind::Hollow] {
            if !self.tiles.iter().any(|t| t.kind == kind) {
                return bad("tiles".into(), &format!("no {kind:?} tile in the period").to_lowercase());
            }
        }
        for (i, tile) in self.tiles.iter().enumerate() {
            if tile.points.len() < 3 {
                return bad(format!("tiles[{i}].points"), "a tile needs at least 3 points");
            }
            if let Some(k) = tile.points.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
                return bad(format!("tiles[{i}].points[{k}]"), "coordinates must be finite");
            }
            if tile.polygon().area() <= 0.0 {
                return bad(format!("tiles[{i}].points"), "the tile has zero area");
            }
        }
        Ok(())
    }

    /// The lattice vectors (mm).
    pub fn lattice(&self) -> [Point; 2] {
        self.lattice.map(|[x, y]| Point::new(x, y))
    }

    /// One period's tiles as polygons, in file order.
    pub fn period_polygons(&self) -> Vec<(TileKind, Polygon)> {
        self.tiles.iter().map(|t| (t.kind, t.polygon())).collect()
    }

    /// The tiles of the periods at (i, j) for i, j in `range`.
    pub fn patch(&self, range: std::ops::RangeInclusive<i32>) -> Vec<(TileKind, Polygon)> {
        let [a, b] = self.lattice();
        let period = self.period_polygons();
        let mut out = Vec::new();
        for i in range.clone() {
            for j in range.clone() {
                let offset = a * f64::from(i) + b * f64::from(j);
                out.extend(period.iter().map(|(k, p)| (*k, p.translated(offset))));
            }
        }
        out
    }

    /// The window the previews show: about three by three periods.
    pub fn preview_view(&self) -> BoundingBox {
        let full = self.patch(0..=2).iter().fold(BoundingBox::EMPTY, |b, (_, p)| b.union(p.bbox()));
        let shrink = full.size() * 0.12;
        BoundingBox { min: full.min + shrink, max: full.max - shrink }
    }

    /// The tiles the previews show (those overlapping [`Tiling::preview_view`]) and the tone each is drawn in:
    /// tiles of one kind that touch get different tones.
    pub fn preview_tiles(&self) -> (Vec<(TileKind, Polygon)>, Vec<u8>) {
        let view = self.preview_view();
        let tiles: Vec<_> = self.patch(-3..=5).into_iter().filter(|(_, p)| p.bbox().overlaps(&view)).collect();
        let tones = tones::tones_of(&tiles);
        (tiles, tones)
    }

    /// The tiles, their tones and the tiling vertices inside [`Tiling::preview_view`].
    fn visible(&self) -> Visible {
        let view = self.preview_view();
        let (tiles, tones) = self.preview_tiles();
        let [a, b] = self.lattice();
        let mut vertices = Vec::new();
        for i in -3..=5 {
            for j in -3..=5 {
                for &[x, y] in &self.tiling_vertices {
                    let p = Point::new(x, y) + a * f64::from(i) + b * f64::from(j);
                    if view.contains(p) {
                        vertices.push(p);
                    }
                }
            }
        }
        (view, tiles, tones, vertices)
    }

    /// About three by three periods: every tile filled in one of its kind's two tones (tiles of one kind
    /// that touch differ) and outlined, the tiling vertices marked.
    pub fn svg(&self) -> String {
        let (view, tiles, tones, vertices) = self.visible();
        let mut doc = SvgDocument::new(view);
        let stroke = view.diagonal() * 0.0012;
        let outline = hex(OUTLINE_RGBA);
        for ((kind, poly), tone) in tiles.iter().zip(&tones) {
            doc.polygon(poly, &Style::filled(&hex(tone_rgba(*kind, *tone))).with_stroke(&outline, stroke));
        }
        for v in vertices {
            doc.circle(v, view.diagonal() * 0.003, &Style::filled(&hex(VERTEX_RGBA)));
        }
        doc.finish()
    }

    /// The same picture as [`Tiling::svg`], as PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>, RasterError> {
        let (view, tiles, tones, vertices) = self.visible();
        // Keep big tilings within a sensible image size.
        let px_per_mm = PNG_PX_PER_MM.min(1600.0 / view.size().max_element().max(1.0));
        let mut raster = Raster::new(view, px_per_mm, [255, 255, 255, 255])?;
        for ((kind, poly), tone) in tiles.iter().zip(&tones) {
            raster.fill_polygon(poly, tone_rgba(*kind, *tone));
        }
        for (_, poly) in &tiles {
            raster.stroke_polygon(poly, OUTLINE_RGBA, 1.2 / px_per_mm);
        }
        for v in vertices {
            raster.dot(v, 2.6 / px_per_mm, VERTEX_RGBA);
        }
        raster.encode_png()
    }

    /// The period's first tile of `kind`.
    fn first_tile(&self, kind: TileKind) -> Option<Polygon> {
        self.tiles.iter().find(|t| t.kind == kind).map(Tile::polygon)
    }

    /// fidelity.png: each source shape over the tile it became (the solid on the left, the hollow on the
    /// right, at one scale), aligned as its φ was measured, with φ written under it. The tile is filled,
    /// the source drawn as a vermilion outline, so where they differ — the area φ counts — is where the
    /// outline leaves the fill.
    pub fn fidelity_png(&self) -> Result<Vec<u8>, RasterError> {
        const PANEL_PX: f64 = 520.0;
        const MARGIN_PX: f64 = 28.0;
        let line = f64::from(dualtile_geom::raster::TEXT_LINE_PX);
        let sources = self.aligned_sources.as_ref();
        let ring = |points: &[[f64; 2]]| {
            Polygon::from_points_unchecked(points.iter().map(|&[x, y]| Point::new(x, y)).collect())
        };
        let kinds = [
            (TileKind::Solid, &self.primary, self.fidelity.solid, sources.map(|s| ring(&s.solid)), false),
            (
                TileKind::Hollow,
                &self.secondary,
                self.fidelity.hollow,
                sources.map(|s| ring(&s.hollow)),
                self.secondary_mirrored,
            ),
        ];
        let groups: Vec<_> = kinds
            .into_iter()
            .filter_map(|(kind, name, phi, source, mirrored)| {
                let tile = self.first_tile(kind)?;
                let bbox = source.as_ref().map_or(tile.bbox(), |s| tile.bbox().union(s.bbox()));
                Some((kind, name, phi, tile, source, mirrored, bbox))
            })
            .collect();
        // One scale for both, so the picture also shows how big each tile is beside the other.
        let largest = groups.iter().map(|g| g.6.size().max_element()).fold(0.0, f64::max).max(1e-6);
        let px_per_mm = PANEL_PX / largest;
        let (margin, text_band) = (MARGIN_PX / px_per_mm, (3.0 * line + MARGIN_PX) / px_per_mm);
        let panel_mm = PANEL_PX / px_per_mm;
        // Panel k spans x in [margin + k·(panel + margin), … + panel], y in [margin, margin + panel]; the labels
        // go in the band below y = 0.
        let width = groups.len() as f64 * (panel_mm + margin) + margin;
        let view = BoundingBox { min: Point::new(0.0, -text_band), max: Point::new(width, panel_mm + 2.0 * margin) };
        let mut raster = Raster::new(view, px_per_mm, [255, 255, 255, 255])?;
        let ink = OUTLINE_RGBA;
        for (k, (kind, name, phi, tile, source, mirrored, bbox)) in groups.iter().enumerate() {
            let centre = Point::new(margin / 2.0 + (k as f64 + 0.5) * (panel_mm + margin), margin + panel_mm / 2.0);
            let shift = centre - bbox.center();
            let tile = tile.translated(shift);
            raster.fill_polygon(&tile, tone_rgba(*kind, 0));
            raster.stroke_polygon(&tile, ink, 1.0 / px_per_mm);
            if let Some(source) = source {
                raster.stroke_polygon(&source.translated(shift), SOURCE_RGBA, 3.0 / px_per_mm);
            }
            let left = ((centre.x - panel_mm / 2.0) * px_per_mm).round() as i64;
            let top = (view.max.y * px_per_mm).round() as i64;
            let columns = (PANEL_PX / f64::from(Raster::text_width_px("m").max(1))) as usize;
            let what = if *kind == TileKind::Solid { "solid" } else { "hollow" };
            let mirror = if *mirrored { ", mirrored" } else { "" };
            let label = fit_text(&format!("{what}: {name}{mirror}"), columns);
            raster.text(left, top, &label, ink);
            raster.text(left, top + line as i64, &format!("φ = {phi:.3}"), ink);
            if source.is_none() {
                raster.text(left, top + 2 * line as i64, &fit_text("(source not in tiling.json)", columns), ink);
            }
        }
        raster.encode_png()
    }

    /// Writes tiling.json, tiling.svg, tiling.png and fidelity.png into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("tiling.json"), self.to_json())?;
        std::fs::write(dir.join("tiling.svg"), self.svg())?;
        let png = self.png().map_err(std::io::Error::other)?;
        std::fs::write(dir.join("tiling.png"), png)?;
        let fidelity = self.fidelity_png().map_err(std::io::Error::other)?;
        std::fs::write(dir.join(FIDELITY_PNG), fidelity)
    }
}

/// What the tiling previews draw: the view, its tiles with their tones, the tiling vertices in it.
type Visible = (BoundingBox, Vec<(TileKind, Polygon)>, Vec<u8>, Vec<Point>);

/// The file [`Tiling::write`] puts [`Tiling::fidelity_png`] in.
pub const FIDELITY_PNG: &str = "fidelity.png";

/// `text` cut to `columns` characters, with an ellipsis when cut.
fn fit_text(text: &str, columns: usize) -> String {
    if text.chars().count() <= columns {
        return text.to_owned();
    }
    let kept: String = text.chars().take(columns.saturating_sub(3)).collect();
    kept + "..."
}
