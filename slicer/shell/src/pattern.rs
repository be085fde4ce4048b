//! The holes to cut: the connector stage's fabricable pattern (`dualtile_pattern::fabricate`), laid in the
//! parameter plane.
//!
//! The pattern is fabricated at the placement's scale, so its connector widths are millimetres of the plane, and
//! only then turned (and moved) by the rest of the placement: a similarity applied after fabrication would scale
//! the connectors with the tiles. Where the map shrinks the plane (a sphere's conformal map away from the equator)
//! the cut widens the bridges again, see [`crate::CutOptions::bridge_mm`].
use dualtile_geom::simplify::simplify_polyline;
use dualtile_geom::{DAffine2, PeriodicPattern, Point, Polygon};
use dualtile_pattern::{Pattern, PatternOptions, fabricate};
use dualtile_tiling::{TileKind, Tiling};

use crate::ShellError;
use crate::placement::Placement;

/// Hole outlines are simplified to within this (mm): far below a printer's resolution, and far below the
/// connector stage's own gap tolerance, so bridges stay as wide as fabricated.
pub const SIMPLIFY_MM: f64 = 0.005;

/// The fabricable pattern for `placement`: `fabricate` at the placement's scale with one connector width per
/// tiling vertex (`widths_mm[i]` for `Tiling::tiling_vertices[i]`), then turned by the placement's rotation.
/// The returned pattern's `connectors` are in the plane, in the order of `Tiling::tiling_vertices`.
pub fn placed_pattern(tiling: &Tiling, placement: &Placement, widths_mm: &[f64]) -> Result<Pattern, ShellError> {
    let fabricated = fabricated_at(tiling, placement.scale, widths_mm)?;
    let rest = placement.rest_transform();
    let hollows = transform_pattern(&fabricated.hollows, rest);
    Ok(Pattern {
        lattice: hollows.lattice,
        hollows,
        connectors: fabricated
            .connectors
            .iter()
            .map(|c| dualtile_pattern::Connector { position: rest.transform_point2(c.position), ..*c })
            .collect(),
        solid_tiles: fabricated.solid_tiles.iter().map(|p| p.transformed(rest)).collect(),
    })
}

/// `fabricate` at `scale` with one width per tiling vertex, hole outlines simplified, not turned.
pub fn fabricated_at(tiling: &Tiling, scale: f64, widths_mm: &[f64]) -> Result<Pattern, ShellError> {
    let mut options = PatternOptions::default().with_widths(widths_mm.to_vec());
    options.scale = scale;
    let fabricated = fabricate(tiling, &options).map_err(|e| ShellError::Pattern(e.to_string()))?;
    Ok(Pattern { hollows: simplified(&fabricated.hollows), ..fabricated })
}

/// Islands with the offsets' round-join points thinned to [`SIMPLIFY_MM`]: points a few µm apart only make
/// slivers in the re-triangulation.
fn simplified(pattern: &PeriodicPattern) -> PeriodicPattern {
    let islands = pattern
        .islands
        .iter()
        .map(|ring| {
            let mut closed = ring.points().to_vec();
            closed.push(closed[0]);
            let mut simple = simplify_polyline(&closed, SIMPLIFY_MM);
            simple.pop();
            Polygon::new(simple).ok().filter(Polygon::is_simple).unwrap_or_else(|| ring.clone())
        })
        .collect();
    PeriodicPattern { lattice: pattern.lattice, islands }
}

/// A pattern moved by a similarity.
pub fn transform_pattern(pattern: &PeriodicPattern, transform: DAffine2) -> PeriodicPattern {
    PeriodicPattern {
        lattice: pattern.lattice.map(|v| transform.transform_vector2(v)),
        islands: pattern.islands.iter().map(|p: &Polygon| p.transformed(transform)).collect(),
    }
}

/// The connector sites of a placed pattern, as plane points in the order of its `connectors`.
pub fn connector_sites(pattern: &Pattern) -> Vec<Point> {
    pattern.connectors.iter().map(|c| c.position).collect()
}

/// Number of hollow tiles in one period.
pub fn hollows_per_period(tiling: &Tiling) -> usize {
    tiling.tiles.iter().filter(|t| t.kind == TileKind::Hollow).count()
}
