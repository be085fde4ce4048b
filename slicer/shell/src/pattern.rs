//! The holes to cut: a tiling's hollow tiles as a [`PeriodicPattern`] in the parameter plane.
//!
//! Until the connector stage (`dualtile-pattern`) hands over its fabricable pattern, [`hollow_islands`] is an
//! honest stand-in: each hollow tile shrunk by half a connector width, so that every pair of neighbouring hollow
//! tiles is kept apart by a bridge of solid at least one connector wide and each hollow tile is an island.
use dualtile_geom::simplify::simplify_polyline;
use dualtile_geom::{DAffine2, Join, PeriodicPattern, Point, Polygon, Region};
use dualtile_tiling::{TileKind, Tiling};

use crate::ShellError;

/// Hole outlines are simplified to within this (mm): far below a printer's resolution.
pub const SIMPLIFY_MM: f64 = 0.005;

/// The tiling moved by `transform` (a similarity), its hollow tiles shrunk by `connector_width_mm / 2`.
pub fn hollow_islands(
    tiling: &Tiling,
    transform: DAffine2,
    connector_width_mm: f64,
) -> Result<PeriodicPattern, ShellError> {
    let lattice = tiling.lattice().map(|v| transform.transform_vector2(v));
    let mut islands = Vec::new();
    for (kind, polygon) in tiling.period_polygons() {
        if kind != TileKind::Hollow {
            continue;
        }
        let placed = Region::from_polygon(&polygon.transformed(transform));
        let shrunk = placed.offset(-connector_width_mm / 2.0, Join::Round { max_error_mm: 0.01 });
        // A narrow limb can pinch off when shrunk; one tile stays one hole, its largest piece, so the hole count
        // is the tile count. Points closer than a few µm only make slivers in the re-triangulation.
        let largest = shrunk.parts.into_iter().map(|part| part.outer).max_by(|a, b| a.area().total_cmp(&b.area()));
        if let Some(ring) = largest {
            let mut closed = ring.points().to_vec();
            closed.push(closed[0]);
            let mut simple = simplify_polyline(&closed, SIMPLIFY_MM);
            simple.pop();
            islands.push(Polygon::new(simple).unwrap_or(ring));
        }
    }
    if islands.is_empty() {
        return Err(ShellError::Pattern(format!(
            "no hollow tile is left after shrinking by half a {connector_width_mm} mm connector: the tiles are too small"
        )));
    }
    Ok(PeriodicPattern { lattice, islands })
}

/// A pattern moved by a similarity.
pub fn transform_pattern(pattern: &PeriodicPattern, transform: DAffine2) -> PeriodicPattern {
    PeriodicPattern {
        lattice: pattern.lattice.map(|v| transform.transform_vector2(v)),
        islands: pattern.islands.iter().map(|p: &Polygon| p.transformed(transform)).collect(),
    }
}

/// The tiling vertices of one period (where the connectors are), moved by `transform`.
pub fn connector_sites(tiling: &Tiling, transform: DAffine2) -> Vec<Point> {
    tiling.tiling_vertices.iter().map(|&[x, y]| transform.transform_point2(Point::new(x, y))).collect()
}

/// Number of hollow tiles in one period.
pub fn hollows_per_period(tiling: &Tiling) -> usize {
    tiling.tiles.iter().filter(|t| t.kind == TileKind::Hollow).count()
}
