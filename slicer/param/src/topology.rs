//! Half-edges, boundary loops and cutting a mesh open along seam edges.
//!
//! Half-edge `3f + k` runs from corner `k` to corner `k + 1` of triangle `f`.
use std::collections::{HashMap, HashSet};

use dualtile_mesh::Mesh;

pub(crate) const NONE: u32 = u32::MAX;

/// An undirected edge as (low, high) vertex indices.
pub(crate) fn edge_key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// The opposite half-edge of each half-edge, or [`NONE`] on the boundary. Assumes an oriented manifold: the twin
/// of a → b is b → a.
pub(crate) fn twins(mesh: &Mesh) -> Vec<u32> {
    let mut by_edge: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.triangles.len() * 3);
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            by_edge.insert((t[k], t[(k + 1) % 3]), (3 * f + k) as u32);
        }
    }
    let mut twin = vec![NONE; mesh.triangles.len() * 3];
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            if let Some(&h) = by_edge.get(&(t[(k + 1) % 3], t[k])) {
                twin[3 * f + k] = h;
            }
        }
    }
    twin
}

/// Union-find with path halving.
pub(crate) struct UnionFind(Vec<u32>);

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        Self((0..n as u32).collect())
    }

    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let up = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = up;
            x = up;
        }
        x
    }

    pub(crate) fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra as usize] = rb;
        }
    }
}

/// A mesh cut open, with the input index of each of its vertices.
#[derive(Debug, Clone)]
pub(crate) struct Disk {
    pub(crate) mesh: Mesh,
    pub(crate) origin: Vec<u32>,
}

/// Cuts `mesh` along `seam` (undirected edges by [`edge_key`]): triangle corners around a vertex stay one vertex
/// while they are joined across non-seam edges, so a vertex splits into one copy per wedge between seam edges.
/// With no seam this only drops unused vertices, and splits vertices where sheets touch at a point.
pub(crate) fn cut(mesh: &Mesh, seam: &HashSet<(u32, u32)>) -> Disk {
    let twin = twins(mesh);
    let n = mesh.triangles.len() * 3;
    let mut corners = UnionFind::new(n);
    for (h, &g) in twin.iter().enumerate() {
        if g == NONE || (h as u32) > g {
            continue;
        }
        let (f, k) = (h / 3, h % 3);
        let t = mesh.triangles[f];
        if seam.contains(&edge_key(t[k], t[(k + 1) % 3])) {
            continue;
        }
        let (gf, gk) = (g as usize / 3, g as usize % 3);
        // h runs a → b in f, g runs b → a in gf.
        corners.union((3 * f + k) as u32, (3 * gf + (gk + 1) % 3) as u32);
        corners.union((3 * f + (k + 1) % 3) as u32, (3 * gf + gk) as u32);
    }
    let mut new_index = vec![NONE; n];
    let mut vertices = Vec::new();
    let mut origin = Vec::new();
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    for (f, t) in mesh.triangles.iter().enumerate() {
        let mut out = [0u32; 3];
        for k in 0..3 {
            let root = corners.find((3 * f + k) as u32) as usize;
            if new_index[root] == NONE {
                new_index[root] = vertices.len() as u32;
                vertices.push(mesh.vertices[t[k] as usize]);
                origin.push(t[k]);
            }
            out[k] = new_index[root];
        }
        triangles.push(out);
    }
    Disk { mesh: Mesh { vertices, triangles }, origin }
}

/// Every boundary loop as vertices in the order the triangles run along them (counter-clockwise around the
/// surface). Assumes no vertex starts two boundary half-edges (no touching sheets; [`cut`] splits those).
pub(crate) fn boundary_loops(mesh: &Mesh) -> Vec<Vec<u32>> {
    let twin = twins(mesh);
    let mut next: HashMap<u32, u32> = HashMap::new();
    for (h, &g) in twin.iter().enumerate() {
        if g == NONE {
            let t = mesh.triangles[h / 3];
            next.insert(t[h % 3], t[(h % 3 + 1) % 3]);
        }
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut seen = HashSet::new();
    let mut loops = Vec::new();
    for s in starts {
        if seen.contains(&s) {
            continue;
        }
        let mut lp = Vec::new();
        let mut v = s;
        while seen.insert(v) {
            lp.push(v);
            match next.get(&v) {
                Some(&w) => v = w,
                None => break,
            }
        }
        loops.push(lp);
    }
    loops
}

/// The one boundary loop of a disk.
pub(crate) fn boundary_loop(mesh: &Mesh) -> Vec<u32> {
    boundary_loops(mesh).into_iter().max_by_key(Vec::len).unwrap_or_default()
}

/// Number of edge-connected parts.
pub(crate) fn components(mesh: &Mesh) -> usize {
    let twin = twins(mesh);
    let mut faces = UnionFind::new(mesh.triangles.len());
    for (h, &g) in twin.iter().enumerate() {
        if g != NONE {
            faces.union((h / 3) as u32, g / 3);
        }
    }
    let mut roots = HashSet::new();
    for f in 0..mesh.triangles.len() as u32 {
        roots.insert(faces.find(f));
    }
    roots.len()
}

/// Undirected edges and, per vertex, its neighbours.
pub(crate) fn neighbours(mesh: &Mesh) -> Vec<Vec<u32>> {
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); mesh.vertices.len()];
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            adj[a as usize].push(b);
            adj[b as usize].push(a);
        }
    }
    for list in &mut adj {
        list.sort_unstable();
        list.dedup();
    }
    adj
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_mesh::{Vec3, shapes};

    #[test]
    fn cutting_a_closed_box_along_a_path_opens_one_loop() {
        let cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(1.0));
        assert!(boundary_loops(&cube).is_empty());
        // A path of two edges 0 - 1 - 3 along the bottom face's border.
        let seam: HashSet<_> = [edge_key(0, 1), edge_key(1, 3)].into_iter().collect();
        let disk = cut(&cube, &seam);
        // Vertex 1 is inside the path: two copies; the ends stay single.
        assert_eq!(disk.mesh.vertices.len(), 9);
        let loops = boundary_loops(&disk.mesh);
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 4);
        assert_eq!(components(&disk.mesh), 1);
    }
}
