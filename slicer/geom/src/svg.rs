//! A small SVG writer for previews of every geometric stage, in millimetres.
//!
//! Documents are sized in mm (`width="…mm"` with a matching `viewBox`) and
//! use y-up coordinates like the rest of the crate: the writer flips y once,
//! when it formats numbers, so callers never think about SVG's y-down axis.
use std::fmt::Write as _;

use crate::{BoundingBox, Point, Polygon, Region};

/// Fill and stroke of one drawn element.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    pub fill: Option<String>,
    pub stroke: Option<String>,
    pub stroke_width_mm: f64,
    pub opacity: f64,
}

impl Style {
    pub fn filled(colour: &str) -> Self {
        Self { fill: Some(colour.to_owned()), stroke: None, stroke_width_mm: 0.0, opacity: 1.0 }
    }

    pub fn stroked(colour: &str, width_mm: f64) -> Self {
        Self { fill: None, stroke: Some(colour.to_owned()), stroke_width_mm: width_mm, opacity: 1.0 }
    }

    #[must_use]
    pub fn with_stroke(mut self, colour: &str, width_mm: f64) -> Self {
        self.stroke = Some(colour.to_owned());
        self.stroke_width_mm = width_mm;
        self
    }

    fn attributes(&self) -> String {
        let mut out = format!(" fill=\"{}\"", self.fill.as_deref().unwrap_or("none"));
        if let Some(stroke) = &self.stroke {
            let _ = write!(out, " stroke=\"{stroke}\" stroke-width=\"{}\"", fmt(self.stroke_width_mm));
        }
        if self.opacity < 1.0 {
            let _ = write!(out, " opacity=\"{}\"", fmt(self.opacity));
        }
        out
    }
}

/// An SVG document under construction.
#[derive(Debug, Clone)]
pub struct SvgDocument {
    view: BoundingBox,
    body: String,
}

impl SvgDocument {
    /// A document showing `view` (in mm, y up), with a white background.
    pub fn new(view: BoundingBox) -> Self {
        let mut doc = Self { view, body: String::new() };
        let size = view.size();
        let _ = writeln!(
            doc.body,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"white\"/>",
            fmt(view.min.x),
            fmt(-view.max.y),
            fmt(size.x),
            fmt(size.y)
        );
        doc
    }

    /// A filled region; holes stay empty (even-odd fill over all its rings).
    pub fn region(&mut self, region: &Region, style: &Style) -> &mut Self {
        if region.is_empty() {
            return self;
        }
        let mut d = String::new();
        for ring in region.rings() {
            path_data(&mut d, ring.points(), true);
        }
        let _ = writeln!(self.body, "<path fill-rule=\"evenodd\"{} d=\"{}\"/>", style.attributes(), d.trim_end());
        self
    }

    pub fn polygon(&mut self, polygon: &Polygon, style: &Style) -> &mut Self {
        let mut d = String::new();
        path_data(&mut d, polygon.points(), true);
        let _ = writeln!(self.body, "<path{} d=\"{}\"/>", style.attributes(), d.trim_end());
        self
    }

    pub fn polyline(&mut self, points: &[Point], style: &Style) -> &mut Self {
        let mut d = String::new();
        path_data(&mut d, points, false);
        let _ = writeln!(self.body, "<path{} d=\"{}\"/>", style.attributes(), d.trim_end());
        self
    }

    pub fn circle(&mut self, centre: Point, radius_mm: f64, style: &Style) -> &mut Self {
        let _ = writeln!(
            self.body,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"{}/>",
            fmt(centre.x),
            fmt(-centre.y),
            fmt(radius_mm),
            style.attributes()
        );
        self
    }

    /// Text with its baseline starting at `at`; `size_mm` is the font size.
    pub fn text(&mut self, at: Point, size_mm: f64, text: &str) -> &mut Self {
        let escaped = text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        let _ = writeln!(
            self.body,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" font-family=\"sans-serif\">{escaped}</text>",
            fmt(at.x),
            fmt(-at.y),
            fmt(size_mm)
        );
        self
    }

    /// The finished document.
    pub fn finish(&self) -> String {
        let size = self.view.size();
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" \
             width=\"{w}mm\" height=\"{h}mm\" viewBox=\"{x} {y} {w} {h}\">\n{}</svg>\n",
            self.body,
            w = fmt(size.x),
            h = fmt(size.y),
            x = fmt(self.view.min.x),
            y = fmt(-self.view.max.y),
        )
    }
}

fn path_data(d: &mut String, points: &[Point], closed: bool) {
    for (i, p) in points.iter().enumerate() {
        let _ = write!(d, "{}{},{} ", if i == 0 { 'M' } else { 'L' }, fmt(p.x), fmt(-p.y));
    }
    if closed && !points.is_empty() {
        d.push_str("Z ");
    }
}

/// Numbers with at most 4 decimals (0.1 µm, the geometry grid) and no trailing zeros.
fn fmt(value: f64) -> String {
    let mut s = format!("{value:.4}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".to_owned() } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_y_is_flipped() {
        assert_eq!(fmt(1.0), "1");
        assert_eq!(fmt(-0.000_01), "0");
        assert_eq!(fmt(2.5), "2.5");
        let square = Polygon::new(vec![
            Point::new(0.0, 0.0),
            Point::new(10.0, 0.0),
            Point::new(10.0, 5.0),
            Point::new(0.0, 5.0),
        ])
        .unwrap();
        let mut doc = SvgDocument::new(square.bbox());
        doc.polygon(&square, &Style::filled("#000"));
        let svg = doc.finish();
        assert!(svg.contains("width=\"10mm\" height=\"5mm\" viewBox=\"0 -5 10 5\""), "{svg}");
        assert!(svg.contains("M0,0 L10,0 L10,-5 L0,-5 Z"), "{svg}");
    }
}
