//! From a shell's mid-surface and per-vertex wall thickness to a conforming tetrahedral solid.
//!
//! Each surface vertex is offset along its normal to `layers + 1` levels through the wall; each triangle × layer is a
//! prism cut into three tetrahedra. The cut of every quad side is chosen from the global vertex numbers alone (the
//! diagonal leaves the lower-numbered vertex's lower level), so the two prisms that share a side cut it the same way
//! and the mesh conforms, and an ordering can never produce the one cyclic, uncuttable prism.
use serde::{Deserialize, Serialize};

use crate::element::{add, cross, norm, scale, sub};
use crate::error::ShellError;
use crate::mesh::TetMesh;

/// An indexed triangle mesh (mm): the shell's mid-surface. Triangles are counter-clockwise seen from the outer side.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SurfaceMesh {
    pub positions: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// Options of [`extrude_shell`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ShellOptions {
    /// Element layers through the wall. Default 1, for the default quadratic elements: their strain varies
    /// linearly through one layer, so bending is captured (tip deflection within 1 % of beam theory, and within
    /// 0.2 % of two layers, in `tests/verification.rs`), at a fifth of the factorisation work of two layers.
    /// Linear elements need 2 or more and still lock in bending.
    pub layers: usize,
}

impl ShellOptions {
    pub fn with_layers(layers: usize) -> Self {
        Self { layers }
    }
}

impl Default for ShellOptions {
    fn default() -> Self {
        Self { layers: 1 }
    }
}

/// The solid of a shell, with the surface vertex each node came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellSolid {
    pub mesh: TetMesh,
    /// `vertex_of_node[n]` is the mid-surface vertex node `n` lies above or below.
    pub vertex_of_node: Vec<u32>,
}

/// Extrudes `surface` by `thickness[v]` (mm, centred on the mid-surface) into tetrahedra.
pub fn extrude_shell(
    surface: &SurfaceMesh,
    thickness: &[f64],
    options: &ShellOptions,
) -> Result<ShellSolid, ShellError> {
    let nv = surface.positions.len();
    if surface.triangles.is_empty() {
        return Err(ShellError::NoTriangles);
    }
    if options.layers == 0 {
        return Err(ShellError::NoLayers);
    }
    if thickness.len() != nv {
        return Err(ShellError::ThicknessLength { vertices: nv, thickness: thickness.len() });
    }
    if let Some(v) = thickness.iter().position(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(ShellError::Thickness { vertex: v, value: thickness[v] });
    }
    if let Some(v) = surface.positions.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(ShellError::NonFinite { vertex: v });
    }
    let mut normals = vec![[0.0; 3]; nv];
    for (t, tri) in surface.triangles.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= nv) {
            return Err(ShellError::VertexIndex { triangle: t, vertex: v as usize, vertices: nv });
        }
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            return Err(ShellError::DegenerateTriangle { triangle: t });
        }
        let p = tri.map(|v| surface.positions[v as usize]);
        // Area-weighted: the cross product's length is twice the area.
        let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        if norm(n) == 0.0 {
            return Err(ShellError::DegenerateTriangle { triangle: t });
        }
        for &v in tri {
            normals[v as usize] = add(normals[v as usize], n);
        }
    }
    let levels = options.layers + 1;
    let mut nodes = Vec::with_capacity(nv * levels);
    let mut vertex_of_node = Vec::with_capacity(nv * levels);
    let mut outer = Vec::with_capacity(nv * levels);
    let mut inner = Vec::with_capacity(nv * levels);
    for v in 0..nv {
        let len = norm(normals[v]);
        if len == 0.0 {
            // An unused vertex gets nodes too (indices stay simple) but no element touches them.
            normals[v] = [0.0, 0.0, 1.0];
        } else {
            normals[v] = scale(normals[v], 1.0 / len);
        }
        for k in 0..levels {
            let s = thickness[v] * (k as f64 / options.layers as f64 - 0.5);
            nodes.push(add(surface.positions[v], scale(normals[v], s)));
            vertex_of_node.push(v as u32);
            outer.push(k == options.layers);
            inner.push(k == 0);
        }
    }
    let id = |v: u32, k: usize| v * levels as u32 + k as u32;
    let mut tets = Vec::with_capacity(surface.triangles.len() * options.layers * 3);
    for tri in &surface.triangles {
        let mut s = *tri;
        s.sort_unstable();
        let [p, q, r] = s;
        for k in 0..options.layers {
            let (pb, qb, rb) = (id(p, k), id(q, k), id(r, k));
            let (pt, qt, rt) = (id(p, k + 1), id(q, k + 1), id(r, k + 1));
            tets.push([pb, qb, rb, rt]);
            tets.push([pb, qb, qt, rt]);
            tets.push([pb, pt, qt, rt]);
        }
    }
    let mesh =
        TetMesh::new(nodes, tets).map_err(ShellError::Mesh)?.with_sheets(outer, inner).map_err(ShellError::Mesh)?;
    Ok(ShellSolid { mesh, vertex_of_node })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::icosphere;

    fn grid(nx: usize, ny: usize, lx: f64, ly: f64) -> SurfaceMesh {
        let mut positions = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                positions.push([lx * i as f64 / nx as f64, ly * j as f64 / ny as f64, 0.0]);
            }
        }
        let id = |i: usize, j: usize| (i + (nx + 1) * j) as u32;
        let mut triangles = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        SurfaceMesh { positions, triangles }
    }

    #[test]
    fn flat_plate_extrusion_is_a_watertight_box_of_the_right_volume() {
        let s = grid(5, 3, 10.0, 6.0);
        for layers in [1, 2, 3] {
            let solid = extrude_shell(&s, &vec![1.2; s.positions.len()], &ShellOptions { layers }).unwrap();
            assert!((solid.mesh.volume() - 10.0 * 6.0 * 1.2).abs() < 1e-9);
            solid.mesh.check_watertight().unwrap();
            let (lo, hi) = solid.mesh.bbox();
            assert!((lo[2] + 0.6).abs() < 1e-12 && (hi[2] - 0.6).abs() < 1e-12);
            assert_eq!(solid.mesh.tets.len(), 5 * 3 * 2 * 3 * layers);
        }
    }

    #[test]
    fn conforming_for_any_vertex_numbering() {
        // Shuffle the vertex numbers: the cut still conforms because it depends on the numbers alone.
        let s = grid(4, 4, 4.0, 4.0);
        let n = s.positions.len() as u32;
        let perm: Vec<u32> = (0..n).map(|i| (i * 7 + 3) % n).collect();
        let mut positions = vec![[0.0; 3]; n as usize];
        for (i, &p) in perm.iter().enumerate() {
            positions[p as usize] = s.positions[i];
        }
        let shuffled =
            SurfaceMesh { positions, triangles: s.triangles.iter().map(|t| t.map(|v| perm[v as usize])).collect() };
        let solid = extrude_shell(&shuffled, &vec![0.5; n as usize], &ShellOptions::default()).unwrap();
        solid.mesh.check_watertight().unwrap();
        assert!((solid.mesh.volume() - 8.0).abs() < 1e-9);
    }

    #[test]
    fn closed_sphere_shell_has_sheets_at_the_right_radii() {
        let s = icosphere(15.0, 2);
        let solid = extrude_shell(&s, &vec![2.0; s.positions.len()], &ShellOptions::default()).unwrap();
        solid.mesh.check_watertight().unwrap();
        for (i, p) in solid.mesh.nodes.iter().enumerate() {
            let r = norm(*p);
            if solid.mesh.outer[i] {
                assert!((r - 16.0).abs() < 0.05, "outer node at r={r}");
            }
            if solid.mesh.inner[i] {
                assert!((r - 14.0).abs() < 0.05, "inner node at r={r}");
            }
        }
        let exact = 4.0 / 3.0 * std::f64::consts::PI * (16f64.powi(3) - 14f64.powi(3));
        assert!((solid.mesh.volume() / exact - 1.0).abs() < 0.05);
    }

    #[test]
    fn bad_input_is_named() {
        let s = grid(1, 1, 1.0, 1.0);
        assert!(matches!(extrude_shell(&s, &[1.0], &ShellOptions::default()), Err(ShellError::ThicknessLength { .. })));
        assert!(matches!(
            extrude_shell(&s, &[1.0, 0.0, 1.0, 1.0], &ShellOptions::default()),
            Err(ShellError::Thickness { vertex: 1, .. })
        ));
        let mut bad = s.clone();
        bad.triangles[0][2] = 9;
        assert!(matches!(
            extrude_shell(&bad, &[1.0; 4], &ShellOptions::default()),
            Err(ShellError::VertexIndex { .. })
        ));
    }
}
