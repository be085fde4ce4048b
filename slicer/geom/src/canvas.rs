//! PNG previews: regions filled and paths stroked onto a pixel canvas that
//! maps a millimetre window onto the image, y up as on the bed.
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

use crate::{BoundingBox, Point, Region};

/// An RGBA colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgba(pub u8, pub u8, pub u8, pub u8);

/// Why a canvas could not be made or encoded.
#[derive(Debug, thiserror::Error)]
pub enum RasterError {
    #[error("a canvas of {0}×{1} pixels is empty or too large")]
    Size(u32, u32),
    #[error("the window to draw is empty")]
    EmptyWindow,
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}

/// A pixel canvas showing a window of the plane.
#[derive(Debug)]
pub struct Canvas {
    pixmap: Pixmap,
    transform: Transform,
    mm_per_pixel: f64,
}

impl Canvas {
    /// `width × height` pixels showing `window` (kept in proportion, centred).
    pub fn new(width: u32, height: u32, window: BoundingBox, background: Rgba) -> Result<Self, RasterError> {
        if width == 0 || height == 0 || u64::from(width) * u64::from(height) > 64 << 20 {
            return Err(RasterError::Size(width, height));
        }
        if window.is_empty() || window.size().min_element() < 0.0 {
            return Err(RasterError::EmptyWindow);
        }
        let mut pixmap = Pixmap::new(width, height).ok_or(RasterError::Size(width, height))?;
        pixmap.fill(color(background));
        let size = window.size().max(Point::splat(1e-6));
        let scale = (f64::from(width) / size.x).min(f64::from(height) / size.y);
        let center = window.center();
        let (cx, cy) = (f64::from(width) / 2.0, f64::from(height) / 2.0);
        // x' = s (x - c.x) + w/2; y' = -s (y - c.y) + h/2: image rows grow downwards.
        let transform = Transform::from_row(
            scale as f32,
            0.0,
            0.0,
            -scale as f32,
            (cx - scale * center.x) as f32,
            (cy + scale * center.y) as f32,
        );
        Ok(Self { pixmap, transform, mm_per_pixel: 1.0 / scale })
    }

    pub fn mm_per_pixel(&self) -> f64 {
        self.mm_per_pixel
    }

    pub fn fill_region(&mut self, region: &Region, colour: Rgba) {
        let mut builder = PathBuilder::new();
        for ring in region.rings() {
            let points = ring.points();
            let Some(first) = points.first() else { continue };
            builder.move_to(first.x as f32, first.y as f32);
            for p in &points[1..] {
                builder.line_to(p.x as f32, p.y as f32);
            }
            builder.close();
        }
        if let Some(path) = builder.finish() {
            self.pixmap.fill_path(&path, &paint(colour), FillRule::Winding, self.transform, None);
        }
    }

    /// A polyline drawn `width_mm` wide (at least one pixel).
    pub fn stroke(&mut self, points: &[Point], width_mm: f64, colour: Rgba) {
        let Some(first) = points.first() else { return };
        let mut builder = PathBuilder::new();
        builder.move_to(first.x as f32, first.y as f32);
        for p in &points[1..] {
            builder.line_to(p.x as f32, p.y as f32);
        }
        if let Some(path) = builder.finish() {
            let stroke = Stroke { width: width_mm.max(self.mm_per_pixel) as f32, ..Stroke::default() };
            self.pixmap.stroke_path(&path, &paint(colour), &stroke, self.transform, None);
        }
    }

    /// The pixel at (column, row), for tests.
    pub fn pixel(&self, x: u32, y: u32) -> Option<Rgba> {
        self.pixmap.pixel(x, y).map(|c| {
            let c = c.demultiply();
            Rgba(c.red(), c.green(), c.blue(), c.alpha())
        })
    }

    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    pub fn to_png(&self) -> Result<Vec<u8>, RasterError> {
        self.pixmap.encode_png().map_err(|e| RasterError::Encode(e.to_string()))
    }
}

fn color(c: Rgba) -> Color {
    Color::from_rgba8(c.0, c.1, c.2, c.3)
}

fn paint(c: Rgba) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color(color(c));
    paint.anti_alias = true;
    paint
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Polygon;

    #[test]
    fn a_filled_square_covers_its_pixels_only() {
        let square = Region::from_polygon(
            &Polygon::new(vec![
                Point::new(0.0, 0.0),
                Point::new(5.0, 0.0),
                Point::new(5.0, 10.0),
                Point::new(0.0, 10.0),
            ])
            .unwrap(),
        );
        let window = BoundingBox::from_points(&[Point::new(0.0, 0.0), Point::new(10.0, 10.0)]);
        let mut canvas = Canvas::new(100, 100, window, Rgba(255, 255, 255, 255)).unwrap();
        canvas.fill_region(&square, Rgba(255, 0, 0, 255));
        assert_eq!(canvas.pixel(25, 50), Some(Rgba(255, 0, 0, 255)));
        assert_eq!(canvas.pixel(75, 50), Some(Rgba(255, 255, 255, 255)));
        let png = canvas.to_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn bad_sizes_are_errors() {
        let window = BoundingBox::from_points(&[Point::new(0.0, 0.0), Point::new(1.0, 1.0)]);
        assert!(Canvas::new(0, 10, window, Rgba(0, 0, 0, 0)).is_err());
        assert!(Canvas::new(10, 10, BoundingBox::EMPTY, Rgba(0, 0, 0, 0)).is_err());
    }
}
