//! A flat panel as the FEM stage's input: the solid region triangulated at
//! half the panel's thickness, the thickness at every vertex, and the
//! panel's connector sites. The FEM stage extrudes a mid-surface by its
//! thickness either side, which gives back the panel's own slab.
//!
//! Here, with the panel, because the panel owns the geometry (its solid and
//! where its connectors fell); the type is the mesh crate's, so a 2D stage
//! hands the FEM its part without depending on it.
use dualtile_geom::Point;
use dualtile_mesh::{MidSurface, SurfaceMesh};

use crate::Panel;

impl Panel {
    /// The panel's mid-surface: its top cap's triangulation (the same
    /// constrained Delaunay triangles the mesh was extruded from, the
    /// material's orientation, counter-clockwise from +z) moved to
    /// z = thickness / 2.
    pub fn mid_surface(&self) -> MidSurface {
        let top = self.thickness_mm;
        let on_top = |v: u32| (self.mesh.vertices[v as usize].z - top).abs() <= 1e-9 * top.max(1.0);
        let mut index = vec![u32::MAX; self.mesh.vertices.len()];
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for tri in &self.mesh.triangles {
            if !tri.iter().all(|&v| on_top(v)) {
                continue;
            }
            triangles.push(tri.map(|v| {
                let slot = &mut index[v as usize];
                if *slot == u32::MAX {
                    let p = self.mesh.vertices[v as usize];
                    *slot = positions.len() as u32;
                    positions.push([p.x, p.y, top / 2.0]);
                }
                *slot
            }));
        }
        let thickness_mm = vec![self.thickness_mm; positions.len()];
        let connectors = self.connectors.iter().map(|c: &Point| [c.x, c.y, top / 2.0]).collect();
        MidSurface { surface: SurfaceMesh { positions, triangles }, thickness_mm, connectors }
    }
}
