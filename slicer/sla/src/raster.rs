//! Exact-coverage greyscale rasterisation.
//!
//! A pixel's grey is the area of the region inside it (× 255), computed
//! exactly for straight edges: each edge adds its signed area contribution to
//! an accumulation row, and a running sum along the row gives the winding
//! integral over each pixel. For regions whose winding number is 0 or 1
//! everywhere — every [`Region`](dualtile_geom::Region) — that integral is
//! the covered area, so the lit area of a layer equals its polygon area up to
//! the 8-bit quantisation (±1/510 of a pixel per edge pixel).
use dualtile_geom::Point;

/// An 8-bit greyscale image, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GreyImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

impl GreyImage {
    pub fn black(width: u32, height: u32) -> Self {
        Self { width, height, pixels: vec![0; width as usize * height as usize] }
    }

    /// Σ grey / 255: the lit area in pixels.
    pub fn lit_pixels(&self) -> f64 {
        self.pixels.iter().map(|&g| u64::from(g)).sum::<u64>() as f64 / 255.0
    }

    pub fn get(&self, col: u32, row: u32) -> u8 {
        self.pixels[row as usize * self.width as usize + col as usize]
    }
}

/// Fills closed rings given in pixel coordinates (each ring implicitly
/// closed; orientation free; non-zero winding of 0/1 assumed) into a
/// `width × height` image. Anything outside the image is dropped.
pub fn rasterize<'a>(rings: impl IntoIterator<Item = &'a [Point]>, width: u32, height: u32) -> GreyImage {
    let mut image = GreyImage::black(width, height);
    let rings: Vec<&[Point]> = rings.into_iter().filter(|r| r.len() >= 3).collect();
    let (mut y_min, mut y_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in rings.iter().flat_map(|r| r.iter()) {
        y_min = y_min.min(p.y);
        y_max = y_max.max(p.y);
    }
    if rings.is_empty() || width == 0 || height == 0 {
        return image;
    }
    let h = f64::from(height);
    let row0 = y_min.clamp(0.0, h).floor() as usize;
    let row1 = (y_max.clamp(0.0, h).ceil() as usize).max(row0);
    if row1 == row0 {
        return image;
    }
    let stride = width as usize + 2;
    let mut acc = Accumulator { cells: vec![0.0f32; (row1 - row0) * stride], stride, row0, width: f64::from(width) };
    for ring in &rings {
        for (i, &a) in ring.iter().enumerate() {
            let b = ring[(i + 1) % ring.len()];
            acc.line(a, b, row0 as f64, row1 as f64);
        }
    }
    let w = width as usize;
    for (r, cells) in acc.cells.chunks_exact(stride).enumerate() {
        let out = &mut image.pixels[(row0 + r) * w..(row0 + r + 1) * w];
        let mut sum = 0.0f32;
        for (px, &c) in out.iter_mut().zip(cells) {
            sum += c;
            *px = (sum.abs().min(1.0) * 255.0 + 0.5) as u8;
        }
    }
    image
}

struct Accumulator {
    cells: Vec<f32>,
    stride: usize,
    row0: usize,
    width: f64,
}

impl Accumulator {
    /// Adds the signed area left of the edge a → b, clipped to rows [top, bottom).
    fn line(&mut self, a: Point, b: Point, top: f64, bottom: f64) {
        if a.y == b.y {
            return;
        }
        let (dir, p0, p1) = if a.y < b.y { (1.0, a, b) } else { (-1.0, b, a) };
        let dxdy = (p1.x - p0.x) / (p1.y - p0.y);
        let (y0, y1) = (p0.y.max(top), p1.y.min(bottom));
        if y0 >= y1 {
            return;
        }
        let mut x = p0.x + (y0 - p0.y) * dxdy;
        let mut y = y0;
        while y < y1 {
            let row_end = (y.floor() + 1.0).min(y1);
            let dy = row_end - y;
            let x_next = x + dxdy * dy;
            let row = y.floor() as usize - self.row0;
            self.span(row, x, x_next, (dy * dir) as f32);
            x = x_next;
            y = row_end;
        }
    }

    /// One edge piece inside a single row, going from x0 to x1 over a height d
    /// (signed by direction): distribute `d` times the covered fraction.
    fn span(&mut self, row: usize, x0: f64, x1: f64, d: f32) {
        let line = &mut self.cells[row * self.stride..(row + 1) * self.stride];
        let (xa, xb) = if x0 < x1 { (x0, x1) } else { (x1, x0) };
        let (xa, xb) = (xa.clamp(0.0, self.width), xb.clamp(0.0, self.width));
        let fa = xa.floor();
        let ia = fa as usize;
        let ib = xb.ceil() as usize;
        if ib <= ia + 1 {
            // Within one column: the part right of the edge's mean x is in the next cell.
            let mid = (0.5 * (xa + xb) - fa) as f32;
            line[ia] += d * (1.0 - mid);
            line[ia + 1] += d * mid;
            return;
        }
        let s = (1.0 / (xb - xa)) as f32;
        let fxa = (xa - fa) as f32;
        let a0 = 0.5 * s * (1.0 - fxa) * (1.0 - fxa);
        let fxb = (xb - xb.ceil() + 1.0) as f32;
        let am = 0.5 * s * fxb * fxb;
        line[ia] += d * a0;
        if ib == ia + 2 {
            line[ia + 1] += d * (1.0 - a0 - am);
        } else {
            let a1 = s * (1.5 - fxa);
            line[ia + 1] += d * (a1 - a0);
            for cell in &mut line[ia + 2..ib - 1] {
                *cell += d * s;
            }
            let a2 = a1 + (ib - ia - 3) as f32 * s;
            line[ib - 1] += d * (1.0 - a2 - am);
        }
        line[ib] += d * am;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point> {
        vec![Point::new(x0, y0), Point::new(x1, y0), Point::new(x1, y1), Point::new(x0, y1)]
    }

    #[test]
    fn a_pixel_aligned_square_is_solid_and_sharp() {
        let img = rasterize([rect(2.0, 3.0, 6.0, 5.0).as_slice()], 10, 10);
        assert_eq!(img.lit_pixels(), 8.0);
        assert_eq!(img.get(2, 3), 255);
        assert_eq!(img.get(5, 4), 255);
        assert_eq!(img.get(6, 4), 0);
        assert_eq!(img.get(1, 3), 0);
    }

    #[test]
    fn a_half_pixel_offset_gives_half_grey_edges() {
        let img = rasterize([rect(2.5, 3.0, 6.5, 4.0).as_slice()], 10, 10);
        assert_eq!(img.get(2, 3), 128);
        assert_eq!(img.get(4, 3), 255);
        assert_eq!(img.get(6, 3), 128);
    }

    #[test]
    fn holes_are_dark_whatever_the_orientation() {
        let outer = rect(1.0, 1.0, 9.0, 9.0);
        let mut hole = rect(3.0, 3.0, 7.0, 7.0);
        hole.reverse();
        let img = rasterize([outer.as_slice(), hole.as_slice()], 10, 10);
        assert_eq!(img.lit_pixels(), 64.0 - 16.0);
        assert_eq!(img.get(5, 5), 0);
        let mut reversed = outer.clone();
        reversed.reverse();
        let back = rasterize([reversed.as_slice(), rect(3.0, 3.0, 7.0, 7.0).as_slice()], 10, 10);
        assert_eq!(img, back);
    }

    #[test]
    fn overlapping_rings_of_one_orientation_light_pixels_once() {
        let a = rect(1.0, 1.0, 6.0, 6.0);
        let b = rect(3.0, 3.0, 8.0, 8.0);
        let img = rasterize([a.as_slice(), b.as_slice()], 10, 10);
        assert_eq!(img.lit_pixels(), 25.0 + 25.0 - 9.0);
        assert_eq!(img.get(4, 4), 255);
    }

    #[test]
    fn parts_outside_the_image_are_dropped() {
        let img = rasterize([rect(-5.0, -5.0, 2.0, 2.0).as_slice()], 4, 4);
        assert_eq!(img.lit_pixels(), 4.0);
    }

    proptest! {
        /// Any triangle and any convex polygon: lit area = polygon area.
        #[test]
        fn lit_area_is_the_polygon_area(
            cx in 20.0f64..40.0, cy in 20.0f64..40.0, r in 0.3f64..15.0,
            n in 3usize..40, phase in 0.0f64..6.3, stretch in 0.2f64..1.0,
        ) {
            let ring: Vec<Point> = (0..n).map(|i| {
                let a = phase + std::f64::consts::TAU * i as f64 / n as f64;
                Point::new(cx + r * a.cos(), cy + stretch * r * a.sin())
            }).collect();
            let area = dualtile_geom::Polygon::from_points_unchecked(ring.clone()).area();
            let img = rasterize([ring.as_slice()], 64, 64);
            // 8-bit rounding: at most half a grey level per pixel the outline passes through, including those
            // whose sliver of coverage rounds to 0. A segment passes through at most |dx| + |dy| + 2 pixels.
            let crossed: f64 = (0..n).map(|i| {
                let d = ring[(i + 1) % n] - ring[i];
                d.x.abs() + d.y.abs() + 2.0
            }).sum();
            prop_assert!((img.lit_pixels() - area).abs() <= crossed / 510.0 + 1e-3,
                "lit {} vs area {area}", img.lit_pixels());
        }
    }
}
