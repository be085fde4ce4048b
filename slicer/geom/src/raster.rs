//! PNG previews: regions, rings and polylines rasterised with tiny-skia onto
//! a pixel image that shows a window of the plane in mm, y up as on the bed.
//!
//! This is the one rasteriser of the workspace; every stage's preview goes
//! through it, so colours, the y flip and the size limits agree everywhere.
use noto_sans_mono_bitmap::{FontWeight, RasterHeight, get_raster, get_raster_width};
use tiny_skia::{FillRule, Mask, Paint, PathBuilder, Pixmap, Stroke, Transform};

use crate::{BoundingBox, Point, Polygon, Region};

/// Why a raster could not be made or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RasterError {
    #[error("raster of {width}×{height} px is empty or larger than {MAX_SIDE_PX} px a side")]
    BadSize { width: u32, height: u32 },
    #[error("the window to draw is empty")]
    EmptyWindow,
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}

/// Largest raster side, so a bad scale cannot ask for gigabytes.
pub const MAX_SIDE_PX: u32 = 8192;

/// An RGBA colour, not premultiplied.
pub type Rgba = [u8; 4];

/// Narrowest stroke of a ring, in pixels: outlines are hairlines.
const MIN_RING_STROKE_PX: f64 = 0.5;
/// Narrowest stroke of an open polyline, in pixels: tool paths in a small
/// thumbnail must stay visible, so they never drop below one pixel.
const MIN_POLYLINE_STROKE_PX: f64 = 1.0;

/// Labels are Noto Sans Mono pre-rasterised at this line height: no font
/// file, no system fonts, the same pixels on every machine.
const TEXT_HEIGHT: RasterHeight = RasterHeight::Size24;
/// Line height of [`Raster::text`], px.
pub const TEXT_LINE_PX: u32 = 24;

/// A picture of part of the plane (mm, y up) at a fixed number of pixels per mm.
#[derive(Debug, Clone)]
pub struct Raster {
    pixmap: Pixmap,
    /// The point of the plane at the top-left corner of the image.
    origin: Point,
    px_per_mm: f64,
}

impl Raster {
    /// Exactly `view`, at `px_per_mm`: the image size follows from the view.
    pub fn new(view: BoundingBox, px_per_mm: f64, background: Rgba) -> Result<Self, RasterError> {
        let size = view.size() * px_per_mm;
        let (width, height) = (size.x.ceil().max(0.0) as u32, size.y.ceil().max(0.0) as u32);
        if !px_per_mm.is_finite() {
            return Err(RasterError::BadSize { width, height });
        }
        Self::blank(width, height, Point::new(view.min.x, view.max.y), px_per_mm, background)
    }

    /// `width × height` pixels showing all of `window`, kept in proportion and centred.
    pub fn fit(width: u32, height: u32, window: BoundingBox, background: Rgba) -> Result<Self, RasterError> {
        if window.is_empty() || window.size().min_element() < 0.0 {
            return Err(RasterError::EmptyWindow);
        }
        let (w, h) = (f64::from(width), f64::from(height));
        let size = window.size().max(Point::splat(1e-6));
        let px_per_mm = (w / size.x).min(h / size.y);
        let half = Point::new(w, h) / (2.0 * px_per_mm);
        let origin = window.center() + Point::new(-half.x, half.y);
        Self::blank(width, height, origin, px_per_mm, background)
    }

    fn blank(width: u32, height: u32, origin: Point, px_per_mm: f64, background: Rgba) -> Result<Self, RasterError> {
        if width == 0 || height == 0 || width > MAX_SIDE_PX || height > MAX_SIDE_PX {
            return Err(RasterError::BadSize { width, height });
        }
        let mut pixmap = Pixmap::new(width, height).ok_or(RasterError::BadSize { width, height })?;
        pixmap.fill(colour(background));
        Ok(Self { pixmap, origin, px_per_mm })
    }

    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    pub fn px_per_mm(&self) -> f64 {
        self.px_per_mm
    }

    fn to_px(&self, p: Point) -> (f32, f32) {
        (((p.x - self.origin.x) * self.px_per_mm) as f32, ((self.origin.y - p.y) * self.px_per_mm) as f32)
    }

    /// One subpath per point list, closed when `close` is set.
    fn path<'a>(&self, lines: impl Iterator<Item = &'a [Point]>, close: bool) -> Option<tiny_skia::Path> {
        let mut builder = PathBuilder::new();
        for line in lines {
            for (i, p) in line.iter().enumerate() {
                let (x, y) = self.to_px(*p);
                if i == 0 { builder.move_to(x, y) } else { builder.line_to(x, y) }
            }
            if close && !line.is_empty() {
                builder.close();
            }
        }
        builder.finish()
    }

    fn fill(&mut self, path: Option<tiny_skia::Path>, fill: Rgba) -> &mut Self {
        self.fill_masked(path, fill, None)
    }

    fn fill_masked(&mut self, path: Option<tiny_skia::Path>, fill: Rgba, mask: Option<&Mask>) -> &mut Self {
        if let Some(path) = path {
            self.pixmap.fill_path(&path, &paint(fill), FillRule::EvenOdd, Transform::identity(), mask);
        }
        self
    }

    fn stroke(&mut self, path: Option<tiny_skia::Path>, colour: Rgba, width_px: f64) -> &mut Self {
        self.stroke_masked(path, colour, width_px, None)
    }

    fn stroke_masked(
        &mut self,
        path: Option<tiny_skia::Path>,
        colour: Rgba,
        width_px: f64,
        mask: Option<&Mask>,
    ) -> &mut Self {
        if let Some(path) = path {
            let stroke = Stroke { width: width_px as f32, ..Stroke::default() };
            self.pixmap.stroke_path(&path, &paint(colour), &stroke, Transform::identity(), mask);
        }
        self
    }

    /// Where `region` covers the image, anti-aliased: what [`Raster::fill_polygon_within`] and
    /// [`Raster::stroke_polygon_within`] draw through.
    pub fn mask(&self, region: &Region) -> Option<RasterMask> {
        let mut mask = Mask::new(self.width(), self.height())?;
        if let Some(path) = self.path(region.rings().map(Polygon::points), true) {
            mask.fill_path(&path, FillRule::EvenOdd, true, Transform::identity());
        }
        Some(RasterMask(mask))
    }

    /// [`Raster::fill_polygon`], drawn only inside `mask`: a tile's fill on the piece that was made of it.
    pub fn fill_polygon_within(&mut self, polygon: &Polygon, fill: Rgba, mask: &RasterMask) -> &mut Self {
        let path = self.path(std::iter::once(polygon.points()), true);
        self.fill_masked(path, fill, Some(&mask.0))
    }

    /// [`Raster::stroke_polygon`], drawn only inside `mask`.
    pub fn stroke_polygon_within(
        &mut self,
        polygon: &Polygon,
        colour: Rgba,
        width_mm: f64,
        mask: &RasterMask,
    ) -> &mut Self {
        let path = self.path(std::iter::once(polygon.points()), true);
        self.stroke_masked(path, colour, (width_mm * self.px_per_mm).max(MIN_RING_STROKE_PX), Some(&mask.0))
    }

    /// The outlines of every ring of `region`.
    pub fn stroke_region(&mut self, region: &Region, colour: Rgba, width_mm: f64) -> &mut Self {
        let path = self.path(region.rings().map(Polygon::points), true);
        self.stroke(path, colour, (width_mm * self.px_per_mm).max(MIN_RING_STROKE_PX))
    }

    /// Width of `text` as [`Raster::text`] draws it, px.
    pub fn text_width_px(text: &str) -> u32 {
        (text.chars().count() * get_raster_width(FontWeight::Regular, TEXT_HEIGHT)) as u32
    }

    /// One line of text, its top-left corner at pixel (`x`, `y`), [`TEXT_LINE_PX`] high. Printable ASCII and
    /// φ; anything else shows as `?`. φ is not in the font's Basic Latin set: it is drawn as `o` and `|` in
    /// one cell, which in a monospaced face is the letter's shape (a bowl crossed by a stem).
    pub fn text(&mut self, x: i64, y: i64, text: &str, colour: Rgba) -> &mut Self {
        let advance = get_raster_width(FontWeight::Regular, TEXT_HEIGHT) as i64;
        for (k, c) in text.chars().enumerate() {
            let parts: &[char] = match c {
                'φ' | 'ϕ' => &['o', '|'],
                ' '..='~' => &[c],
                _ => &['?'],
            };
            let mut cover = vec![0u8; advance as usize * TEXT_LINE_PX as usize];
            for &part in parts {
                if let Some(glyph) = get_raster(part, FontWeight::Regular, TEXT_HEIGHT) {
                    for (slot, &v) in cover.iter_mut().zip(glyph.pixels()) {
                        *slot = (*slot).max(v);
                    }
                }
            }
            let x0 = x + k as i64 * advance;
            for (i, &v) in cover.iter().enumerate() {
                let (gx, gy) = (x0 + (i as i64 % advance), y + (i as i64 / advance));
                if v > 0 {
                    self.blend(gx, gy, colour, v);
                }
            }
        }
        self
    }

    /// `colour` over pixel (x, y) with coverage `cover` / 255.
    fn blend(&mut self, x: i64, y: i64, colour: Rgba, cover: u8) {
        let (w, h) = (i64::from(self.width()), i64::from(self.height()));
        if x < 0 || y < 0 || x >= w || y >= h {
            return;
        }
        let index = (y * w + x) as usize;
        let alpha = f32::from(cover) / 255.0 * f32::from(colour[3]) / 255.0;
        let dst = self.pixmap.pixels()[index];
        // Premultiplied source over: straight colour times its alpha plus what shows through.
        let mix = |src: u8, dst: u8| (f32::from(src) * alpha + f32::from(dst) * (1.0 - alpha)).round() as u8;
        let a = (alpha * 255.0 + f32::from(dst.alpha()) * (1.0 - alpha)).round() as u8;
        let (r, g, b) = (mix(colour[0], dst.red()), mix(colour[1], dst.green()), mix(colour[2], dst.blue()));
        let blended = tiny_skia::PremultipliedColorU8::from_rgba(r.min(a), g.min(a), b.min(a), a);
        if let Some(p) = blended {
            self.pixmap.pixels_mut()[index] = p;
        }
    }

    /// A filled region; holes stay open (even-odd over all its rings).
    pub fn fill_region(&mut self, region: &Region, fill: Rgba) -> &mut Self {
        let path = self.path(region.rings().map(Polygon::points), true);
        self.fill(path, fill)
    }

    pub fn fill_polygon(&mut self, polygon: &Polygon, fill: Rgba) -> &mut Self {
        let path = self.path(std::iter::once(polygon.points()), true);
        self.fill(path, fill)
    }

    /// The ring's outline, `width_mm` wide (at least half a pixel).
    pub fn stroke_polygon(&mut self, polygon: &Polygon, colour: Rgba, width_mm: f64) -> &mut Self {
        let path = self.path(std::iter::once(polygon.points()), true);
        self.stroke(path, colour, (width_mm * self.px_per_mm).max(MIN_RING_STROKE_PX))
    }

    /// An open polyline, `width_mm` wide (at least one pixel).
    pub fn stroke_polyline(&mut self, points: &[Point], colour: Rgba, width_mm: f64) -> &mut Self {
        let path = self.path(std::iter::once(points), false);
        self.stroke(path, colour, (width_mm * self.px_per_mm).max(MIN_POLYLINE_STROKE_PX))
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

/// A coverage mask the size of one [`Raster`], made by [`Raster::mask`].
#[derive(Debug, Clone)]
pub struct RasterMask(Mask);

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

    const WHITE: Rgba = [255, 255, 255, 255];

    fn square(x0: f64, y0: f64, side: f64) -> Polygon {
        Polygon::new(vec![
            Point::new(x0, y0),
            Point::new(x0 + side, y0),
            Point::new(x0 + side, y0 + side),
            Point::new(x0, y0 + side),
        ])
        .unwrap()
    }

    #[test]
    fn fills_land_where_the_geometry_is_with_y_up() {
        let view = BoundingBox { min: Point::new(0.0, 0.0), max: Point::new(10.0, 10.0) };
        let mut r = Raster::new(view, 4.0, WHITE).unwrap();
        // A square in the lower-left quarter (y up) shows in the bottom-left of the image.
        r.fill_polygon(&square(0.0, 0.0, 5.0), [0, 0, 0, 255]);
        assert_eq!((r.width(), r.height()), (40, 40));
        assert_eq!(r.pixel(5, 35), Some([0, 0, 0, 255]));
        assert_eq!(r.pixel(35, 5), Some(WHITE));
        let png = r.encode_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn a_fitted_window_is_centred_and_kept_in_proportion() {
        // A 10 × 10 mm window on a 200 × 100 image: 10 px/mm, 50 px margins left and right.
        let window = BoundingBox::from_points(&[Point::new(0.0, 0.0), Point::new(10.0, 10.0)]);
        let mut r = Raster::fit(200, 100, window, WHITE).unwrap();
        assert!((r.px_per_mm() - 10.0).abs() < 1e-12);
        r.fill_region(&Region::from_polygon(&square(0.0, 0.0, 5.0)), [255, 0, 0, 255]);
        assert_eq!(r.pixel(75, 75), Some([255, 0, 0, 255]));
        assert_eq!(r.pixel(75, 25), Some(WHITE));
        assert_eq!(r.pixel(25, 75), Some(WHITE), "the left margin stays empty");
    }

    #[test]
    fn a_thin_polyline_still_shows_one_pixel_wide() {
        let window = BoundingBox::from_points(&[Point::new(0.0, 0.0), Point::new(100.0, 100.0)]);
        let mut r = Raster::fit(100, 100, window, WHITE).unwrap();
        r.stroke_polyline(&[Point::new(0.0, 50.5), Point::new(100.0, 50.5)], [0, 0, 0, 255], 0.01);
        let row: Vec<_> = (0..100).map(|y| r.pixel(50, y).unwrap()[0]).collect();
        assert!(row.iter().filter(|&&v| v < 128).count() >= 1, "the line is visible");
        assert!(row.iter().filter(|&&v| v < 255).count() <= 3, "and stays thin");
    }

    #[test]
    fn refuses_absurd_sizes_and_empty_windows() {
        let view = BoundingBox { min: Point::ZERO, max: Point::new(1e6, 1.0) };
        assert!(matches!(Raster::new(view, 10.0, [0; 4]), Err(RasterError::BadSize { .. })));
        let unit = BoundingBox::from_points(&[Point::new(0.0, 0.0), Point::new(1.0, 1.0)]);
        assert!(matches!(Raster::fit(0, 10, unit, [0; 4]), Err(RasterError::BadSize { .. })));
        assert_eq!(Raster::fit(10, 10, BoundingBox::EMPTY, [0; 4]).unwrap_err(), RasterError::EmptyWindow);
    }
}
