//! A flat panel as the FEM stage's input: the solid region triangulated at
//! half the panel's thickness, the thickness at every vertex, and the
//! panel's connector sites. The FEM stage extrudes a mid-surface by its
//! thickness either side, which gives back the panel's own slab.
//!
//! Here, with the panel, because the panel owns the geometry (its solid and
//! where its connectors fell); the type is the mesh crate's, so a 2D stage
//! hands the FEM its part without depending on it.
use dualtile_geom::Point;
use std::collections::HashMap;

use dualtile_mesh::{Mesh, MidSurface, SurfaceMesh};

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

    /// The panel as a thickness field chose it (the `[fem] optimize` loop, per vertex of [`Panel::mid_surface`]):
    /// every vertex of the top raised or lowered to its thickness, the bottom left on the bed. These are the prisms
    /// the FEM stage extrudes from the mid-surface, so the two solids have the same volume.
    pub fn thickened(&self, thickness_mm: &[f64]) -> Result<Mesh, String> {
        let mid = self.mid_surface();
        let n = mid.surface.positions.len();
        if thickness_mm.len() != n {
            return Err(format!("{} thickness values for {n} mid-surface vertices", thickness_mm.len()));
        }
        if let Some(v) = thickness_mm.iter().position(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(format!("vertex {v}: {} is not a positive thickness", thickness_mm[v]));
        }
        let key = |x: f64, y: f64| (x.to_bits(), y.to_bits());
        let at: HashMap<_, f64> =
            mid.surface.positions.iter().zip(thickness_mm).map(|(p, &t)| (key(p[0], p[1]), t)).collect();
        let top = self.thickness_mm;
        let mut mesh = self.mesh.clone();
        for v in &mut mesh.vertices {
            if (v.z - top).abs() <= 1e-9 * top.max(1.0) {
                v.z = *at
                    .get(&key(v.x, v.y))
                    .ok_or_else(|| format!("top vertex ({}, {}) stands under no mid-surface vertex", v.x, v.y))?;
            }
        }
        Ok(mesh)
    }
}
