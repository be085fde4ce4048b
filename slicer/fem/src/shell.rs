//! From a shell's mid-surface and per-vertex wall thickness to a conforming tetrahedral solid.
//!
//! Each surface vertex is offset along a smoothed normal (see [`crate::offset`]) to `layers + 1` levels through the wall; each triangle × layer is a
//! prism cut into three tetrahedra. The cut of every quad side is chosen from the global vertex numbers alone (the
//! diagonal leaves the lower-numbered vertex's lower level), so the two prisms that share a side cut it the same way
//! and the mesh conforms, and an ordering can never produce the one cyclic, uncuttable prism.
use serde::{Deserialize, Serialize};

use crate::element::{add, cross, norm, scale, sub};
use crate::error::ShellError;
use crate::mesh::TetMesh;
use crate::offset::{directions, layer_tets, level_offset};
pub use dualtile_mesh::SurfaceMesh;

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
    /// Vertices whose offset direction was smoothed at the wall's scale because their one-ring normals turned a
    /// prism over (see [`crate::offset`]).
    pub smoothed_vertices: usize,
    /// Vertices whose offset direction had to be relaxed beyond the smoothed normal so no prism inverts.
    pub relaxed_vertices: usize,
    /// Smallest volume of a tetrahedron relative to the same tetrahedron in the straight prism over its triangle
    /// (all corners offset along the triangle's normal): positive means no element is inverted.
    pub min_volume_ratio: f64,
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
    for (t, tri) in surface.triangles.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= nv) {
            return Err(ShellError::VertexIndex { triangle: t, vertex: v as usize, vertices: nv });
        }
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            return Err(ShellError::DegenerateTriangle { triangle: t });
        }
        let p = tri.map(|v| surface.positions[v as usize]);
        if norm(cross(sub(p[1], p[0]), sub(p[2], p[0]))) == 0.0 {
            return Err(ShellError::DegenerateTriangle { triangle: t });
        }
    }
    let layers = options.layers;
    let offsets = directions(&surface.positions, &surface.triangles, thickness, layers)?;
    let levels = layers + 1;
    let mut nodes = Vec::with_capacity(nv * levels);
    let mut vertex_of_node = Vec::with_capacity(nv * levels);
    let mut outer = Vec::with_capacity(nv * levels);
    let mut inner = Vec::with_capacity(nv * levels);
    for v in 0..nv {
        for k in 0..levels {
            let s = level_offset(thickness[v], k, layers);
            nodes.push(add(surface.positions[v], scale(offsets.dirs[v], s)));
            vertex_of_node.push(v as u32);
            outer.push(k == layers);
            inner.push(k == 0);
        }
    }
    let id = |(v, k): (u32, usize)| v * levels as u32 + k as u32;
    let mut tets = Vec::with_capacity(surface.triangles.len() * layers * 3);
    for tri in &surface.triangles {
        let mut s = *tri;
        s.sort_unstable();
        for k in 0..layers {
            tets.extend(layer_tets(s, k).map(|tet| tet.map(id)));
        }
    }
    let mesh =
        TetMesh::new(nodes, tets).map_err(ShellError::Mesh)?.with_sheets(outer, inner).map_err(ShellError::Mesh)?;
    // Every prism is positively oriented and neighbours cut shared sides alike, so this holds for a consistently
    // oriented, manifold mid-surface; it is checked anyway, as the solver's precondition, so a mid-surface that is
    // not one is refused here, naming the edge, rather than analysed as a cracked solid.
    mesh.check_watertight().map_err(ShellError::Mesh)?;
    Ok(ShellSolid {
        mesh,
        vertex_of_node,
        smoothed_vertices: offsets.smoothed,
        relaxed_vertices: offsets.relaxed,
        min_volume_ratio: offsets.min_volume_ratio,
    })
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
            assert_eq!(solid.smoothed_vertices + solid.relaxed_vertices, 0, "a flat plate needs no smoothing");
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

    /// Splits edge `a`–`c` at `b` (a new vertex at `at`) in every triangle that has it.
    fn split_edge(s: &mut SurfaceMesh, a: u32, c: u32, at: [f64; 3]) -> u32 {
        let b = s.positions.len() as u32;
        s.positions.push(at);
        let mut out = Vec::new();
        for t in &s.triangles {
            let k = (0..3).find(|&k| [t[k], t[(k + 1) % 3]] == [a, c] || [t[k], t[(k + 1) % 3]] == [c, a]);
            match k {
                Some(k) => {
                    let (u, w, x) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                    out.push([u, b, x]);
                    out.push([b, w, x]);
                }
                None => out.push(*t),
            }
        }
        s.triangles = out;
        b
    }

    /// What a hole outline passing close to a facet's corner leaves in a cut mid-surface: coarse 4 mm facets on a
    /// 30 mm sphere, and a vertex 0.02 mm from a corner with triangles of that width between them. The two
    /// vertices' one-ring normals differ by the facets' turn (about 4°), so offsetting half a 1.2 mm wall along
    /// them moves their inner ends past each other; the extrusion along them had inverted prisms and an
    /// inconsistently oriented boundary. The smoothed directions must give a closed solid with no inverted element.
    #[test]
    fn a_triangle_far_smaller_than_the_wall_does_not_turn_over() {
        let r = 30.0;
        let mut s = crate::generate::grid_surface(6, 6, 24.0, 24.0, |p| {
            let d = [p[0] - 12.0, p[1] - 12.0, r];
            let n = norm(d);
            [12.0 + r * d[0] / n, 12.0 + r * d[1] / n, r * d[2] / n - r]
        });
        let (a, c) = (3 + 7 * 3, 4 + 7 * 3);
        let (pa, pc) = (s.positions[a as usize], s.positions[c as usize]);
        let towards = scale(sub(pc, pa), 1.0 / norm(sub(pc, pa)));
        let b = split_edge(&mut s, a, c, add(pa, scale(towards, 0.02)));
        let half = 0.6;

        // The defect is real: along one-ring normals a triangle at the new vertex turns over on the inner sheet.
        let mut ring = vec![[0.0; 3]; s.positions.len()];
        for t in &s.triangles {
            let p = t.map(|v| s.positions[v as usize]);
            let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            for &v in t {
                ring[v as usize] = add(ring[v as usize], n);
            }
        }
        let turned = s.triangles.iter().filter(|t| t.contains(&b)).any(|t| {
            let p = t.map(|v| s.positions[v as usize]);
            let q = t.map(|v| sub(s.positions[v as usize], scale(ring[v as usize], half / norm(ring[v as usize]))));
            let face = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            crate::element::dot(cross(sub(q[1], q[0]), sub(q[2], q[0])), face) < 0.0
        });
        assert!(turned, "the synthetic surface no longer reproduces the fold");

        for layers in [1, 2] {
            let solid = extrude_shell(&s, &vec![2.0 * half; s.positions.len()], &ShellOptions { layers }).unwrap();
            solid.mesh.check_watertight().unwrap();
            assert!(solid.min_volume_ratio > 0.5, "{}", solid.min_volume_ratio);
            assert!(solid.smoothed_vertices > 0, "the one-ring directions fold here");
            assert_eq!(solid.relaxed_vertices, 0, "smoothing alone suffices here");
            let q = solid.mesh.quality();
            assert!(q.min_radius_ratio > 1e-3, "{q:?}");
            // The cap's area times the wall, to the curvature's first order.
            let area: f64 = s
                .triangles
                .iter()
                .map(|t| {
                    let p = t.map(|v| s.positions[v as usize]);
                    0.5 * norm(cross(sub(p[1], p[0]), sub(p[2], p[0])))
                })
                .sum();
            assert!((solid.mesh.volume() / (area * 2.0 * half) - 1.0).abs() < 0.01);
        }
    }

    /// A triangle listed clockwise among counter-clockwise neighbours has its prism inside out whichever way its
    /// corners are offset: refused, naming the triangle.
    #[test]
    fn an_inconsistently_oriented_triangle_is_named() {
        let mut s = grid(4, 4, 8.0, 8.0);
        s.triangles[13].swap(1, 2);
        match extrude_shell(&s, &vec![1.0; s.positions.len()], &ShellOptions::default()) {
            Err(ShellError::InvertedPrism { triangle, at, ratio }) => {
                assert_eq!(triangle, 13);
                assert!(ratio <= 0.0 && at[2].abs() < 1e-12, "{at:?} {ratio}");
            }
            other => panic!("{other:?}"),
        }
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
