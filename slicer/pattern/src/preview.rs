//! SVG and PNG previews of a pattern: the solid in the tiling's teal, the
//! islands cut out, the connectors marked.
use std::path::Path;

use dualtile_geom::raster::{Raster, RasterError, Rgba};
use dualtile_geom::svg::{Style, SvgDocument};
use dualtile_geom::{BoundingBox, Point};
use dualtile_tiling::output::{HOLLOW_RGBA, SOLID_RGBA, VERTEX_RGBA};

use crate::Pattern;

/// Largest preview side in pixels.
const MAX_PREVIEW_PX: f64 = 1200.0;

pub(crate) fn hex(c: Rgba) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

impl Pattern {
    /// About two by two periods around the period's first solid tile.
    pub fn preview_view(&self) -> BoundingBox {
        let [a, b] = self.lattice;
        let centre = self.solid_tiles.first().map_or(Point::ZERO, dualtile_geom::Polygon::centroid);
        let half = (a.abs() + b.abs()).max(Point::splat(1.0));
        BoundingBox { min: centre - half, max: centre + half }
    }

    /// An SVG of `view`: solid filled, hollow islands left as the background, connectors as dots.
    pub fn svg(&self, view: BoundingBox) -> String {
        let mut doc = SvgDocument::new(view);
        doc.region(&self.solid_within(view), &Style::filled(&hex(SOLID_RGBA)));
        for island in self.hollows_within(view) {
            doc.polygon(&island, &Style::filled(&hex(HOLLOW_RGBA)));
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
        raster.fill_region(&self.solid_within(view), SOLID_RGBA);
        for island in self.hollows_within(view) {
            raster.fill_polygon(&island, HOLLOW_RGBA);
        }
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
