//! SVG and PNG previews of a pattern and a panel: solid tiles in two teals
//! and hollow islands in two sands (islands that met at a tiling vertex
//! differ), each tile outlined, the connectors marked at the tiling vertices.
use std::path::Path;

use dualtile_geom::raster::{Raster, RasterError};
use dualtile_geom::svg::{Style, SvgDocument};
use dualtile_geom::{BoundingBox, PeriodicPattern, Point, Polygon, Region};
use dualtile_tiling::TileKind;
use dualtile_tiling::output::{OUTLINE_RGBA, SOLID_RGBA, VERTEX_RGBA};
use dualtile_tiling::tones::{self, tone_rgba};

use crate::connectors::LOCAL_REACH_WIDTHS;
use crate::{Panel, Pattern};

/// Largest preview side in pixels.
const MAX_PREVIEW_PX: f64 = 1200.0;
/// Largest panel preview side in pixels.
const PANEL_PREVIEW_PX: f64 = 1000.0;
/// Outline width in the PNGs, px.
const OUTLINE_PX: f64 = 1.2;

pub(crate) fn hex(c: dualtile_geom::raster::Rgba) -> String {
    tones::hex(c)
}

/// Solid tiles in two tones where they touch, each kind on its own.
fn solid_tones(tiles: &[Polygon]) -> Vec<u8> {
    tones::two_colour(tiles.len(), &tones::touching_pairs(tiles, tones::contact_reach(tiles))).tones
}

impl Pattern {
    /// About two by two periods around the period's first solid tile.
    pub fn preview_view(&self) -> BoundingBox {
        let [a, b] = self.lattice;
        let centre = self.solid_tiles.first().map_or(Point::ZERO, Polygon::centroid);
        let half = (a.abs() + b.abs()).max(Point::splat(1.0));
        BoundingBox { min: centre - half, max: centre + half }
    }

    /// Every copy of the period's solid tiles whose bounding box overlaps `window`.
    pub fn solid_tiles_within(&self, window: BoundingBox) -> Vec<Polygon> {
        PeriodicPattern { lattice: self.lattice, islands: self.solid_tiles.clone() }.instances_within(window)
    }

    /// Tones of `islands` (copies of this pattern's hollows): two that met at a connector differ.
    pub fn island_tones(&self, islands: &[Polygon], window: BoundingBox) -> Vec<u8> {
        let reach = self.connectors.iter().map(|c| c.width_mm).fold(0.0, f64::max) * LOCAL_REACH_WIDTHS;
        let sites: Vec<(Point, f64)> = self
            .connectors_within(window.expanded(reach))
            .into_iter()
            .map(|c| (c.position, LOCAL_REACH_WIDTHS * c.width_mm))
            .collect();
        tones::two_colour(islands.len(), &tones::pairs_around_sites(islands, &sites)).tones
    }

    /// An SVG of `view`: solid tiles and hollow islands in their tones and outlined, connectors as dots.
    pub fn svg(&self, view: BoundingBox) -> String {
        let mut doc = SvgDocument::new(view);
        let stroke = view.diagonal() * 0.0012;
        let outline = hex(OUTLINE_RGBA);
        // The solid between the tiles (the connectors' material) in the first tone, then the tiles over it.
        doc.region(&self.solid_within(view), &Style::filled(&hex(SOLID_RGBA)));
        let solids = self.solid_tiles_within(view);
        for (tile, tone) in solids.iter().zip(solid_tones(&solids)) {
            doc.polygon(tile, &Style::filled(&hex(tone_rgba(TileKind::Solid, tone))).with_stroke(&outline, stroke));
        }
        let islands = self.hollows_within(view);
        for (island, tone) in islands.iter().zip(self.island_tones(&islands, view)) {
            doc.polygon(island, &Style::filled(&hex(tone_rgba(TileKind::Hollow, tone))).with_stroke(&outline, stroke));
        }
        let radius = view.diagonal() * 0.002;
        for c in self.connectors_within(view) {
            doc.circle(c.position, radius.max(c.width_mm / 4.0), &Style::filled(&hex(VERTEX_RGBA)));
        }
        doc.finish()
    }

    /// The same picture as [`Pattern::svg`], as PNG bytes.
    pub fn png(&self, view: BoundingBox) -> Result<Vec<u8>, RasterError> {
        let px_per_mm = (MAX_PREVIEW_PX / view.size().max_element().max(1.0)).min(8.0);
        let mut raster = Raster::new(view, px_per_mm, [255, 255, 255, 255])?;
        let solid = self.solid_within(view);
        raster.fill_region(&solid, SOLID_RGBA);
        let solids = self.solid_tiles_within(view);
        let islands = self.hollows_within(view);
        draw_tiles(&mut raster, &solid, &solids, &islands, &self.island_tones(&islands, view));
        for c in self.connectors_within(view) {
            raster.dot(c.position, (2.0 / px_per_mm).max(c.width_mm / 4.0), VERTEX_RGBA);
        }
        raster.encode_png()
    }

    /// Writes pattern.svg and pattern.png of [`Pattern::preview_view`] into `dir`.
    pub fn write_previews(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        let view = self.preview_view();
        std::fs::write(dir.join("pattern.svg"), self.svg(view))?;
        std::fs::write(dir.join("pattern.png"), self.png(view).map_err(std::io::Error::other)?)
    }
}

/// Solid tiles in their tones on `solid` (drawn only where the material is), then the holes in theirs, every
/// tile outlined: a hole is a hollow tile, so each reads as the shape it is.
fn draw_tiles(raster: &mut Raster, solid: &Region, solids: &[Polygon], holes: &[Polygon], hole_tones: &[u8]) {
    let width = OUTLINE_PX / raster.px_per_mm();
    if let Some(mask) = raster.mask(solid) {
        for (tile, tone) in solids.iter().zip(solid_tones(solids)) {
            raster.fill_polygon_within(tile, tone_rgba(TileKind::Solid, tone), &mask);
        }
        for tile in solids {
            raster.stroke_polygon_within(tile, OUTLINE_RGBA, width, &mask);
        }
    }
    for (hole, &tone) in holes.iter().zip(hole_tones) {
        raster.fill_polygon(hole, tone_rgba(TileKind::Hollow, tone));
        raster.stroke_polygon(hole, OUTLINE_RGBA, width);
    }
}

impl Panel {
    fn view(&self) -> BoundingBox {
        let b = self.outline.bbox();
        b.expanded(0.02 * b.size().max_element())
    }

    /// Tones of the holes: two holes that met at a connector differ.
    fn hole_tones(&self) -> Vec<u8> {
        tones::two_colour(self.holes.len(), &tones::pairs_around_bare_sites(&self.holes, &self.connectors)).tones
    }

    /// The solid tiles cut to the outline (the SVG has no masks).
    fn solid_tiles_in_outline(&self) -> Vec<Polygon> {
        let outline = Region::from_polygon(&self.outline);
        let inside = |p: &Polygon| p.points().iter().all(|&q| self.outline.contains(q));
        self.solid_tiles
            .iter()
            .flat_map(|t| {
                if inside(t) {
                    vec![t.clone()]
                } else {
                    Region::from_polygon(t).intersection(&outline).rings().cloned().collect()
                }
            })
            .collect()
    }

    /// Top view: the material in teal with its solid tiles outlined in two tones, the holes (hollow tiles
    /// cut through) in two sands, outlined.
    pub fn svg(&self) -> String {
        let view = self.view();
        let mut doc = SvgDocument::new(view);
        let stroke = view.diagonal() * 0.0012;
        let outline = hex(OUTLINE_RGBA);
        doc.region(&self.solid, &Style::filled(&hex(SOLID_RGBA)).with_stroke(&outline, stroke));
        let solids = self.solid_tiles_in_outline();
        for (tile, tone) in solids.iter().zip(solid_tones(&solids)) {
            doc.polygon(tile, &Style::filled(&hex(tone_rgba(TileKind::Solid, tone))).with_stroke(&outline, stroke));
        }
        for (hole, tone) in self.holes.iter().zip(self.hole_tones()) {
            doc.polygon(hole, &Style::filled(&hex(tone_rgba(TileKind::Hollow, tone))).with_stroke(&outline, stroke));
        }
        doc.finish()
    }

    /// The same picture as [`Panel::svg`], as PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>, RasterError> {
        let view = self.view();
        let px_per_mm = (PANEL_PREVIEW_PX / view.size().max_element()).min(10.0);
        let mut raster = Raster::new(view, px_per_mm, [255, 255, 255, 255])?;
        raster.fill_region(&self.solid, SOLID_RGBA);
        draw_tiles(&mut raster, &self.solid, &self.solid_tiles, &self.holes, &self.hole_tones());
        raster.stroke_polygon(&self.outline, OUTLINE_RGBA, OUTLINE_PX / px_per_mm);
        raster.encode_png()
    }
}
