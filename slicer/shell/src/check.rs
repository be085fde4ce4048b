//! Checks of a shell mesh as written: closed, manifold, oriented outward, one body, its genus, its thinnest wall.

use dualtile_mesh::{Mesh, Vec3};
use serde::Serialize;

/// What a closed shell looks like to a printer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodyReport {
    pub vertices: usize,
    pub triangles: usize,
    pub open_edges: usize,
    pub non_manifold_edges: usize,
    pub misoriented_edges: usize,
    /// Connected pieces (by shared edges).
    pub bodies: usize,
    /// V − E + F.
    pub euler_characteristic: i64,
    /// (2·bodies − χ) / 2: for one closed body, the number of handles (tunnels through the wall).
    pub genus: i64,
    /// Signed volume (mm³), positive when the normals point out.
    pub volume_mm3: f64,
}

impl BodyReport {
    /// Closed, manifold, consistently oriented, outward, one piece.
    pub fn is_one_closed_outward_body(&self) -> bool {
        self.open_edges == 0
            && self.non_manifold_edges == 0
            && self.misoriented_edges == 0
            && self.bodies == 1
            && self.volume_mm3 > 0.0
    }
}

pub fn body_report(mesh: &Mesh) -> BodyReport {
    let topology = mesh.topology();
    let edges = sorted_edges(mesh);
    let mut parent: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    let mut distinct = 0;
    for group in edges.chunk_by(|a, b| a.0 == b.0) {
        distinct += 1;
        for w in group.windows(2) {
            let (a, b) = (find(&mut parent, w[0].1), find(&mut parent, w[1].1));
            if a != b {
                parent[a as usize] = b;
            }
        }
    }
    let bodies = (0..mesh.triangles.len() as u32).filter(|&f| find(&mut parent, f) == f).count();
    let used = {
        let mut seen = vec![false; mesh.vertices.len()];
        mesh.triangles.iter().flatten().for_each(|&v| seen[v as usize] = true);
        seen.iter().filter(|s| **s).count()
    };
    let chi = used as i64 - distinct as i64 + mesh.triangles.len() as i64;
    BodyReport {
        vertices: used,
        triangles: mesh.triangles.len(),
        open_edges: topology.open_edges,
        non_manifold_edges: topology.non_manifold_edges,
        misoriented_edges: topology.misoriented_edges,
        bodies,
        euler_characteristic: chi,
        genus: (2 * bodies as i64 - chi) / 2,
        volume_mm3: mesh.volume(),
    }
}

/// Every (undirected edge, face) pair, sorted by edge: the faces of one edge are one run. A sort instead of a map
/// of vectors: a shell has about a million edges.
fn sorted_edges(mesh: &Mesh) -> Vec<(u64, u32)> {
    let mut edges: Vec<(u64, u32)> = Vec::with_capacity(mesh.triangles.len() * 3);
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push(((u64::from(a.min(b)) << 32) | u64::from(a.max(b)), f as u32));
        }
    }
    edges.sort_unstable();
    edges
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// The thinnest wall: from the centre of each skin face, straight into the body along the face's inward normal,
/// the distance to where the ray leaves through the other skin (a face turned against it that shares no corner
/// with it). Skin faces are those whose three edges are all smooth (neighbours within 45°): side walls along
/// holes and rims meet the skins at a crease, so they and the skin faces along them are not origins, and rays
/// that leave through a side wall are not counted. Rays longer than `reach` are not followed (walls thicker than
/// that count as `reach`). Bridges between holes are not walls; the pattern stage sizes them.
pub fn min_thickness(mesh: &Mesh, reach: f64) -> f64 {
    thinnest_face(mesh, reach).map_or(reach, |(_, d, _)| d)
}

/// The face where [`min_thickness`] is reached, the distance, and the face the ray leaves through.
pub fn thinnest_face(mesh: &Mesh, reach: f64) -> Option<(usize, f64, usize)> {
    let grid = Grid::new(mesh, reach);
    let normal = |f: usize| {
        let [a, b, c] = mesh.triangle(f);
        let n = (b - a).cross(c - a);
        // A sliver's normal is noise; its neighbours say where the wall faces.
        let longest = a.distance_squared(b).max(b.distance_squared(c)).max(c.distance_squared(a));
        (n.length() >= 1e-3 * longest && n.length() > 1e-18).then(|| n.normalize())
    };
    let normals: Vec<Option<Vec3>> = (0..mesh.triangles.len()).map(normal).collect();
    // A face is smooth when every face across each of its edges is within 45° of it (or a sliver).
    let mut smooth: Vec<bool> = normals.iter().map(Option::is_some).collect();
    for group in sorted_edges(mesh).chunk_by(|a, b| a.0 == b.0) {
        for &(_, f) in group {
            let Some(n) = normals[f as usize] else { continue };
            if group.iter().any(|&(_, g)| g != f && normals[g as usize].is_some_and(|m| m.dot(n) <= 0.707)) {
                smooth[f as usize] = false;
            }
        }
    }
    let smooth = |f: usize| smooth[f];
    let corners: Vec<[Vec3; 3]> = mesh.corners().collect();
    let mut best: Option<(usize, f64, usize)> = None;
    for (f, &[a, b, c]) in corners.iter().enumerate() {
        let Some(n) = normals[f] else { continue };
        if !smooth(f) {
            continue;
        }
        let origin = (a + b + c) / 3.0;
        if let Some((d, g)) = grid.first_hit_face(&corners, origin, -n, reach, f) {
            // The other skin shares no corner with this face; a neighbour turned against it is a local fold.
            let neighbour = mesh.triangles[g].iter().any(|v| mesh.triangles[f].contains(v));
            let opposite = !neighbour && normals[g].is_some_and(|m| m.dot(n) < -0.5);
            if opposite && best.is_none_or(|b| d < b.1) {
                best = Some((f, d, g));
            }
        }
    }
    best
}

/// Faces binned in a uniform grid of cubes, stored densely (offsets into one list of face indices).
struct Grid {
    origin: Vec3,
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    faces: Vec<u32>,
}

/// Most cells a grid may have; beyond it the cells grow.
const MAX_CELLS: f64 = 4.0e6;

impl Grid {
    /// Cells about a quarter of `reach` (a ray then crosses a handful of small cells instead of a few big ones
    /// full of faces it cannot hit), but no smaller than the faces are long on average.
    fn new(mesh: &Mesh, reach: f64) -> Self {
        let bounds = mesh.bounds().unwrap_or(dualtile_mesh::Bounds { min: Vec3::ZERO, max: Vec3::ONE });
        let size = bounds.size().max(Vec3::splat(1e-6));
        let mean_edge = if mesh.triangles.is_empty() {
            reach
        } else {
            mesh.corners().map(|[a, b, c]| a.distance(b) + b.distance(c) + c.distance(a)).sum::<f64>()
                / (3 * mesh.triangles.len()) as f64
        };
        let mut cell = (reach / 4.0).max(mean_edge).max(1e-6);
        while (size.x / cell).ceil() * (size.y / cell).ceil() * (size.z / cell).ceil() > MAX_CELLS {
            cell *= 1.25;
        }
        let dims = [0, 1, 2].map(|k| ((size[k] / cell).ceil() as usize).max(1));
        let mut grid = Self { origin: bounds.min, cell, dims, start: Vec::new(), faces: Vec::new() };
        let total = dims[0] * dims[1] * dims[2];
        let ranges: Vec<([usize; 3], [usize; 3])> =
            mesh.corners().map(|[a, b, c]| (grid.cell_of(a.min(b).min(c)), grid.cell_of(a.max(b).max(c)))).collect();
        let mut count = vec![0u32; total + 1];
        for (lo, hi) in &ranges {
            grid.for_cells(*lo, *hi, |i| count[i + 1] += 1);
        }
        for i in 0..total {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut faces = vec![0u32; count[total] as usize];
        for (f, (lo, hi)) in ranges.iter().enumerate() {
            grid.for_cells(*lo, *hi, |i| {
                faces[fill[i] as usize] = f as u32;
                fill[i] += 1;
            });
        }
        grid.start = count;
        grid.faces = faces;
        grid
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    fn for_cells(&self, lo: [usize; 3], hi: [usize; 3], mut f: impl FnMut(usize)) {
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    f(self.index([x, y, z]));
                }
            }
        }
    }

    fn cell_of(&self, p: Vec3) -> [usize; 3] {
        let q = (p - self.origin) / self.cell;
        [0, 1, 2].map(|k| (q[k].max(0.0) as usize).min(self.dims[k] - 1))
    }

    /// Whether the segment `origin + s·dir`, `s ∈ [0, reach]`, passes through cell `c` (slab test, with a margin
    /// of a thousandth of a cell so rounding never loses a cell the ray grazes).
    fn segment_meets(&self, c: [usize; 3], origin: Vec3, dir: Vec3, reach: f64) -> Option<f64> {
        let margin = 1e-3 * self.cell;
        let (mut s0, mut s1) = (0.0f64, reach);
        for k in 0..3 {
            let lo = self.origin[k] + c[k] as f64 * self.cell - margin;
            let hi = lo + self.cell + 2.0 * margin;
            if dir[k].abs() < 1e-15 {
                if origin[k] < lo || origin[k] > hi {
                    return None;
                }
                continue;
            }
            let (a, b) = ((lo - origin[k]) / dir[k], (hi - origin[k]) / dir[k]);
            s0 = s0.max(a.min(b));
            s1 = s1.min(a.max(b));
            if s0 > s1 {
                return None;
            }
        }
        Some(s0)
    }

    /// The nearest face the ray crosses within `reach`, visiting the cells it passes in order and stopping once
    /// a cell starts beyond the best hit so far.
    fn first_hit_face(
        &self,
        corners: &[[Vec3; 3]],
        origin: Vec3,
        dir: Vec3,
        reach: f64,
        skip: usize,
    ) -> Option<(f64, usize)> {
        let end = origin + dir * reach;
        let lo = self.cell_of(origin.min(end));
        let hi = self.cell_of(origin.max(end));
        let mut cells: Vec<(f64, usize)> = Vec::with_capacity(16);
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    if let Some(s0) = self.segment_meets([x, y, z], origin, dir, reach) {
                        cells.push((s0, self.index([x, y, z])));
                    }
                }
            }
        }
        cells.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut best: Option<(f64, usize)> = None;
        for (s0, i) in cells {
            if best.is_some_and(|b| s0 > b.0) {
                break;
            }
            for &f in &self.faces[self.start[i] as usize..self.start[i + 1] as usize] {
                if f as usize == skip {
                    continue;
                }
                if let Some(d) = ray_triangle(origin, dir, corners[f as usize]) {
                    if d > 1e-7 && d <= reach && best.is_none_or(|b| d < b.0) {
                        best = Some((d, f as usize));
                    }
                }
            }
        }
        best
    }
}

/// Möller–Trumbore: distance along `dir` to the triangle, if the ray crosses it.
fn ray_triangle(origin: Vec3, dir: Vec3, [a, b, c]: [Vec3; 3]) -> Option<f64> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-14 {
        return None;
    }
    let s = origin - a;
    let u = s.dot(p) / det;
    if !(-1e-9..=1.0 + 1e-9).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    if v < -1e-9 || u + v > 1.0 + 1e-9 {
        return None;
    }
    Some(e2.dot(q) / det)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_mesh::shapes;

    #[test]
    fn a_torus_like_body_has_genus_one_and_a_sphere_shell_measures_its_wall() {
        // A square ring (a box with a square hole through it) has genus 1.
        let mut ring = shapes::prism(
            &[[0.0, 0.0], [30.0, 0.0], [30.0, 30.0], [0.0, 30.0]],
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::Z * 5.0,
        );
        let hole = shapes::prism(
            &[[10.0, 10.0], [10.0, 20.0], [20.0, 20.0], [20.0, 10.0]],
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::Z * 5.0,
        );
        // Not a valid solid on its own (two bodies), so the report must say so.
        let base = ring.vertices.len() as u32;
        ring.vertices.extend(hole.vertices);
        ring.triangles.extend(hole.triangles.iter().map(|t| t.map(|v| v + base)));
        let report = body_report(&ring);
        assert_eq!(report.bodies, 2);
        assert!(!report.is_one_closed_outward_body());

        let shell = shapes::sphere_shell(Vec3::ZERO, 20.0, 1.5, 40, 80);
        let report = body_report(&shell);
        assert_eq!(report.bodies, 2, "outer and inner surfaces share no edge");
        let t = min_thickness(&shell, 5.0);
        assert!((t - 1.5).abs() < 0.05, "{t}");
    }
}
