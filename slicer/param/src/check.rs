//! What a mesh must be before it can be flattened: non-degenerate, manifold, oriented, one part, genus 0, at most
//! one boundary loop.
use std::collections::HashSet;

use dualtile_mesh::Mesh;

use crate::ParamError;
use crate::topology::{boundary_loops, components, cut};

/// Triangles smaller than this fraction of the squared bounding-box diagonal are degenerate: their cotangent
/// weights would swamp the solve.
pub(crate) const DEGENERATE_RELATIVE_AREA: f64 = 1e-14;

/// What the checks found out about a valid mesh.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Info {
    pub(crate) closed: bool,
}

pub(crate) fn check(mesh: &Mesh) -> Result<Info, ParamError> {
    if mesh.triangles.is_empty() {
        return Err(ParamError::Empty);
    }
    let bounds = mesh.bounds().ok_or(ParamError::Empty)?;
    let diag2 = bounds.size().length_squared();
    let min_area_mm2 = (DEGENERATE_RELATIVE_AREA * diag2).max(f64::MIN_POSITIVE);
    let degenerate: Vec<usize> = mesh
        .triangles
        .iter()
        .enumerate()
        .filter(|(_, t)| {
            let [a, b, c] = t.map(|v| mesh.vertices[v as usize]);
            t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || (b - a).cross(c - a).length() * 0.5 < min_area_mm2
        })
        .map(|(i, _)| i)
        .collect();
    if let Some(&first) = degenerate.first() {
        return Err(ParamError::Degenerate { count: degenerate.len(), first, min_area_mm2 });
    }
    let topo = mesh.topology();
    if topo.non_manifold_edges > 0 {
        return Err(ParamError::NonManifoldEdges { count: topo.non_manifold_edges });
    }
    if topo.misoriented_edges > 0 {
        return Err(ParamError::Misoriented { count: topo.misoriented_edges });
    }
    // Cutting along nothing splits exactly the vertices whose triangle fans are not one wedge.
    let opened = cut(mesh, &HashSet::new());
    let used: HashSet<u32> = opened.origin.iter().copied().collect();
    if opened.origin.len() != used.len() {
        let mut seen = HashSet::new();
        let split: HashSet<u32> = opened.origin.iter().copied().filter(|v| !seen.insert(*v)).collect();
        return Err(ParamError::NonManifoldVertices { count: split.len() });
    }
    let parts = components(mesh);
    if parts > 1 {
        return Err(ParamError::Components { count: parts });
    }
    let boundaries = boundary_loops(mesh).len();
    let (v, e, f) = (used.len() as i64, topo.edges as i64, mesh.triangles.len() as i64);
    let euler = v - e + f;
    // χ = 2 − 2g − b for a connected orientable surface.
    let genus = (2 - boundaries as i64 - euler) / 2;
    if genus > 0 {
        return Err(ParamError::Genus { genus: genus as usize, boundaries });
    }
    if boundaries > 1 {
        return Err(ParamError::Boundaries { count: boundaries });
    }
    Ok(Info { closed: boundaries == 0 })
}
