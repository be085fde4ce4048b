//! Where a point of the build platform lands on the masking display.
//!
//! Printer coordinates are millimetres with the origin at the display centre
//! (the platform centre), z up from the platform. Their x axis runs along
//! PrusaSlicer's `display_width`, y along `display_height`.
//!
//! Our profiles describe the display as the layer images are stored (the PNG's
//! columns are `pixels_x`, its rows `pixels_y`). PrusaSlicer describes it in
//! the panel's landscape axes and, for a portrait display, swaps them to get
//! the image size; it then swaps x and y of every point, inverts the mirror-x
//! flag (the swap mirrors by itself) and always flips rows so that the image
//! origin is its top-left corner. [`DisplayMap`] does the same, so a reader that
//! follows PrusaSlicer's rules (the printer, PrusaSlicer's importer, UVtools)
//! puts every pixel back where we meant it.
use dualtile_geom::Point;
use dualtile_profiles::{DisplayOrientation, SlaDisplay};

/// The display as PrusaSlicer's `prusaslicer.ini` states it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrusaDisplay {
    pub display_width: f64,
    pub display_height: f64,
    pub display_pixels_x: u32,
    pub display_pixels_y: u32,
    pub portrait: bool,
    pub mirror_x: bool,
    pub mirror_y: bool,
}

/// Printer millimetres ↔ image pixel coordinates (column right, row down;
/// pixel (c, r) covers [c, c+1] × [r, r+1]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayMap {
    /// Image size in pixels.
    pub width_px: u32,
    pub height_px: u32,
    /// Size of one pixel along the image's columns and rows, in mm.
    pub pixel_w_mm: f64,
    pub pixel_h_mm: f64,
    /// PrusaSlicer's effective transform: swap x/y, then mirror columns/rows.
    flip_xy: bool,
    mirror_cols: bool,
    mirror_rows: bool,
}

impl DisplayMap {
    pub fn new(display: &SlaDisplay) -> Self {
        Self::from_prusa(&prusa_display(display))
    }

    /// The map PrusaSlicer derives from its display keys.
    pub fn from_prusa(d: &PrusaDisplay) -> Self {
        let (mut w, mut h) = (d.display_width, d.display_height);
        let (mut pw, mut ph) = (d.display_pixels_x, d.display_pixels_y);
        if d.portrait {
            std::mem::swap(&mut w, &mut h);
            std::mem::swap(&mut pw, &mut ph);
        }
        Self {
            width_px: pw,
            height_px: ph,
            pixel_w_mm: w / f64::from(pw),
            pixel_h_mm: h / f64::from(ph),
            flip_xy: d.portrait,
            mirror_cols: if d.portrait { !d.mirror_x } else { d.mirror_x },
            mirror_rows: !d.mirror_y,
        }
    }

    /// The printable area in printer coordinates: (extent along x, along y), mm.
    pub fn platform_size_mm(&self) -> Point {
        let image = Point::new(f64::from(self.width_px) * self.pixel_w_mm, f64::from(self.height_px) * self.pixel_h_mm);
        if self.flip_xy { Point::new(image.y, image.x) } else { image }
    }

    pub fn pixel_area_mm2(&self) -> f64 {
        self.pixel_w_mm * self.pixel_h_mm
    }

    /// Printer mm → image pixel coordinates (fractional).
    pub fn to_pixel(&self, p: Point) -> Point {
        let (u, v) = if self.flip_xy { (p.y, p.x) } else { (p.x, p.y) };
        let (w, h) = (f64::from(self.width_px), f64::from(self.height_px));
        let mut col = u / self.pixel_w_mm + w / 2.0;
        let mut row = v / self.pixel_h_mm + h / 2.0;
        if self.mirror_cols {
            col = w - col;
        }
        if self.mirror_rows {
            row = h - row;
        }
        Point::new(col, row)
    }

    /// Image pixel coordinates → printer mm (inverse of [`Self::to_pixel`]).
    pub fn to_printer(&self, pixel: Point) -> Point {
        let (w, h) = (f64::from(self.width_px), f64::from(self.height_px));
        let col = if self.mirror_cols { w - pixel.x } else { pixel.x };
        let row = if self.mirror_rows { h - pixel.y } else { pixel.y };
        let (u, v) = ((col - w / 2.0) * self.pixel_w_mm, (row - h / 2.0) * self.pixel_h_mm);
        if self.flip_xy { Point::new(v, u) } else { Point::new(u, v) }
    }
}

/// Our profile's display in PrusaSlicer's terms (see the module docs).
pub fn prusa_display(display: &SlaDisplay) -> PrusaDisplay {
    let portrait = display.orientation == DisplayOrientation::Portrait;
    let (width, height, px, py) = if portrait {
        (display.height_mm, display.width_mm, display.pixels_y, display.pixels_x)
    } else {
        (display.width_mm, display.height_mm, display.pixels_x, display.pixels_y)
    };
    PrusaDisplay {
        display_width: width,
        display_height: height,
        display_pixels_x: px,
        display_pixels_y: py,
        portrait,
        mirror_x: display.mirror_x,
        mirror_y: display.mirror_y,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sl1s() -> SlaDisplay {
        SlaDisplay {
            pixels_x: 1620,
            pixels_y: 2560,
            width_mm: 82.62,
            height_mm: 130.56,
            orientation: DisplayOrientation::Portrait,
            mirror_x: true,
            mirror_y: false,
            max_print_height_mm: 150.0,
        }
    }

    /// Whether the image, looked at as a picture (rows down the page), shows
    /// the platform's top view mirrored.
    fn picture_is_mirrored(map: &DisplayMap) -> bool {
        let o = map.to_pixel(Point::ZERO);
        let ex = map.to_pixel(Point::X) - o;
        let ey = map.to_pixel(Point::Y) - o;
        // Picture axes: right = +col, up = -row.
        ex.x * -ey.y - -ex.y * ey.x < 0.0
    }

    #[test]
    fn an_sl1s_is_stated_in_prusaslicer_landscape_terms() {
        let p = prusa_display(&sl1s());
        assert_eq!((p.display_pixels_x, p.display_pixels_y), (2560, 1620));
        assert_eq!((p.display_width, p.display_height), (130.56, 82.62));
        let map = DisplayMap::from_prusa(&p);
        assert_eq!((map.width_px, map.height_px), (1620, 2560), "the PNG is portrait");
        let size = map.platform_size_mm();
        assert!((size.x - 130.56).abs() < 1e-9 && (size.y - 82.62).abs() < 1e-9);
    }

    #[test]
    fn the_platform_centre_is_the_image_centre() {
        for orientation in [DisplayOrientation::Portrait, DisplayOrientation::Landscape] {
            for (mx, my) in [(false, false), (true, false), (false, true), (true, true)] {
                let d = SlaDisplay { orientation, mirror_x: mx, mirror_y: my, ..sl1s() };
                let map = DisplayMap::new(&d);
                let c = map.to_pixel(Point::ZERO);
                assert!((c.x - f64::from(map.width_px) / 2.0).abs() < 1e-9);
                assert!((c.y - f64::from(map.height_px) / 2.0).abs() < 1e-9);
                let p = Point::new(12.5, -7.25);
                assert!((map.to_printer(map.to_pixel(p)) - p).length() < 1e-9);
            }
        }
    }

    #[test]
    fn portrait_with_mirror_x_puts_plus_x_at_the_top_and_plus_y_to_the_right() {
        // PrusaSlicer's SL1/SL1S: portrait, display_mirror_x = 1. Its trafo
        // is then swap-xy, no column mirror, row flip.
        let map = DisplayMap::new(&sl1s());
        let o = map.to_pixel(Point::ZERO);
        let px = map.to_pixel(Point::new(10.0, 0.0));
        let py = map.to_pixel(Point::new(0.0, 10.0));
        assert!(px.y < o.y && (px.x - o.x).abs() < 1e-9, "+x goes up the image");
        assert!(py.x > o.x && (py.y - o.y).abs() < 1e-9, "+y goes right");
        assert!(picture_is_mirrored(&map), "the SL1S image is the platform seen through the vat: mirrored");
    }

    #[test]
    fn landscape_without_mirrors_is_the_top_view() {
        let d = SlaDisplay { orientation: DisplayOrientation::Landscape, mirror_x: false, ..sl1s() };
        let map = DisplayMap::new(&d);
        assert_eq!((map.width_px, map.height_px), (1620, 2560));
        let o = map.to_pixel(Point::ZERO);
        let px = map.to_pixel(Point::new(10.0, 0.0));
        let py = map.to_pixel(Point::new(0.0, 10.0));
        assert!(px.x > o.x && py.y < o.y && !picture_is_mirrored(&map));
    }
}
