//! Convex hulls, used to tell a convex outline from one with concavities.
use crate::polygon::orient;
use crate::{Point, Polygon};

impl Polygon {
    /// The convex hull, counter-clockwise, without collinear points
    /// (Andrew's monotone chain with exact orientation tests).
    #[must_use]
    pub fn convex_hull(&self) -> Polygon {
        let mut pts: Vec<Point> = self.points().to_vec();
        pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        pts.dedup();
        if pts.len() < 3 {
            return Polygon::from_points_unchecked(pts);
        }
        let mut hull: Vec<Point> = Vec::with_capacity(pts.len() * 2);
        for pass in 0..2 {
            let start = hull.len();
            let iter: Box<dyn Iterator<Item = &Point>> =
                if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
            for &p in iter {
                while hull.len() >= start + 2 && orient(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                    hull.pop();
                }
                hull.push(p);
            }
            hull.pop();
        }
        Polygon::from_points_unchecked(hull)
    }

    /// Area over the area of the convex hull: 1 for convex rings, smaller the
    /// deeper the concavities.
    pub fn solidity(&self) -> f64 {
        let hull = self.convex_hull().area();
        if hull <= 0.0 { 0.0 } else { self.area() / hull }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_an_l_shape_fills_the_notch() {
        let pts = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)];
        let l = Polygon::new(pts.iter().map(|&(x, y)| Point::new(x, y)).collect()).unwrap();
        let hull = l.convex_hull();
        assert_eq!(hull.len(), 5);
        assert!(hull.is_ccw());
        assert!((hull.area() - 3.5).abs() < 1e-12);
        assert!((l.solidity() - 3.0 / 3.5).abs() < 1e-12);
    }
}
