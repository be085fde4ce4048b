//! Offsets that stay lean. i_overlay joins the offset edges of every vertex,
//! so on the near-straight polygons a slice through a smooth mesh gives, each
//! offset about doubles the vertex count with pairs a fraction of a µm apart;
//! offsets of offsets (perimeters, supports grown layer upon layer) then pay
//! for thousands of edges that say nothing, above all where an offset
//! collapses a thin band. Every offset in the slicer goes through [`offset`],
//! which drops vertices that move the outline by less than [`LEAN_MM`].
use dualtile_geom::simplify::simplify_polyline;
use dualtile_geom::tolerance::POINT_EPS_MM;
use dualtile_geom::{Join, Point, Polygon, PolygonWithHoles, Region};

/// Vertices whose removal moves the outline by less than this go: the
/// geometry's own "same point" distance, a hundredth of what the move plan
/// keeps ([`crate::toolpath::RESOLUTION_MM`]).
pub const LEAN_MM: f64 = POINT_EPS_MM;

/// `region` offset by `distance_mm` (see [`Region::offset`]), made lean.
pub fn offset(region: &Region, distance_mm: f64, join: Join) -> Region {
    lean(&region.offset(distance_mm, join))
}

/// `region` without the vertices that move its outline by less than [`LEAN_MM`].
pub fn lean(region: &Region) -> Region {
    let parts = region
        .parts
        .iter()
        .filter_map(|part| {
            let outer = lean_ring(&part.outer)?;
            let holes = part.holes.iter().filter_map(lean_ring).collect();
            Some(PolygonWithHoles { outer, holes })
        })
        .collect();
    Region { parts }
}

fn lean_ring(ring: &Polygon) -> Option<Polygon> {
    let points = ring.points();
    if points.len() <= 4 {
        return Some(ring.clone());
    }
    let mut closed: Vec<Point> = Vec::with_capacity(points.len() + 1);
    closed.extend_from_slice(points);
    closed.push(points[0]);
    let mut kept = simplify_polyline(&closed, LEAN_MM);
    kept.pop();
    (kept.len() >= 3).then(|| Polygon::from_points_unchecked(kept))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_of_a_fine_circle_keep_its_vertex_count_and_area() {
        let n = 400;
        let circle = Polygon::new(
            (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    Point::new(a.cos(), a.sin()) * 50.0
                })
                .collect(),
        )
        .unwrap();
        let ring = Region::from_polygon(&circle).difference(&Region::from_polygon(
            &circle.transformed(dualtile_geom::DAffine2::from_scale(Point::splat(0.976))),
        ));
        let join = Join::Miter { min_angle_rad: 0.3 };
        let (mut fat, mut thin) = (ring.clone(), ring.clone());
        for _ in 0..3 {
            fat = fat.offset(-0.1, join);
            thin = offset(&thin, -0.1, join);
        }
        let count = |r: &Region| r.rings().map(Polygon::len).sum::<usize>();
        assert!(count(&thin) <= 2 * n + 8, "{} vertices after three lean offsets", count(&thin));
        assert!(count(&fat) > count(&thin), "plain offsets add vertices ({} vs {})", count(&fat), count(&thin));
        let perimeter: f64 = thin.rings().map(Polygon::perimeter).sum();
        assert!((thin.area() - fat.area()).abs() < LEAN_MM * perimeter, "{} vs {}", thin.area(), fat.area());
    }
}
