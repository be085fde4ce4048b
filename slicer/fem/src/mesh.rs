//! The solid the FEM analyses: a conforming linear tetrahedral mesh, its boundary and its element quality.
use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use crate::element::{barycentric_gradients, cross, dot, norm, signed_volume, sub};
use crate::error::MeshError;

/// A tetrahedral mesh in millimetres. Tetrahedra are positively oriented after [`TetMesh::new`].
///
/// `outer` and `inner` optionally flag nodes on a shell's outer and inner sheets (as the extrusion of a mid-surface
/// knows them); when `outer` is empty every boundary face counts as outer surface for loads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TetMesh {
    pub nodes: Vec<[f64; 3]>,
    pub tets: Vec<[u32; 4]>,
    #[serde(default)]
    pub outer: Vec<bool>,
    #[serde(default)]
    pub inner: Vec<bool>,
}

/// A boundary triangle, oriented with its normal pointing out of the solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryFace {
    pub nodes: [u32; 3],
    pub tet: u32,
}

/// Shape quality of the elements. The radius ratio is `3 r_in / r_circ` (1 for the regular tetrahedron, 0 for a
/// flat one); dihedral angles are in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QualityReport {
    pub tets: usize,
    pub min_radius_ratio: f64,
    pub mean_radius_ratio: f64,
    pub min_dihedral_deg: f64,
    pub max_dihedral_deg: f64,
    pub mean_min_dihedral_deg: f64,
    /// Elements with radius ratio below 0.1, the usual threshold for a sliver.
    pub slivers: usize,
}

/// Local faces of a tetrahedron, each listed so that its normal points away from the fourth (opposite) vertex
/// for a positively oriented tetrahedron.
pub(crate) const FACES: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

impl TetMesh {
    /// Checks indices, coordinates and volumes, and orients every tetrahedron positively.
    pub fn new(nodes: Vec<[f64; 3]>, mut tets: Vec<[u32; 4]>) -> Result<Self, MeshError> {
        if tets.is_empty() {
            return Err(MeshError::Empty);
        }
        if let Some(i) = nodes.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
            return Err(MeshError::NonFiniteNode { node: i });
        }
        let n = nodes.len();
        let scale = bbox_diagonal(&nodes);
        // A tetrahedron whose volume is below this fraction of diag^3 is degenerate at f64 precision.
        let min_volume = crate::tolerance::DEGENERATE_VOLUME_REL * scale.powi(3);
        for (t, tet) in tets.iter_mut().enumerate() {
            if let Some(&bad) = tet.iter().find(|&&v| v as usize >= n) {
                return Err(MeshError::NodeIndex { tet: t, node: bad as usize, nodes: n });
            }
            let p = tet.map(|v| nodes[v as usize]);
            let v = signed_volume(p[0], p[1], p[2], p[3]);
            if v.abs() <= min_volume {
                return Err(MeshError::Degenerate { tet: t, volume: v });
            }
            if v < 0.0 {
                tet.swap(2, 3);
            }
        }
        Ok(Self { nodes, tets, outer: Vec::new(), inner: Vec::new() })
    }

    /// Attaches outer/inner sheet flags (one per node).
    pub fn with_sheets(mut self, outer: Vec<bool>, inner: Vec<bool>) -> Result<Self, MeshError> {
        let n = self.nodes.len();
        if outer.len() != n || inner.len() != n {
            return Err(MeshError::SheetFlags { nodes: n, outer: outer.len(), inner: inner.len() });
        }
        self.outer = outer;
        self.inner = inner;
        Ok(self)
    }

    pub fn tet_points(&self, t: usize) -> [[f64; 3]; 4] {
        self.tets[t].map(|v| self.nodes[v as usize])
    }

    pub fn volume(&self) -> f64 {
        (0..self.tets.len())
            .map(|t| {
                let p = self.tet_points(t);
                signed_volume(p[0], p[1], p[2], p[3])
            })
            .sum()
    }

    pub fn bbox(&self) -> ([f64; 3], [f64; 3]) {
        bbox(&self.nodes)
    }

    pub fn bbox_diagonal(&self) -> f64 {
        bbox_diagonal(&self.nodes)
    }

    /// Faces that belong to exactly one tetrahedron, oriented outward. Faces shared by more than two
    /// tetrahedra make the mesh non-conforming and are reported by [`TetMesh::check_watertight`].
    pub fn boundary_faces(&self) -> Vec<BoundaryFace> {
        let mut seen: HashMap<[u32; 3], (u32, u32, [u32; 3])> = HashMap::with_capacity(self.tets.len() * 2);
        for (t, tet) in self.tets.iter().enumerate() {
            for f in FACES {
                let face = f.map(|i| tet[i]);
                let mut key = face;
                key.sort_unstable();
                seen.entry(key).and_modify(|e| e.0 += 1).or_insert((1, t as u32, face));
            }
        }
        let mut faces: Vec<BoundaryFace> =
            seen.into_values().filter(|e| e.0 == 1).map(|(_, tet, nodes)| BoundaryFace { nodes, tet }).collect();
        // HashMap order is random: sort so outputs (VTU, loads) are reproducible.
        faces.sort_unstable_by_key(|f| (f.tet, f.nodes));
        faces
    }

    /// A watertight solid: every face is shared by at most two tetrahedra and every boundary edge by exactly two
    /// boundary faces with opposite orientation (a closed, consistently oriented surface).
    pub fn check_watertight(&self) -> Result<(), MeshError> {
        let mut count: HashMap<[u32; 3], u32> = HashMap::with_capacity(self.tets.len() * 2);
        for tet in &self.tets {
            for f in FACES {
                let mut key = f.map(|i| tet[i]);
                key.sort_unstable();
                *count.entry(key).or_insert(0) += 1;
            }
        }
        if let Some((face, c)) = count.iter().find(|(_, c)| **c > 2) {
            return Err(MeshError::NonManifoldFace { nodes: *face, tets: *c as usize });
        }
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for f in self.boundary_faces() {
            for k in 0..3 {
                let (a, b) = (f.nodes[k], f.nodes[(k + 1) % 3]);
                // +1 for a->b, -1 for b->a: a closed oriented surface sums to zero on every edge and uses it twice.
                let (key, s) = if a < b { ((a, b), 1) } else { ((b, a), -1) };
                *edges.entry(key).or_insert(0) += s * 4 + 1;
            }
        }
        if let Some((e, _)) = edges.iter().find(|(_, v)| **v != 2) {
            return Err(MeshError::OpenBoundary { edge: [e.0, e.1] });
        }
        Ok(())
    }

    /// Element quality statistics.
    pub fn quality(&self) -> QualityReport {
        let mut r = QualityReport {
            tets: self.tets.len(),
            min_radius_ratio: f64::INFINITY,
            mean_radius_ratio: 0.0,
            min_dihedral_deg: f64::INFINITY,
            max_dihedral_deg: 0.0,
            mean_min_dihedral_deg: 0.0,
            slivers: 0,
        };
        for t in 0..self.tets.len() {
            let p = self.tet_points(t);
            let rr = radius_ratio(&p);
            let (dmin, dmax) = dihedral_range_deg(&p);
            r.min_radius_ratio = r.min_radius_ratio.min(rr);
            r.mean_radius_ratio += rr;
            r.min_dihedral_deg = r.min_dihedral_deg.min(dmin);
            r.max_dihedral_deg = r.max_dihedral_deg.max(dmax);
            r.mean_min_dihedral_deg += dmin;
            if rr < 0.1 {
                r.slivers += 1;
            }
        }
        let n = self.tets.len().max(1) as f64;
        r.mean_radius_ratio /= n;
        r.mean_min_dihedral_deg /= n;
        r
    }

    /// Connected components of the node graph (nodes used by no tetrahedron get their own component).
    pub fn components(&self) -> (Vec<u32>, usize) {
        fn find(p: &mut [u32], mut x: u32) -> u32 {
            while p[x as usize] != x {
                p[x as usize] = p[p[x as usize] as usize];
                x = p[x as usize];
            }
            x
        }
        let mut parent: Vec<u32> = (0..self.nodes.len() as u32).collect();
        for tet in &self.tets {
            for &v in &tet[1..] {
                let a = find(&mut parent, tet[0]);
                let b = find(&mut parent, v);
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        let mut label = vec![u32::MAX; self.nodes.len()];
        let mut next = 0;
        let mut out = vec![0; self.nodes.len()];
        for i in 0..self.nodes.len() {
            let r = find(&mut parent, i as u32) as usize;
            if label[r] == u32::MAX {
                label[r] = next;
                next += 1;
            }
            out[i] = label[r];
        }
        (out, next as usize)
    }
}

pub(crate) fn bbox(nodes: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in nodes {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

pub(crate) fn bbox_diagonal(nodes: &[[f64; 3]]) -> f64 {
    if nodes.is_empty() {
        return 0.0;
    }
    let (lo, hi) = bbox(nodes);
    norm(sub(hi, lo))
}

fn triangle_area(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    0.5 * norm(cross(sub(b, a), sub(c, a)))
}

fn radius_ratio(p: &[[f64; 3]; 4]) -> f64 {
    let v = signed_volume(p[0], p[1], p[2], p[3]).abs();
    let area: f64 = FACES.iter().map(|f| triangle_area(p[f[0]], p[f[1]], p[f[2]])).sum();
    let r_in = 3.0 * v / area;
    // Circumradius: |a|^2 (b x c) + |b|^2 (c x a) + |c|^2 (a x b) over 12 V, with edges from p0.
    let a = sub(p[1], p[0]);
    let b = sub(p[2], p[0]);
    let c = sub(p[3], p[0]);
    let num = crate::element::add(
        crate::element::add(
            crate::element::scale(cross(b, c), dot(a, a)),
            crate::element::scale(cross(c, a), dot(b, b)),
        ),
        crate::element::scale(cross(a, b), dot(c, c)),
    );
    let r_circ = norm(num) / (12.0 * v);
    (3.0 * r_in / r_circ).min(1.0)
}

fn dihedral_range_deg(p: &[[f64; 3]; 4]) -> (f64, f64) {
    let Some((g, _)) = barycentric_gradients(p) else {
        return (0.0, 180.0);
    };
    // The gradient of L_i is normal to face i, pointing inward; the dihedral angle on edge (i, j) is
    // pi minus the angle between the two inward normals.
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    for i in 0..4 {
        for j in i + 1..4 {
            let c = -dot(g[i], g[j]) / (norm(g[i]) * norm(g[j]));
            let ang = c.clamp(-1.0, 1.0).acos().to_degrees();
            lo = lo.min(ang);
            hi = hi.max(ang);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::box_mesh;

    #[test]
    fn regular_tetrahedron_has_ideal_quality() {
        let s = 1.0 / 2f64.sqrt();
        let nodes = vec![[1.0, 0.0, -s], [-1.0, 0.0, -s], [0.0, 1.0, s], [0.0, -1.0, s]];
        let m = TetMesh::new(nodes, vec![[0, 1, 2, 3]]).unwrap();
        let q = m.quality();
        assert!((q.min_radius_ratio - 1.0).abs() < 1e-9, "{q:?}");
        assert!((q.min_dihedral_deg - 70.528_779).abs() < 1e-4, "{q:?}");
    }

    #[test]
    fn rejects_bad_indices_and_flat_elements() {
        let nodes = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(matches!(TetMesh::new(nodes.clone(), vec![[0, 1, 2, 7]]), Err(MeshError::NodeIndex { .. })));
        let flat = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
        assert!(matches!(TetMesh::new(flat, vec![[0, 1, 2, 3]]), Err(MeshError::Degenerate { .. })));
        assert!(matches!(TetMesh::new(nodes, vec![]), Err(MeshError::Empty)));
    }

    #[test]
    fn box_mesh_is_watertight_with_the_right_volume_and_boundary() {
        let m = box_mesh([0.0; 3], [3.0, 2.0, 1.0], [3, 2, 2]);
        assert!((m.volume() - 6.0).abs() < 1e-12);
        m.check_watertight().unwrap();
        let area: f64 = m
            .boundary_faces()
            .iter()
            .map(|f| {
                let p = f.nodes.map(|v| m.nodes[v as usize]);
                triangle_area(p[0], p[1], p[2])
            })
            .sum();
        assert!((area - 2.0 * (6.0 + 3.0 + 2.0)).abs() < 1e-12);
        // Removing one tetrahedron from a corner keeps it closed; a mesh missing a face neighbour's face is not.
        let mut open = m.clone();
        open.tets.swap_remove(0);
        open.check_watertight().unwrap();
        let q = m.quality();
        assert!(q.min_radius_ratio > 0.3 && q.slivers == 0, "{q:?}");
    }

    #[test]
    fn duplicated_element_is_not_watertight() {
        let mut m = box_mesh([0.0; 3], [1.0; 3], [1, 1, 1]);
        let t = m.tets[0];
        m.tets.push(t);
        assert!(matches!(m.check_watertight(), Err(MeshError::NonManifoldFace { .. })));
    }
}
