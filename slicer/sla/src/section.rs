//! Mesh cross-sections at given heights.
//!
//! STOPGAP: this is here only because `dualtile-slice` (branch `fdm`) had not
//! landed its mesh → layer function when the SLA stage was written. Replace
//! [`cross_sections`] by dualtile-slice's slicer once it is merged; the tests
//! below state what the replacement must keep doing.
//!
//! Each triangle crossing the plane gives one segment between two of its
//! edges. Vertices exactly on the plane count as above it (a symbolic
//! perturbation), so every crossing triangle has exactly two crossing edges
//! and segments meet end to end at shared edges: chaining is by edge identity,
//! never by comparing floating-point points.
use std::collections::HashMap;

use dualtile_geom::{Point, Polygon, Region};
use dualtile_mesh::Mesh;
use rayon::prelude::*;

/// The region of `mesh` cut by the plane z = h for each height, in order.
/// Open chains (holes in a broken mesh) are closed by their end points so a
/// near-manifold mesh still gives its area.
pub fn cross_sections(mesh: &Mesh, heights: &[f64]) -> Vec<Region> {
    if heights.is_empty() {
        return Vec::new();
    }
    let buckets = bucket_triangles(mesh, heights);
    buckets.par_iter().zip(heights.par_iter()).map(|(tris, &z)| section_at(mesh, tris, z)).collect()
}

/// For each height, the triangles whose z-range spans it (heights sorted ascending).
fn bucket_triangles(mesh: &Mesh, heights: &[f64]) -> Vec<Vec<u32>> {
    let mut buckets = vec![Vec::new(); heights.len()];
    let sorted = heights.windows(2).all(|w| w[0] <= w[1]);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let zs = tri.map(|i| mesh.vertices[i as usize].z);
        let (lo, hi) = (zs[0].min(zs[1]).min(zs[2]), zs[0].max(zs[1]).max(zs[2]));
        if sorted {
            // A triangle crosses z = h when some corner is below and some at or above.
            let first = heights.partition_point(|&h| h <= lo);
            let last = heights.partition_point(|&h| h <= hi);
            for bucket in &mut buckets[first..last] {
                bucket.push(t as u32);
            }
        } else {
            for (bucket, &h) in buckets.iter_mut().zip(heights) {
                if lo < h && h <= hi {
                    bucket.push(t as u32);
                }
            }
        }
    }
    buckets
}

type EdgeKey = (u32, u32);

fn edge_key(a: u32, b: u32) -> EdgeKey {
    if a < b { (a, b) } else { (b, a) }
}

fn section_at(mesh: &Mesh, triangles: &[u32], z: f64) -> Region {
    let above = |i: u32| mesh.vertices[i as usize].z >= z;
    let cut = |a: u32, b: u32| {
        let (pa, pb) = (mesh.vertices[a as usize], mesh.vertices[b as usize]);
        let t = (z - pa.z) / (pb.z - pa.z);
        Point::new(pa.x + t * (pb.x - pa.x), pa.y + t * (pb.y - pa.y))
    };
    // Segment from the edge where the boundary enters to where it leaves, so
    // that with outward normals outer rings run counter-clockwise.
    let mut next: HashMap<EdgeKey, (EdgeKey, Point)> = HashMap::with_capacity(triangles.len());
    for &t in triangles {
        let v = mesh.triangles[t as usize];
        for k in 0..3 {
            let (a, b, c) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
            // The lone vertex is `a` when b and c are on the other side.
            if above(a) != above(b) && above(a) != above(c) {
                let (from, to) = if above(a) { ((a, b), (c, a)) } else { ((c, a), (a, b)) };
                let start = edge_key(from.0, from.1);
                let end = edge_key(to.0, to.1);
                next.insert(start, (end, cut(from.0, from.1)));
                break;
            }
        }
    }
    let mut rings = Vec::new();
    while let Some(&start) = next.keys().next() {
        let mut points = Vec::new();
        let mut key = start;
        while let Some((end, p)) = next.remove(&key) {
            points.push(p);
            key = end;
            if key == start {
                break;
            }
        }
        if points.len() >= 3 {
            rings.push(Polygon::from_points_unchecked(points));
        }
    }
    Region::from_even_odd(&rings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_mesh::{Vec3, shapes};

    #[test]
    fn a_cube_cut_anywhere_is_its_square() {
        let cube = shapes::cuboid(Vec3::ZERO, Vec3::new(10.0, 20.0, 5.0));
        let regions = cross_sections(&cube, &[0.0, 0.025, 2.5, 4.999, 5.0, 6.0]);
        let areas: Vec<f64> = regions.iter().map(Region::area).collect();
        // A plane through a face counts the solid as above it: the bottom face
        // is not cut, the top one is.
        assert!(areas[0] < 1e-9, "{areas:?}");
        assert!((areas[1] - 200.0).abs() < 1e-6);
        assert!((areas[2] - 200.0).abs() < 1e-6);
        assert!((areas[3] - 200.0).abs() < 1e-6);
        assert!((areas[4] - 200.0).abs() < 1e-6, "{areas:?}");
        assert!(areas[5] < 1e-9, "above the top there is nothing: {areas:?}");
        assert!(regions[2].parts[0].outer.is_ccw());
    }

    #[test]
    fn a_sphere_shell_gives_an_annulus_with_its_hole() {
        let shell = shapes::sphere_shell(Vec3::ZERO, 10.0, 1.2, 48, 96);
        let r = &cross_sections(&shell, &[0.3])[0];
        assert_eq!(r.parts.len(), 1);
        assert_eq!(r.hole_count(), 1);
        let ideal = std::f64::consts::PI * ((100.0 - 0.09) - (8.8f64.powi(2) - 0.09));
        assert!((r.area() - ideal).abs() / ideal < 0.01, "{} vs {ideal}", r.area());
    }

    #[test]
    fn unsorted_heights_give_the_same_regions() {
        let t = shapes::t_shape(4.0, 12.0, 5.0, 2.0, 3.0);
        let sorted = cross_sections(&t, &[1.0, 6.0]);
        let reversed = cross_sections(&t, &[6.0, 1.0]);
        assert!((sorted[0].area() - 12.0).abs() < 1e-6);
        assert!((sorted[1].area() - 36.0).abs() < 1e-6);
        assert!((reversed[0].area() - sorted[1].area()).abs() < 1e-9);
    }
}
