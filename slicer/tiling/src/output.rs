//! The tiling artifact and its files: tiling.json, tiling.svg, tiling.png.
use std::path::Path;

use dualtile_geom::raster::{Raster, RasterError, Rgba};
use dualtile_geom::svg::{Style, SvgDocument};
use dualtile_geom::{BoundingBox, Point, Polygon};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::rules::{Rule, TileKind};
use crate::search::Candidate;

/// Solid tiles in the previews: a dark teal.
pub const SOLID_RGBA: Rgba = [0x1f, 0x4e, 0x5f, 0xff];
/// Hollow tiles in the previews: a light sand, far from the teal in lightness.
pub const HOLLOW_RGBA: Rgba = [0xf2, 0xd8, 0xa7, 0xff];
/// Tiling vertices in the previews.
pub const VERTEX_RGBA: Rgba = [0xd6, 0x27, 0x28, 0xff];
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
}

fn xy(p: Point) -> [f64; 2] {
    [p.x, p.y]
}

impl Tiling {
    pub fn from_candidate(c: &Candidate, primary: &str, secondary: &str, lambda: f64) -> Self {
        let layout = &c.scheme.layout;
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

    fn visible(&self) -> (BoundingBox, Vec<(TileKind, Polygon)>, Vec<Point>) {
        let view = self.preview_view();
        let tiles: Vec<_> = self.patch(-3..=5).into_iter().filter(|(_, p)| p.bbox().overlaps(&view)).collect();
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
        (view, tiles, vertices)
    }

    pub fn svg(&self) -> String {
        let (view, tiles, vertices) = self.visible();
        let mut doc = SvgDocument::new(view);
        let hex = |c: Rgba| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
        let stroke = view.diagonal() * 0.0008;
        for (kind, poly) in &tiles {
            let fill = if *kind == TileKind::Solid { SOLID_RGBA } else { HOLLOW_RGBA };
            doc.polygon(poly, &Style::filled(&hex(fill)).with_stroke("#333333", stroke));
        }
        for v in vertices {
            doc.circle(v, view.diagonal() * 0.003, &Style::filled(&hex(VERTEX_RGBA)));
        }
        doc.finish()
    }

    pub fn png(&self) -> Result<Vec<u8>, RasterError> {
        let (view, tiles, vertices) = self.visible();
        // Keep big tilings within a sensible image size.
        let px_per_mm = PNG_PX_PER_MM.min(1600.0 / view.size().max_element().max(1.0));
        let mut raster = Raster::new(view, px_per_mm, [255, 255, 255, 255])?;
        for (kind, poly) in &tiles {
            raster.fill_polygon(poly, if *kind == TileKind::Solid { SOLID_RGBA } else { HOLLOW_RGBA });
            raster.stroke_polygon(poly, [0x33, 0x33, 0x33, 0xff], 0.6 / px_per_mm);
        }
        for v in vertices {
            raster.dot(v, 3.0 / px_per_mm, VERTEX_RGBA);
        }
        raster.encode_png()
    }

    /// Writes tiling.json, tiling.svg and tiling.png into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("tiling.json"), self.to_json())?;
        std::fs::write(dir.join("tiling.svg"), self.svg())?;
        let png = self.png().map_err(std::io::Error::other)?;
        std::fs::write(dir.join("tiling.png"), png)
    }
}
