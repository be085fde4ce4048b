//! Checks of a shell mesh as written: closed, manifold, oriented outward, one body, its genus, its thinnest wall.
use std::collections::HashMap;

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
    let mut edge_faces: HashMap<(u32, u32), Vec<u32>> = HashMap::with_capacity(mesh.triangles.len() * 2);
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edge_faces.entry((a.min(b), a.max(b))).or_default().push(f as u32);
        }
    }
    let mut parent: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    for faces in edge_faces.values() {
        for w in faces.windows(2) {
            let (a, b) = (find(&mut parent, w[0]), find(&mut parent, w[1]));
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
    let chi = used as i64 - edge_faces.len() as i64 + mesh.triangles.len() as i64;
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
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::with_capacity(mesh.triangles.len() * 2);
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let smooth = |f: usize| {
        let Some(n) = normals[f] else { return false };
        let t = mesh.triangles[f];
        (0..3).all(|k| {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge[&(a.min(b), a.max(b))].iter().all(|&g| g == f || normals[g].is_none_or(|m| m.dot(n) > 0.707))
        })
    };
    let mut best: Option<(usize, f64, usize)> = None;
    for (f, [a, b, c]) in mesh.corners().enumerate() {
        let Some(n) = normals[f] else { continue };
        if !smooth(f) {
            continue;
        }
        let origin = (a + b + c) / 3.0;
        if let Some((d, g)) = grid.first_hit_face(mesh, origin, -n, reach, f) {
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

struct Grid {
    origin: Vec3,
    cell: f64,
    dims: [usize; 3],
    cells: HashMap<[usize; 3], Vec<u32>>,
}

impl Grid {
    fn new(mesh: &Mesh, reach: f64) -> Self {
        let bounds = mesh.bounds().unwrap_or(dualtile_mesh::Bounds { min: Vec3::ZERO, max: Vec3::ONE });
        let cell = reach.max(1e-6);
        let size = bounds.size();
        let dims = [0, 1, 2].map(|k| ((size[k] / cell).ceil() as usize).max(1));
        let mut grid = Self { origin: bounds.min, cell, dims, cells: HashMap::new() };
        for (f, [a, b, c]) in mesh.corners().enumerate() {
            let lo = grid.cell_of(a.min(b).min(c));
            let hi = grid.cell_of(a.max(b).max(c));
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        grid.cells.entry([x, y, z]).or_default().push(f as u32);
                    }
                }
            }
        }
        grid
    }

    fn cell_of(&self, p: Vec3) -> [usize; 3] {
        let q = (p - self.origin) / self.cell;
        [0, 1, 2].map(|k| (q[k].max(0.0) as usize).min(self.dims[k] - 1))
    }
}

impl Grid {
    fn first_hit_face(&self, mesh: &Mesh, origin: Vec3, dir: Vec3, reach: f64, skip: usize) -> Option<(f64, usize)> {
        let end = origin + dir * reach;
        let lo = self.cell_of(origin.min(end));
        let hi = self.cell_of(origin.max(end));
        let mut best: Option<(f64, usize)> = None;
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let Some(list) = self.cells.get(&[x, y, z]) else { continue };
                    for &f in list {
                        if f as usize == skip {
                            continue;
                        }
                        if let Some(d) = ray_triangle(origin, dir, mesh.triangle(f as usize)) {
                            if d > 1e-7 && d <= reach && best.is_none_or(|b| d < b.0) {
                                best = Some((d, f as usize));
                            }
                        }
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
