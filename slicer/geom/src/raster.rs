//! PNG previews: regions and rings rasterised with tiny-skia, in mm, y up.
use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

use crate::{BoundingBox, Point, Polygon, Region};

/// Why a raster could not be made or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RasterError {
    #[error("raster of {width}×{height} px is empty or larger than {MAX_SIDE_PX} px a side")]
    BadSize { width: u32, height: u32 },
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}

/// Largest raster side, so a bad scale cannot ask for gigabytes.
pub const MAX_SIDE_PX: u32 = 8192;

/// An RGBA colour, not premultiplied.
pub type Rgba = [u8; 4];

/// A picture of `view` (mm, y up) at a fixed number of pixels per mm.
#[derive(Debug, Clone)]
pub struct Raster {
    pixmap: Pixmap,
    view: BoundingBox,
    px_per_mm: f64,
}

impl Raster {
    pub fn new(view: BoundingBox, px_per_mm: f64, background: Rgba) -> Result<Self, RasterError> {
        let size = view.size() * px_per_mm;
        let (width, height) = (size.x.ceil().max(0.0) as u32, size.y.ceil().max(0.0) as u32);
        if width == 0 || height == 0 || width > MAX_SIDE_PX || height > MAX_SIDE_PX || !px_per_mm.is_finite() {
            return Err(RasterError::BadSize { width, height });
        }
        let mut pixmap = Pixmap::new(width, height).ok_or(RasterError::BadSize { width, height })?;
        pixmap.fill(colour(background));
        Ok(Self { pixmap, view, px_per_mm })
    }

    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    fn to_px(&self, p: Point) -> (f32, f32) {
        (((p.x - self.view.min.x) * self.px_per_mm) as f32, ((self.view.max.y - p.y) * self.px_per_mm) as f32)
    }

    fn ring_path<'a>(&self, rings: impl Iterator<Item = &'a Polygon>) -> Option<tiny_skia::Path> {
        let mut builder = PathBuilder::new();
        for ring in rings {
            for (i, p) in ring.points().iter().enumerate() {
                let (x, y) = self.to_px(*p);
                if i == 0 { builder.move_to(x, y) } else { builder.line_to(x, y) }
            }
            builder.close();
        }
        builder.finish()
    }

    /// A filled region; holes stay open (even-odd over all its rings).
    pub fn fill_region(&mut self, region: &Region, fill: Rgba) -> &mut Self {
        if let Some(path) = self.ring_path(region.rings()) {
            self.pixmap.fill_path(&path, &paint(fill), FillRule::EvenOdd, Transform::identity(), None);
        }
        self
    }

    pub fn fill_polygon(&mut self, polygon: &Polygon, fill: Rgba) -> &mut Self {
        if let Some(path) = self.ring_path(std::iter::once(polygon)) {
            self.pixmap.fill_path(&path, &paint(fill), FillRule::EvenOdd, Transform::identity(), None);
        }
        self
    }

    pub fn stroke_polygon(&mut self, polygon: &Polygon, colour: Rgba, width_mm: f64) -> &mut Self {
        if let Some(path) = self.ring_path(std::iter::once(polygon)) {
            let stroke = Stroke { width: (width_mm * self.px_per_mm).max(0.5) as f32, ..Stroke::default() };
            self.pixmap.stroke_path(&path, &paint(colour), &stroke, Transform::identity(), None);
        }
        self
    }

    pub fn dot(&mut self, centre: Point, radius_mm: f64, fill: Rgba) -> &mut Self {
        let (x, y) = self.to_px(centre);
        if let Some(path) = PathBuilder::from_circle(x, y, (radius_mm * self.px_per_mm).max(1.0) as f32) {
            self.pixmap.fill_path(&path, &paint(fill), FillRule::Winding, Transform::identity(), None);
        }
        self
    }

    /// The colour at pixel (x, y) from the top-left, not premultiplied.
    pub fn pixel(&self, x: u32, y: u32) -> Option<Rgba> {
        self.pixmap.pixel(x, y).map(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue(), c.alpha()]
        })
    }

    pub fn encode_png(&self) -> Result<Vec<u8>, RasterError> {
        self.pixmap.encode_png().map_err(|e| RasterError::Encode(e.to_string()))
    }
}

fn colour(c: Rgba) -> tiny_skia::Color {
    tiny_skia::Color::from_rgba8(c[0], c[1], c[2], c[3])
}

fn paint(c: Rgba) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color(colour(c));
    paint.anti_alias = true;
    paint
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_land_where_the_geometry_is_with_y_up() {
        let view = BoundingBox { min: Point::new(0.0, 0.0), max: Point::new(10.0, 10.0) };
        let mut r = Raster::new(view, 4.0, [255, 255, 255, 255]).unwrap();
        // A square in the lower-left quarter (y up) shows in the bottom-left of the image.
        let sq =
            Polygon::new(vec![Point::new(0.0, 0.0), Point::new(5.0, 0.0), Point::new(5.0, 5.0), Point::new(0.0, 5.0)])
                .unwrap();
        r.fill_polygon(&sq, [0, 0, 0, 255]);
        assert_eq!((r.width(), r.height()), (40, 40));
        assert_eq!(r.pixel(5, 35), Some([0, 0, 0, 255]));
        assert_eq!(r.pixel(35, 5), Some([255, 255, 255, 255]));
        let png = r.encode_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn refuses_absurd_sizes() {
        let view = BoundingBox { min: Point::ZERO, max: Point::new(1e6, 1.0) };
        assert!(matches!(Raster::new(view, 10.0, [0; 4]), Err(RasterError::BadSize { .. })));
    }
}
