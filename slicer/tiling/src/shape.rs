//! A normalised input shape: one simple, counter-clockwise, uniformly
//! resampled outline with concavities.
use dualtile_geom::{Point, Polygon, PolygonError};
use serde::Serialize;

/// Fewest distinct points an input outline may have.
pub const MIN_DISTINCT_POINTS: usize = 8;

/// An outline whose area is at least this share of its convex hull counts as
/// convex: the dihedral method needs concavities for the neighbours to nest in.
pub const CONVEX_SOLIDITY: f64 = 0.99;

/// How input outlines are normalised.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ShapeOptions {
    /// Points of the uniform arc-length resampling every shape gets (default 256).
    pub resample_points: usize,
}

impl Default for ShapeOptions {
    fn default() -> Self {
        Self { resample_points: 256 }
    }
}

/// Why an input cannot be used as a tiling shape. Messages are written to
/// follow a file name: `camel.svg: <message>`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    #[error("file is empty")]
    Empty,
    #[error("cannot decode as {format}: {reason}")]
    Undecodable { format: &'static str, reason: String },
    #[error("no closed <path> or <polygon> found")]
    NoClosedPath,
    #[error("no dark pixels: a PNG silhouette must be dark on a light or transparent background")]
    NoSilhouette,
    #[error("point {index} is not finite")]
    NonFinite { index: usize },
    #[error("point {index} is outside the supported range")]
    OutOfRange { index: usize },
    #[error("has {found} distinct points, needs at least {MIN_DISTINCT_POINTS}")]
    TooFewPoints { found: usize },
    #[error("encloses zero area")]
    ZeroArea,
    #[error("contour intersects itself (edges {first} and {second})")]
    SelfIntersecting { first: usize, second: usize },
    #[error(
        "shape is convex ({solidity_pct:.1}% of its convex hull): dihedral tiling needs concavities for the \
         neighbouring tiles to nest in"
    )]
    Convex { solidity_pct: f64 },
    #[error("unknown shape format (expected .svg, .json or .png)")]
    UnknownFormat,
}

impl From<PolygonError> for ShapeError {
    fn from(e: PolygonError) -> Self {
        match e {
            PolygonError::NonFinite { index, .. } => Self::NonFinite { index },
            PolygonError::OutOfRange { index } => Self::OutOfRange { index },
            PolygonError::TooFewPoints { found, .. } => Self::TooFewPoints { found },
            PolygonError::ZeroArea => Self::ZeroArea,
            PolygonError::SelfIntersecting { first, second } => Self::SelfIntersecting { first, second },
        }
    }
}

/// A shape ready for tiling: `outline` is simple, counter-clockwise and
/// resampled to evenly spaced points; sizes are in mm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Shape {
    pub name: String,
    pub outline: Polygon,
}

impl Shape {
    /// Validates and normalises raw outline points (any orientation, any spacing).
    pub fn from_points(name: &str, points: Vec<Point>, options: &ShapeOptions) -> Result<Self, ShapeError> {
        if points.is_empty() {
            return Err(ShapeError::TooFewPoints { found: 0 });
        }
        for (index, p) in points.iter().enumerate() {
            if !p.is_finite() {
                return Err(ShapeError::NonFinite { index });
            }
        }
        let polygon = match Polygon::new(points) {
            Ok(p) => p,
            Err(PolygonError::TooFewPoints { found, .. }) => return Err(ShapeError::TooFewPoints { found }),
            Err(e) => return Err(e.into()),
        };
        let cleaned = polygon.cleaned().to_ccw();
        if cleaned.len() < MIN_DISTINCT_POINTS {
            return Err(ShapeError::TooFewPoints { found: cleaned.len() });
        }
        cleaned.validate_simple()?;
        let solidity = cleaned.solidity();
        if solidity >= CONVEX_SOLIDITY {
            return Err(ShapeError::Convex { solidity_pct: solidity * 100.0 });
        }
        let outline = cleaned.resampled(options.resample_points.max(MIN_DISTINCT_POINTS));
        // Resampling cuts corners; a neck thinner than the sample spacing could close up.
        outline.validate_simple()?;
        Ok(Self { name: name.to_owned(), outline })
    }

    pub fn area(&self) -> f64 {
        self.outline.area()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn star(n: usize, r0: f64, r1: f64) -> Vec<Point> {
        (0..2 * n)
            .map(|i| {
                let t = i as f64 * std::f64::consts::PI / n as f64;
                let r = if i % 2 == 0 { r1 } else { r0 };
                Point::new(r * t.cos(), r * t.sin())
            })
            .collect()
    }

    #[test]
    fn a_star_is_normalised_ccw_and_resampled() {
        let mut pts = star(5, 20.0, 50.0);
        pts.reverse();
        let s = Shape::from_points("star", pts, &ShapeOptions::default()).unwrap();
        assert!(s.outline.is_ccw());
        assert_eq!(s.outline.len(), 256);
        assert!(s.outline.is_simple());
    }

    #[test]
    fn rejections_say_what_is_wrong() {
        let o = ShapeOptions::default();
        let err = |pts: Vec<Point>| Shape::from_points("x", pts, &o).unwrap_err().to_string();
        assert_eq!(err(star(3, 20.0, 50.0)), "has 6 distinct points, needs at least 8");
        let mut nan = star(5, 20.0, 50.0);
        nan[3].x = f64::NAN;
        assert_eq!(err(nan), "point 3 is not finite");
        let line: Vec<Point> = (0..10).map(|i| Point::new(f64::from(i), 0.0)).collect();
        assert_eq!(err(line), "has 2 distinct points, needs at least 8");
        // Two equal lobes of opposite winding: the signed area cancels.
        let lemniscate: Vec<Point> = (0..64)
            .map(|i| {
                let t = f64::from(i) * std::f64::consts::TAU / 64.0;
                Point::new(40.0 * t.sin(), 20.0 * (2.0 * t).sin())
            })
            .collect();
        assert_eq!(err(lemniscate), "encloses zero area");
        let circle: Vec<Point> =
            (0..64).map(|i| Point::from_angle(f64::from(i) * std::f64::consts::TAU / 64.0) * 40.0).collect();
        let msg = err(circle);
        assert!(msg.starts_with("shape is convex") && msg.contains("needs concavities"), "{msg}");
        // A figure eight: two lobes crossing at the origin.
        let eight: Vec<Point> = (0..64)
            .map(|i| {
                let t = f64::from(i) * std::f64::consts::TAU / 64.0;
                Point::new(40.0 * t.sin(), 20.0 * (2.0 * t).sin() + 5.0 * t.cos())
            })
            .collect();
        assert!(err(eight).starts_with("contour intersects itself"));
    }
}
