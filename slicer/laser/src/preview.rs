//! preview.png: the sheet as it comes off the cutter, each piece's tiles in
//! their kind's two tones (tiles of one kind that touch differ) so that every
//! tile of the two interlocking pieces reads as its shape, the cuts outlined.
use dualtile_geom::raster::{Raster, RasterError};
use dualtile_geom::{BoundingBox, DAffine2, PeriodicPattern, Point, Polygon};
use dualtile_tiling::output::OUTLINE_RGBA;
use dualtile_tiling::tones::{tone_rgba, tones_of};
use dualtile_tiling::{TileKind, Tiling};

use crate::{HOLLOW_RGBA, LaserJob, SOLID_RGBA};

/// Outline width, px.
const OUTLINE_PX: f64 = 1.0;

/// The tiles of `tiling` that overlap the sheet, in sheet coordinates. `placement` is [`LaserJob::placement`]:
/// it already holds the scale (tiling.json's mm to the sheet's).
pub(crate) fn sheet_tiles(tiling: &Tiling, placement: DAffine2, sheet: [f64; 2]) -> Vec<(TileKind, Polygon)> {
    let lattice = tiling.lattice();
    let sheet_box = BoundingBox { min: Point::ZERO, max: Point::new(sheet[0], sheet[1]) };
    let back = placement.inverse();
    let corners = [Point::ZERO, Point::new(sheet[0], 0.0), Point::new(sheet[0], sheet[1]), Point::new(0.0, sheet[1])];
    // Grown by a tile's size: a turned tile's box can reach the sheet while the tile's own box misses the
    // turned sheet's; the exact test is on the placed box below.
    let reach = tiling.period_polygons().iter().map(|(_, p)| p.bbox().diagonal()).fold(0.0, f64::max);
    let window = BoundingBox::from_points(&corners.map(|c| back.transform_point2(c))).expanded(reach);
    let mut out = Vec::new();
    for kind in [TileKind::Solid, TileKind::Hollow] {
        let islands = tiling.period_polygons().into_iter().filter(|(k, _)| *k == kind).map(|(_, p)| p).collect();
        for tile in (PeriodicPattern { lattice, islands }).instances_within(window) {
            let placed = tile.transformed(placement);
            if placed.bbox().overlaps(&sheet_box) {
                out.push((kind, placed));
            }
        }
    }
    out
}

/// The two pieces on white (the kerf channels stay white), each tile of a piece in its tone.
pub(crate) fn png(job: &LaserJob) -> Result<Vec<u8>, RasterError> {
    let view = job.extent().expanded(2.0);
    let px_per_mm = 4.0_f64.min(1600.0 / view.size().max_element());
    let mut raster = Raster::new(view, px_per_mm, [255, 255, 255, 255])?;
    raster.fill_region(&job.solid_piece, SOLID_RGBA);
    raster.fill_region(&job.hollow_piece, HOLLOW_RGBA);
    let tones = tones_of(&job.tiles);
    let width = OUTLINE_PX / px_per_mm;
    for (kind, piece) in [(TileKind::Solid, &job.solid_piece), (TileKind::Hollow, &job.hollow_piece)] {
        let Some(mask) = raster.mask(piece) else { continue };
        for ((k, tile), &tone) in job.tiles.iter().zip(&tones) {
            if *k == kind {
                raster.fill_polygon_within(tile, tone_rgba(kind, tone), &mask);
            }
        }
        for (k, tile) in &job.tiles {
            if *k == kind {
                raster.stroke_polygon_within(tile, OUTLINE_RGBA, width, &mask);
            }
        }
    }
    raster.stroke_region(&job.solid_piece, OUTLINE_RGBA, width);
    raster.stroke_region(&job.hollow_piece, OUTLINE_RGBA, width);
    raster.encode_png()
}
