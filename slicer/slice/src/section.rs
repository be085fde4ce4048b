//! One plane through a mesh: triangle–plane segments chained into closed rings.
//!
//! A vertex is above the plane when `z > plane` and below otherwise, so every
//! triangle that straddles the plane gives exactly one segment, from one
//! crossed edge to another. Segments meet at crossed edges, named by their two
//! vertex indices, so chaining is exact on a welded mesh whatever the
//! floating-point positions; flipped triangles do not matter because chaining
//! ignores direction. What a mesh with holes leaves open is closed when the gap
//! is below [`SliceOptions::close_gaps_mm`](crate::SliceOptions), and reported otherwise.
use std::collections::HashMap;

use dualtile_geom::{Point, Polygon};
use dualtile_mesh::Mesh;

/// What chaining one plane found beyond clean closed rings.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SectionReport {
    /// Open chains closed across a gap below the tolerance.
    pub gaps_closed: usize,
    /// Open chains left open (dropped), and their total length.
    pub open_chains: usize,
    pub open_length_mm: f64,
    /// Rings too small to enclose area (dropped).
    pub degenerate_rings: usize,
}

impl SectionReport {
    pub fn add(&mut self, other: &Self) {
        self.gaps_closed += other.gaps_closed;
        self.open_chains += other.open_chains;
        self.open_length_mm += other.open_length_mm;
        self.degenerate_rings += other.degenerate_rings;
    }
}

type EdgeKey = (u32, u32);

struct Segment {
    ends: [EdgeKey; 2],
    points: [Point; 2],
}

/// Rings where the plane `z` cuts the given triangles of `mesh`.
pub fn section(mesh: &Mesh, triangles: &[u32], z: f64, close_gaps_mm: f64) -> (Vec<Polygon>, SectionReport) {
    let mut segments = Vec::with_capacity(triangles.len());
    for &t in triangles {
        let tri = mesh.triangles[t as usize];
        let above = tri.map(|v| mesh.vertices[v as usize].z > z);
        if above[0] == above[1] && above[1] == above[2] {
            continue;
        }
        let mut ends = [(0, 0); 2];
        let mut points = [Point::ZERO; 2];
        let mut k = 0;
        for e in 0..3 {
            let (i, j) = (tri[e], tri[(e + 1) % 3]);
            if above[e] != above[(e + 1) % 3] && k < 2 {
                ends[k] = (i.min(j), i.max(j));
                points[k] = crossing(mesh, i.min(j), i.max(j), z);
                k += 1;
            }
        }
        segments.push(Segment { ends, points });
    }
    chain(&segments, close_gaps_mm)
}

/// Where edge (i, j) crosses the plane; computed from the ordered pair so both
/// triangles sharing the edge get the same point.
fn crossing(mesh: &Mesh, i: u32, j: u32, z: f64) -> Point {
    let (a, b) = (mesh.vertices[i as usize], mesh.vertices[j as usize]);
    let t = ((z - a.z) / (b.z - a.z)).clamp(0.0, 1.0);
    let p = a.lerp(b, t);
    Point::new(p.x, p.y)
}

fn chain(segments: &[Segment], close_gaps_mm: f64) -> (Vec<Polygon>, SectionReport) {
    let mut report = SectionReport::default();
    let mut at: HashMap<EdgeKey, Vec<usize>> = HashMap::with_capacity(segments.len() * 2);
    for (i, s) in segments.iter().enumerate() {
        for e in s.ends {
            at.entry(e).or_default().push(i);
        }
    }
    let mut used = vec![false; segments.len()];
    let mut rings: Vec<Vec<Point>> = Vec::new();
    let mut open: Vec<Vec<Point>> = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let first_key = segments[start].ends[0];
        let mut points = vec![segments[start].points[0], segments[start].points[1]];
        let mut key = segments[start].ends[1];
        let mut closed = false;
        // Walk forward; if the chain dead-ends, walk backward from its start too.
        loop {
            if key == first_key {
                closed = true;
                break;
            }
            let Some(next) = at.get(&key).and_then(|list| list.iter().copied().find(|&n| !used[n])) else { break };
            used[next] = true;
            let s = &segments[next];
            let (far_key, far_point) =
                if s.ends[0] == key { (s.ends[1], s.points[1]) } else { (s.ends[0], s.points[0]) };
            points.push(far_point);
            key = far_key;
        }
        if closed {
            points.pop();
            rings.push(points);
            continue;
        }
        let mut back_key = first_key;
        while let Some(next) = at.get(&back_key).and_then(|list| list.iter().copied().find(|&n| !used[n])) {
            used[next] = true;
            let s = &segments[next];
            let (far_key, far_point) =
                if s.ends[0] == back_key { (s.ends[1], s.points[1]) } else { (s.ends[0], s.points[0]) };
            points.insert(0, far_point);
            back_key = far_key;
        }
        open.push(points);
    }
    close_open_chains(&mut rings, open, close_gaps_mm, &mut report);
    let mut polygons = Vec::with_capacity(rings.len());
    for ring in rings {
        match Polygon::new(ring) {
            Ok(p) => polygons.push(p.cleaned()),
            Err(_) => report.degenerate_rings += 1,
        }
    }
    (polygons, report)
}

/// Joins open chains end to start across the smallest gaps below the
/// tolerance until none can be joined; chains whose two ends then meet become rings.
fn close_open_chains(rings: &mut Vec<Vec<Point>>, mut open: Vec<Vec<Point>>, tol: f64, report: &mut SectionReport) {
    loop {
        let mut joined = false;
        let mut i = 0;
        while i < open.len() {
            let end = *open[i].last().expect("chains have points");
            let start = open[i][0];
            if end.distance(start) <= tol && open[i].len() >= 3 {
                let ring = open.swap_remove(i);
                rings.push(ring);
                report.gaps_closed += 1;
                joined = true;
                continue;
            }
            // The nearest other chain end or start within tolerance.
            let mut best: Option<(f64, usize, bool)> = None;
            for (j, other) in open.iter().enumerate() {
                if j == i {
                    continue;
                }
                for (reversed, p) in [(false, other[0]), (true, *other.last().expect("chains have points"))] {
                    let d = end.distance(p);
                    if d <= tol && best.is_none_or(|b| d < b.0) {
                        best = Some((d, j, reversed));
                    }
                }
            }
            if let Some((_, j, reversed)) = best {
                let (lo, hi) = (i.min(j), i.max(j));
                let b = open.swap_remove(hi);
                let a = open.swap_remove(lo);
                let (mut mine, mut other) = if i == lo { (a, b) } else { (b, a) };
                if reversed {
                    other.reverse();
                }
                mine.extend(other);
                open.push(mine);
                report.gaps_closed += 1;
                joined = true;
                continue;
            }
            i += 1;
        }
        if !joined {
            break;
        }
    }
    for chain in open {
        report.open_chains += 1;
        report.open_length_mm += chain.windows(2).map(|w| w[0].distance(w[1])).sum::<f64>();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_mesh::{Vec3, shapes};

    fn all(mesh: &Mesh) -> Vec<u32> {
        (0..mesh.triangles.len() as u32).collect()
    }

    #[test]
    fn cube_section_is_one_square() {
        let cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(10.0));
        let (rings, report) = section(&cube, &all(&cube), 5.0, 0.1);
        assert_eq!(rings.len(), 1);
        assert!((rings[0].area() - 100.0).abs() < 1e-9);
        assert_eq!(report, SectionReport::default());
    }

    #[test]
    fn plane_through_vertices_still_closes() {
        let cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(10.0));
        let (rings, _) = section(&cube, &all(&cube), 0.0, 0.1);
        // z = 0 vertices count as below, so the side faces straddle the plane
        // and the section is the bottom outline.
        assert_eq!(rings.len(), 1);
        assert!((rings[0].area() - 100.0).abs() < 1e-9);
        let (rings, _) = section(&cube, &all(&cube), 10.0, 0.1);
        assert!(rings.is_empty(), "nothing is above the top");
        let shell = shapes::sphere_shell(Vec3::ZERO, 10.0, 1.2, 20, 40);
        // Exactly through a latitude ring of vertices.
        // Exactly through the equator ring of the outer sphere's vertices.
        let z = shell.vertices[1 + 9 * 40].z;
        let (rings, report) = section(&shell, &all(&shell), z, 0.0);
        assert_eq!(rings.len(), 2, "{report:?}");
    }

    #[test]
    fn a_missing_triangle_leaves_a_gap_that_is_closed() {
        let mut cyl = shapes::cylinder(Vec3::ZERO, 5.0, 10.0, 64);
        // Remove one side triangle: the section has a gap of one edge (< 0.5 mm).
        let side = cyl.triangles.iter().position(|t| {
            let zs: Vec<f64> = t.iter().map(|&v| cyl.vertices[v as usize].z).collect();
            zs.contains(&0.0) && zs.contains(&10.0)
        });
        cyl.triangles.remove(side.unwrap());
        let (rings, report) = section(&cyl, &all(&cyl), 5.0, 1.0);
        assert_eq!(rings.len(), 1);
        assert_eq!(report.gaps_closed, 1);
        let (rings, report) = section(&cyl, &all(&cyl), 5.0, 0.01);
        assert!(rings.is_empty());
        assert_eq!(report.open_chains, 1);
    }
}
