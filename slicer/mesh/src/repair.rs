//! Welding, clean-up and a topology report: what real STL files need before slicing.
use std::collections::HashMap;

use crate::{Mesh, Vec3};

/// What [`Mesh::clean`] removed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Cleanup {
    pub merged_vertices: usize,
    pub degenerate_triangles: usize,
    pub duplicate_triangles: usize,
    pub unused_vertices: usize,
}

/// Edge statistics of a mesh. A closed, orientable 2-manifold has no open,
/// non-manifold or misoriented edges.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TopologyReport {
    pub edges: usize,
    /// Edges used by one triangle only: holes in the surface.
    pub open_edges: usize,
    /// Edges shared by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges whose two triangles run along them in the same direction (flipped normals).
    pub misoriented_edges: usize,
}

impl TopologyReport {
    pub fn is_closed_manifold(&self) -> bool {
        self.open_edges == 0 && self.non_manifold_edges == 0 && self.misoriented_edges == 0
    }
}

/// Triangles whose area is below this (mm²) carry no surface.
pub const DEGENERATE_AREA_MM2: f64 = 1.0e-12;

impl Mesh {
    /// Merges vertices closer than `tolerance_mm` (exactly equal ones when 0)
    /// and returns how many were merged. Triangles are re-indexed; unused
    /// vertices are dropped.
    pub fn weld(&mut self, tolerance_mm: f64) -> usize {
        let before = self.vertices.len();
        let mut remap = vec![0u32; self.vertices.len()];
        let mut kept: Vec<Vec3> = Vec::with_capacity(self.vertices.len());
        if tolerance_mm <= 0.0 {
            let mut seen: HashMap<[u64; 3], u32> = HashMap::with_capacity(self.vertices.len());
            for (i, v) in self.vertices.iter().enumerate() {
                // +0.0 and -0.0 are the same point.
                let key = (*v + Vec3::ZERO).to_array().map(f64::to_bits);
                remap[i] = *seen.entry(key).or_insert_with(|| {
                    kept.push(*v);
                    (kept.len() - 1) as u32
                });
            }
        } else {
            let cell = |v: Vec3| (v / tolerance_mm).floor().to_array().map(|c| c as i64);
            let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::with_capacity(self.vertices.len());
            for (i, v) in self.vertices.iter().enumerate() {
                let c = cell(*v);
                let mut found = None;
                'search: for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                                if let Some(&k) = list.iter().find(|&&k| kept[k as usize].distance(*v) <= tolerance_mm)
                                {
                                    found = Some(k);
                                    break 'search;
                                }
                            }
                        }
                    }
                }
                remap[i] = found.unwrap_or_else(|| {
                    kept.push(*v);
                    let k = (kept.len() - 1) as u32;
                    grid.entry(c).or_default().push(k);
                    k
                });
            }
        }
        for t in &mut self.triangles {
            *t = t.map(|v| remap[v as usize]);
        }
        self.vertices = kept;
        let merged = before - self.vertices.len();
        self.drop_unused_vertices();
        merged
    }

    /// Welds within `tolerance_mm`, then removes triangles without area and
    /// repeated triangles (the same three vertices in any order), then unused vertices.
    pub fn clean(&mut self, tolerance_mm: f64) -> Cleanup {
        let count = self.vertices.len();
        let merged_vertices = self.weld(tolerance_mm);
        let mut cleanup = Cleanup { merged_vertices, ..Cleanup::default() };
        let mut seen = std::collections::HashSet::with_capacity(self.triangles.len());
        let vertices = &self.vertices;
        self.triangles.retain(|t| {
            let [a, b, c] = t.map(|v| vertices[v as usize]);
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || (b - a).cross(c - a).length() * 0.5 < DEGENERATE_AREA_MM2
            {
                cleanup.degenerate_triangles += 1;
                return false;
            }
            let mut key = *t;
            key.sort_unstable();
            if !seen.insert(key) {
                cleanup.duplicate_triangles += 1;
                return false;
            }
            true
        });
        let used_before = self.vertices.len();
        self.drop_unused_vertices();
        cleanup.unused_vertices = used_before - self.vertices.len();
        debug_assert!(self.vertices.len() <= count);
        cleanup
    }

    fn drop_unused_vertices(&mut self) {
        let mut new_index = vec![u32::MAX; self.vertices.len()];
        let mut kept = Vec::with_capacity(self.vertices.len());
        for t in &mut self.triangles {
            for v in t.iter_mut() {
                let slot = &mut new_index[*v as usize];
                if *slot == u32::MAX {
                    kept.push(self.vertices[*v as usize]);
                    *slot = (kept.len() - 1) as u32;
                }
                *v = *slot;
            }
        }
        self.vertices = kept;
    }

    /// Counts open, non-manifold and misoriented edges.
    pub fn topology(&self) -> TopologyReport {
        // Per undirected edge: uses in the (low → high) and (high → low) directions.
        let mut uses: HashMap<(u32, u32), (u32, u32)> = HashMap::with_capacity(self.triangles.len() * 3 / 2);
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let entry = uses.entry((a.min(b), a.max(b))).or_default();
                if a < b {
                    entry.0 += 1;
                } else {
                    entry.1 += 1;
                }
            }
        }
        let mut report = TopologyReport { edges: uses.len(), ..TopologyReport::default() };
        for &(forward, backward) in uses.values() {
            match forward + backward {
                1 => report.open_edges += 1,
                2 if forward != 1 => report.misoriented_edges += 1,
                2 => {}
                _ => report.non_manifold_edges += 1,
            }
        }
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z], vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
            .unwrap()
    }

    #[test]
    fn closed_tetrahedron_is_manifold() {
        let report = tetra().topology();
        assert_eq!(report.edges, 6);
        assert!(report.is_closed_manifold(), "{report:?}");
    }

    #[test]
    fn missing_face_opens_three_edges_and_flipped_face_misorients_three() {
        let mut open = tetra();
        open.triangles.pop();
        assert_eq!(open.topology().open_edges, 3);
        let mut flipped = tetra();
        flipped.triangles[3].swap(1, 2);
        assert_eq!(flipped.topology().misoriented_edges, 3);
    }

    #[test]
    fn clean_removes_degenerate_and_duplicate_faces_and_near_vertices() {
        let mut mesh = tetra();
        mesh.vertices.push(Vec3::new(1e-6, 0.0, 0.0)); // a near-copy of vertex 0
        mesh.triangles.push([4, 2, 1]); // duplicate of [0, 2, 1] after welding
        mesh.triangles.push([0, 0, 1]); // degenerate
        let report = mesh.clean(1e-4);
        assert_eq!(report.merged_vertices, 1);
        assert_eq!(report.degenerate_triangles, 1);
        assert_eq!(report.duplicate_triangles, 1);
        assert_eq!(mesh.triangles.len(), 4);
        assert_eq!(mesh.vertices.len(), 4);
        assert!(mesh.topology().is_closed_manifold());
    }

    #[test]
    fn mirroring_keeps_the_volume_positive() {
        let mirrored = tetra().scaled(Vec3::new(-2.0, 1.0, 1.0));
        assert!((mirrored.volume() - 2.0 / 6.0).abs() < 1e-12);
        assert!(mirrored.topology().is_closed_manifold());
    }
}
