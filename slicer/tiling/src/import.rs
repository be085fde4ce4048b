//! Shapes from files: SVG (first closed path), JSON points, PNG silhouettes.
use std::path::{Path, PathBuf};

use dualtile_geom::Point;
use kurbo::{BezPath, PathEl};
use serde::Deserialize;

use crate::shape::{Shape, ShapeError, ShapeOptions};

/// Curves are flattened to chords deviating at most this far from the curve.
pub const FLATTEN_TOLERANCE_MM: f64 = 0.02;

/// PNG silhouettes have no physical size; they are scaled to this bounding-box
/// diagonal, the size the shipped library is drawn at.
pub const PNG_DIAGONAL_MM: f64 = 100.0;

/// A shape file that could not be used, naming the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    #[error("{path}: cannot read: {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("{path}: {source}")]
    Shape { path: PathBuf, source: ShapeError },
}

/// Which decoder reads a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Svg,
    Json,
    Png,
}

impl Format {
    /// By extension, else by the first bytes.
    pub fn detect(path: &Path, bytes: &[u8]) -> Option<Self> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("svg") => return Some(Self::Svg),
            Some("json") => return Some(Self::Json),
            Some("png") => return Some(Self::Png),
            _ => {}
        }
        let head = String::from_utf8_lossy(&bytes[..bytes.len().min(256)]).trim_start().to_owned();
        if bytes.starts_with(b"\x89PNG") {
            Some(Self::Png)
        } else if head.starts_with('{') {
            Some(Self::Json)
        } else if head.starts_with('<') {
            Some(Self::Svg)
        } else {
            None
        }
    }
}

/// Reads and normalises the shape in `path`; its name is the file stem
/// unless a JSON file names it.
pub fn load_shape(path: &Path, options: &ShapeOptions) -> Result<Shape, ImportError> {
    let bytes = std::fs::read(path).map_err(|e| ImportError::Read { path: path.to_owned(), reason: e.to_string() })?;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("shape");
    parse_shape(&bytes, Format::detect(path, &bytes), stem, options)
        .map_err(|source| ImportError::Shape { path: path.to_owned(), source })
}

/// Decodes and normalises shape bytes of a known (or unknown) format.
pub fn parse_shape(
    bytes: &[u8],
    format: Option<Format>,
    default_name: &str,
    options: &ShapeOptions,
) -> Result<Shape, ShapeError> {
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(ShapeError::Empty);
    }
    let (name, points) = match format.ok_or(ShapeError::UnknownFormat)? {
        Format::Svg => (default_name.to_owned(), svg_outline(bytes)?),
        Format::Json => json_outline(bytes)?,
        Format::Png => (default_name.to_owned(), png_outline(bytes)?),
    };
    let name = if name.is_empty() { default_name.to_owned() } else { name };
    Shape::from_points(&name, points, options)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonShape {
    #[serde(default)]
    name: String,
    points: Vec<[f64; 2]>,
}

fn json_outline(bytes: &[u8]) -> Result<(String, Vec<Point>), ShapeError> {
    let text =
        std::str::from_utf8(bytes).map_err(|e| ShapeError::Undecodable { format: "JSON", reason: e.to_string() })?;
    // serde_json refuses NaN and infinities, so reading the numbers as strings is not needed.
    let shape: JsonShape =
        serde_json::from_str(text).map_err(|e| ShapeError::Undecodable { format: "JSON", reason: e.to_string() })?;
    Ok((shape.name, shape.points.into_iter().map(|[x, y]| Point::new(x, y)).collect()))
}

/// The first closed sub-path, in document order, of the first path element
/// that has one; usvg has already turned polygons, rects and circles into
/// paths, resolved CSS and applied every transform and the viewBox.
fn svg_outline(bytes: &[u8]) -> Result<Vec<Point>, ShapeError> {
    let tree = usvg::Tree::from_data(bytes, &usvg::Options::default())
        .map_err(|e| ShapeError::Undecodable { format: "SVG", reason: e.to_string() })?;
    // usvg's user units are CSS pixels at 96 dpi once width/height and the viewBox are applied.
    let mm_per_px = 25.4 / 96.0;
    let mut found = None;
    visit_paths(tree.root(), &mut |path| {
        if found.is_none() {
            found = first_closed_subpath(path);
        }
    });
    let points = found.ok_or(ShapeError::NoClosedPath)?;
    // SVG is y-down; dualtile is y-up.
    Ok(points.into_iter().map(|p| Point::new(p.x * mm_per_px, -p.y * mm_per_px)).collect())
}

fn visit_paths(group: &usvg::Group, f: &mut impl FnMut(&usvg::Path)) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => visit_paths(g, f),
            usvg::Node::Path(p) => f(p),
            usvg::Node::Image(_) | usvg::Node::Text(_) => {}
        }
    }
}

fn first_closed_subpath(path: &usvg::Path) -> Option<Vec<Point>> {
    let t = path.abs_transform();
    let map = |p: usvg::tiny_skia_path::Point| {
        let (x, y) = (f64::from(p.x), f64::from(p.y));
        kurbo::Point::new(
            f64::from(t.sx) * x + f64::from(t.kx) * y + f64::from(t.tx),
            f64::from(t.ky) * x + f64::from(t.sy) * y + f64::from(t.ty),
        )
    };
    let mut sub = BezPath::new();
    let mut subpaths = Vec::new();
    for segment in path.data().segments() {
        use usvg::tiny_skia_path::PathSegment as S;
        match segment {
            S::MoveTo(p) => {
                if !sub.elements().is_empty() {
                    subpaths.push((std::mem::take(&mut sub), false));
                }
                sub.move_to(map(p));
            }
            S::LineTo(p) => sub.line_to(map(p)),
            S::QuadTo(a, b) => sub.quad_to(map(a), map(b)),
            S::CubicTo(a, b, c) => sub.curve_to(map(a), map(b), map(c)),
            S::Close => {
                sub.close_path();
                subpaths.push((std::mem::take(&mut sub), true));
            }
        }
    }
    if !sub.elements().is_empty() {
        subpaths.push((sub, false));
    }
    subpaths.into_iter().find_map(|(bez, closed)| {
        let mut points = Vec::new();
        // Tolerance in px, from the mm tolerance.
        kurbo::flatten(&bez, FLATTEN_TOLERANCE_MM * 96.0 / 25.4, |el| match el {
            PathEl::MoveTo(p) | PathEl::LineTo(p) => points.push(Point::new(p.x, p.y)),
            PathEl::ClosePath | PathEl::QuadTo(..) | PathEl::CurveTo(..) => {}
        });
        // An unclosed sub-path whose ends meet counts as closed.
        let ends_meet = points.len() > 2 && points[0].distance(points[points.len() - 1]) < 1e-6;
        (closed || ends_meet).then_some(points)
    })
}

/// The outer contour of the largest dark connected component, traced at
/// sub-pixel precision (marching squares with linear interpolation) and
/// scaled to [`PNG_DIAGONAL_MM`].
fn png_outline(bytes: &[u8]) -> Result<Vec<Point>, ShapeError> {
    let pixmap = tiny_skia::Pixmap::decode_png(bytes)
        .map_err(|e| ShapeError::Undecodable { format: "PNG", reason: e.to_string() })?;
    let (w, h) = (pixmap.width() as usize, pixmap.height() as usize);
    // Darkness over a white background, padded by one light pixel on every
    // side so that a silhouette touching the border still closes.
    let (pw, ph) = (w + 2, h + 2);
    let mut values = vec![0.0; pw * ph];
    let mut any_dark = false;
    for (i, px) in pixmap.pixels().iter().enumerate() {
        let c = px.demultiply();
        let alpha = f64::from(c.alpha()) / 255.0;
        let luminance =
            (0.2126 * f64::from(c.red()) + 0.7152 * f64::from(c.green()) + 0.0722 * f64::from(c.blue())) / 255.0;
        let dark = alpha * (1.0 - luminance);
        any_dark |= dark > 0.5;
        values[(i / w + 1) * pw + (i % w + 1)] = dark;
    }
    if !any_dark {
        return Err(ShapeError::NoSilhouette);
    }
    let contours = contour::ContourBuilder::new(pw, ph, true)
        .contours(&values, &[0.5])
        .map_err(|e| ShapeError::Undecodable { format: "PNG", reason: format!("{e:?}") })?;
    let mut best: Option<(f64, Vec<Point>)> = None;
    for c in &contours {
        for poly in c.geometry() {
            let ring: Vec<Point> = poly.exterior().points().map(|p| Point::new(p.x(), -p.y())).collect();
            let area = shoelace(&ring).abs();
            if best.as_ref().is_none_or(|(a, _)| area > *a) {
                best = Some((area, ring));
            }
        }
    }
    let (_, ring) = best.ok_or(ShapeError::NoSilhouette)?;
    let bbox = dualtile_geom::BoundingBox::from_points(&ring);
    let scale = if bbox.diagonal() > 0.0 { PNG_DIAGONAL_MM / bbox.diagonal() } else { 1.0 };
    let centre = bbox.center();
    Ok(ring.into_iter().map(|p| (p - centre) * scale).collect())
}

fn shoelace(ring: &[Point]) -> f64 {
    let n = ring.len();
    (0..n).map(|i| ring[i].perp_dot(ring[(i + 1) % n])).sum::<f64>() * 0.5
}
