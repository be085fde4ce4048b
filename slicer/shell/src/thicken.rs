//! The shell: the cut mid-surface offset by ±t/2 along its vertex normals, joined by side walls along every
//! boundary loop into one closed body.
//!
//! Two things keep the wall honest. (1) A vertex normal leans away from its faces' normals on a curved mesh, so
//! an offset of t/2 along it is only t/2·cos away from the faces; the offset is divided by the smallest such
//! cosine (at most [`MAX_LEAN`]) so the wall is at least t thick across every face. (2) Where the surface bends
//! tighter than the offset (local radius below t/2), the concave side would fold over itself; there the offset
//! is clamped to [`CLAMP_FRACTION`] of the radius, and the vertices are counted so the report says where the wall
//! is thinner than asked.
use dualtile_mesh::{Mesh, Vec3};
use serde::Serialize;

use crate::ShellError;

/// Largest factor an offset is lengthened by to make up for a leaning vertex normal.
pub const MAX_LEAN: f64 = 2.0;
/// Where clamped, the offset reaches at most this fraction of the local radius of curvature.
pub const CLAMP_FRACTION: f64 = 0.8;
/// Edges shorter than this fraction of the wall are too short to measure curvature over.
pub const MIN_CURVATURE_EDGE: f64 = 0.5;

/// The closed shell and what thickening had to do.
#[derive(Debug, Clone)]
pub struct Thickened {
    pub mesh: Mesh,
    /// Vertices whose offset was clamped because the surface bends tighter than half the wall there.
    pub clamped_vertices: usize,
    /// Smallest local radius of curvature of the mid-surface (mm).
    pub min_radius_mm: f64,
}

/// Report numbers of [`Thickened`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThickenSummary {
    pub clamped_vertices: usize,
    pub min_radius_mm: f64,
}

/// Area-weighted vertex normals of a mesh (unit length; zero for unused vertices). Area weights, not angle
/// weights: a sliver's normal is noise, and its area, unlike its widest angle, says so.
pub fn vertex_normals(mesh: &Mesh) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; mesh.vertices.len()];
    for t in &mesh.triangles {
        let p = t.map(|v| mesh.vertices[v as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        for &v in t {
            normals[v as usize] += n;
        }
    }
    normals.iter().map(|n| n.normalize_or_zero()).collect()
}

/// Faces whose shape is too thin to say where the surface faces: twice their area over their longest edge
/// squared (their height over that edge, relative) is below this.
const SLIVER: f64 = 1e-3;

/// Offsets `mid` (counter-clockwise seen from outside) by `thickness[v] / 2` to each side and closes the body.
pub fn thicken(mid: &Mesh, thickness: &[f64]) -> Result<Thickened, ShellError> {
    let n = mid.vertices.len();
    if thickness.len() != n {
        return Err(ShellError::Options(format!("{} thickness values for {n} vertices", thickness.len())));
    }
    if let Some(v) = thickness.iter().position(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(ShellError::Options(format!("thickness of vertex {v} is {}, not a positive length", thickness[v])));
    }
    let normals = vertex_normals(mid);
    if let Some(v) = mid.triangles.iter().flatten().find(|&&v| normals[v as usize] == Vec3::ZERO) {
        return Err(ShellError::Surface(format!("vertex {v} has no normal (its faces cancel out)")));
    }
    // Smallest cosine between a vertex normal and its faces' normals, and the local radius from how fast the
    // normal turns along each edge.
    let mut lean = vec![1.0f64; n];
    let mut radius = vec![f64::INFINITY; n];
    for t in &mid.triangles {
        let p = t.map(|v| mid.vertices[v as usize]);
        let cross = (p[1] - p[0]).cross(p[2] - p[0]);
        let longest = (0..3).map(|k| p[k].distance_squared(p[(k + 1) % 3])).fold(0.0, f64::max);
        if cross.length() < SLIVER * longest {
            continue;
        }
        let face = cross.normalize_or_zero();
        for k in 0..3 {
            let (i, j) = (t[k] as usize, t[(k + 1) % 3] as usize);
            lean[i] = lean[i].min(normals[i].dot(face));
            // How fast the normal turns says the radius, but only over edges long enough for the turn to be more
            // than the normals' noise.
            let length = p[k].distance(p[(k + 1) % 3]);
            let turn = (normals[i] - normals[j]).length();
            if length >= MIN_CURVATURE_EDGE * thickness[i] && turn > 1e-12 {
                let r = length / turn;
                radius[i] = radius[i].min(r);
                radius[j] = radius[j].min(r);
            }
        }
    }
    // Vertices with only short edges take the smallest radius around them.
    let measured = radius.clone();
    for t in &mid.triangles {
        for k in 0..3 {
            let (i, j) = (t[k] as usize, t[(k + 1) % 3] as usize);
            if measured[i].is_infinite() {
                radius[i] = radius[i].min(measured[j]);
            }
            if measured[j].is_infinite() {
                radius[j] = radius[j].min(measured[i]);
            }
        }
    }
    let mut clamped = 0;
    let mut offset = vec![0.0; n];
    for v in 0..n {
        let wanted = thickness[v] / 2.0 * (1.0 / lean[v].max(1.0 / MAX_LEAN));
        let limit = CLAMP_FRACTION * radius[v];
        if wanted > limit {
            clamped += 1;
            offset[v] = limit;
        } else {
            offset[v] = wanted;
        }
    }
    let mut vertices = Vec::with_capacity(2 * n);
    vertices.extend((0..n).map(|v| mid.vertices[v] + normals[v] * offset[v]));
    vertices.extend((0..n).map(|v| mid.vertices[v] - normals[v] * offset[v]));
    let base = n as u32;
    let mut triangles = Vec::with_capacity(mid.triangles.len() * 2 + 64);
    triangles.extend(mid.triangles.iter().copied());
    triangles.extend(mid.triangles.iter().map(|t| [t[0] + base, t[2] + base, t[1] + base]));
    for (a, b) in open_edges(mid) {
        // The top uses a→b, so the wall runs b→a on top and a→b on the bottom.
        triangles.push([b, a, a + base]);
        triangles.push([b, a + base, b + base]);
    }
    let min_radius_mm = mid.triangles.iter().flatten().map(|&v| radius[v as usize]).fold(f64::INFINITY, f64::min);
    Ok(Thickened { mesh: Mesh { vertices, triangles }, clamped_vertices: clamped, min_radius_mm })
}

/// Directed edges used by one triangle only, in that triangle's direction.
pub fn open_edges(mesh: &Mesh) -> Vec<(u32, u32)> {
    let mut directed = std::collections::HashSet::with_capacity(mesh.triangles.len() * 3);
    for t in &mesh.triangles {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    let mut open: Vec<(u32, u32)> = directed.iter().copied().filter(|&(a, b)| !directed.contains(&(b, a))).collect();
    open.sort_unstable();
    open
}
