//! Which way each mid-surface vertex is offset through the wall, chosen so that no prism turns inside out.
//!
//! The plain area-weighted vertex normal averages the faces of one ring only. A cut mid-surface mixes the coarse
//! facets of the map with the tiny triangles left where a hole outline passes close to a facet's corner (edges of
//! 0.05 mm next to 4 mm facets). Two corners of such a triangle, 0.05 mm apart, see different rings of coarse faces
//! and get normals a few degrees apart; offset by half a 1.2 mm wall, their ends move 0.05 mm sideways relative to
//! each other, as much as the triangle is wide. The offset triangle then turns over, its prism's tetrahedra are
//! inverted, and [`crate::mesh::TetMesh::new`], which orients every element positively, leaves a boundary that is
//! not consistently oriented (the extrusion's failed watertightness check). The thickened STL has the same tiny
//! fold, but a surface mesh's orientation check is combinatorial and does not see it.
//!
//! The cure is a direction field that is smooth at the scale of the offset where the one-ring field folds: around
//! every prism that the one-ring normals turn over (below [`PRISM_MIN_VOLUME_RATIO`] of its straight volume),
//! each vertex averages the face normals within [`NORMAL_SMOOTHING_THICKNESSES`] of its wall (area-weighted, with
//! a smooth fall-off in distance, over the connected patch around it), so vertices that close together see almost
//! the same faces with almost the same weights; the smoothed zone grows while its own seam is weak. Elsewhere the
//! one-ring normals are kept, so a mesh that extruded soundly before gives the same nodes. What smoothing cannot
//! cure (a sliver narrower than the remaining turn, a fold of the surface tighter than the wall) is relaxed
//! locally, and a prism still inverted after that is an error naming the triangle and where it is.
//!
//! Smoothing everywhere would also do (a sweep of 204 cut shells passes either way), but it moves every node of
//! every shell and with them the stress peaks the enhancement loop chases; relaxation alone, without smoothing,
//! is not enough (it leaves inverted prisms on sphere:60 at 20–40 tiles).
use crate::element::{add, cross, dot, norm, scale, signed_volume, sub};
use crate::error::ShellError;
use crate::tolerance::{NORMAL_SMOOTHING_THICKNESSES, PRISM_MIN_VOLUME_RATIO, PRISM_RELAX_ROUNDS};

/// The three tetrahedra of the prism over the sorted triangle `[p, q, r]` between levels `k` and `k + 1`, as
/// (vertex, level) corners. The quad side between two vertices is cut by the diagonal that leaves the
/// lower-numbered vertex's lower level, so neighbouring prisms cut their shared side the same way.
pub(crate) fn layer_tets(sorted: [u32; 3], k: usize) -> [[(u32, usize); 4]; 3] {
    let [p, q, r] = sorted;
    [
        [(p, k), (q, k), (r, k), (r, k + 1)],
        [(p, k), (q, k), (q, k + 1), (r, k + 1)],
        [(p, k), (p, k + 1), (q, k + 1), (r, k + 1)],
    ]
}

/// Signed offset of level `k` of `layers` for a wall of `thickness`, centred on the mid-surface.
pub(crate) fn level_offset(thickness: f64, k: usize, layers: usize) -> f64 {
    thickness * (k as f64 / layers as f64 - 0.5)
}

/// Vertex → incident triangles, compressed.
struct Incidence {
    start: Vec<usize>,
    faces: Vec<u32>,
}

impl Incidence {
    fn new(nv: usize, triangles: &[[u32; 3]]) -> Self {
        let mut start = vec![0usize; nv + 1];
        for t in triangles {
            for &v in t {
                start[v as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut faces = vec![0u32; start[nv]];
        for (f, t) in triangles.iter().enumerate() {
            for &v in t {
                faces[fill[v as usize]] = f as u32;
                fill[v as usize] += 1;
            }
        }
        Self { start, faces }
    }

    fn of(&self, v: u32) -> &[u32] {
        &self.faces[self.start[v as usize]..self.start[v as usize + 1]]
    }
}

/// How the offset directions were obtained, for the extrusion's report.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Directions {
    /// Unit offset direction per vertex (+z for a vertex no triangle uses).
    pub dirs: Vec<[f64; 3]>,
    /// Vertices whose direction was smoothed at the wall's scale (their one-ring normals turned a prism over).
    pub smoothed: usize,
    /// Vertices whose direction had to be relaxed after smoothing.
    pub relaxed: usize,
    /// Smallest ratio of a prism tetrahedron's volume to its volume in the straight prism.
    pub min_volume_ratio: f64,
}

/// Offset directions for `positions`/`triangles` (already validated: indices in range, no zero-area triangle)
/// with wall `thickness` per vertex, extruded in `layers` layers.
pub(crate) fn directions(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    thickness: &[f64],
    layers: usize,
) -> Result<Directions, ShellError> {
    let nv = positions.len();
    let incidence = Incidence::new(nv, triangles);
    // Twice the area times the unit normal.
    let area: Vec<[f64; 3]> = triangles
        .iter()
        .map(|t| {
            let p = t.map(|v| positions[v as usize]);
            cross(sub(p[1], p[0]), sub(p[2], p[0]))
        })
        .collect();
    // One-ring normals first: where no prism turns over they are kept, so every mesh that extruded soundly
    // before extrudes to the same nodes. Around weak prisms (and their rings, growing while the seam between
    // smoothed and one-ring directions is weak itself) the directions are smoothed at the wall's scale.
    let ring = vec![false; nv];
    let mut dirs = vec![[0.0, 0.0, 1.0]; nv];
    smooth_normals(&mut dirs, &ring, positions, triangles, &area, &incidence, thickness);
    let mut smooth = vec![false; nv];
    for _ in 0..PRISM_RELAX_ROUNDS {
        let weak = weak_vertices(positions, triangles, &area, &dirs, thickness, layers);
        let mut grew = false;
        for &v in &weak {
            for &f in incidence.of(v) {
                for &u in &triangles[f as usize] {
                    grew |= !smooth[u as usize];
                    smooth[u as usize] = true;
                }
            }
        }
        if !grew {
            break;
        }
        smooth_normals(&mut dirs, &smooth, positions, triangles, &area, &incidence, thickness);
    }
    let smoothed = smooth.iter().filter(|&&s| s).count();
    let mut relaxed = vec![false; nv];
    for _ in 0..PRISM_RELAX_ROUNDS {
        let weak = weak_vertices(positions, triangles, &area, &dirs, thickness, layers);
        if weak.is_empty() {
            break;
        }
        // Each weak vertex takes the mean direction of its ring (itself included): the field flattens out locally
        // until the prism's corners move alike.
        let before = dirs.clone();
        for &v in &weak {
            relaxed[v as usize] = true;
            let mut sum = before[v as usize];
            for &f in incidence.of(v) {
                for &u in &triangles[f as usize] {
                    sum = add(sum, before[u as usize]);
                }
            }
            let len = norm(sum);
            if len > 0.0 {
                dirs[v as usize] = scale(sum, 1.0 / len);
            }
        }
    }
    let (min_volume_ratio, worst) = min_ratio(positions, triangles, &area, &dirs, thickness, layers);
    if min_volume_ratio <= 0.0 {
        let p = triangles[worst].map(|v| positions[v as usize]);
        let at = scale(add(add(p[0], p[1]), p[2]), 1.0 / 3.0);
        return Err(ShellError::InvertedPrism { triangle: worst, at, ratio: min_volume_ratio });
    }
    Ok(Directions { dirs, smoothed, relaxed: relaxed.iter().filter(|&&r| r).count(), min_volume_ratio })
}

/// For each vertex: its one-ring's area-weighted normal, or where `smooth[v]`, the area-weighted face normals of
/// the connected patch within `NORMAL_SMOOTHING_THICKNESSES × thickness`, each weighted by `(1 − (d/R)²)²` of its
/// distance `d` from the vertex (the vertex's own ring counts in full, at distance 0). Vertices no triangle uses
/// keep their direction.
fn smooth_normals(
    dirs: &mut [[f64; 3]],
    smooth: &[bool],
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    area: &[[f64; 3]],
    incidence: &Incidence,
    thickness: &[f64],
) {
    let nv = positions.len();
    let mut stamp = vec![u32::MAX; triangles.len()];
    let mut queue: Vec<u32> = Vec::new();
    for v in 0..nv as u32 {
        let own = incidence.of(v);
        if own.is_empty() {
            continue;
        }
        let x = positions[v as usize];
        let radius = if smooth[v as usize] { NORMAL_SMOOTHING_THICKNESSES * thickness[v as usize] } else { 0.0 };
        let mut sum = [0.0; 3];
        queue.clear();
        for &f in own {
            stamp[f as usize] = v;
            sum = add(sum, area[f as usize]);
            if radius > 0.0 {
                queue.push(f);
            }
        }
        while let Some(f) = queue.pop() {
            for &u in &triangles[f as usize] {
                for &g in incidence.of(u) {
                    if stamp[g as usize] == v {
                        continue;
                    }
                    stamp[g as usize] = v;
                    let p = triangles[g as usize].map(|w| positions[w as usize]);
                    let d = point_triangle_distance(x, p[0], p[1], p[2]);
                    if d < radius {
                        let s = 1.0 - (d / radius).powi(2);
                        sum = add(sum, scale(area[g as usize], s * s));
                        queue.push(g);
                    }
                }
            }
        }
        let len = norm(sum);
        // A ring whose faces cancel (a needle-thin fold) gets the first face's direction and is relaxed if its
        // prisms invert.
        dirs[v as usize] = if len > 0.0 {
            scale(sum, 1.0 / len)
        } else {
            scale(area[own[0] as usize], 1.0 / norm(area[own[0] as usize]))
        };
    }
}

/// Volume of each prism tetrahedron relative to the straight prism's, calling `visit(triangle, ratio)`.
fn for_each_ratio(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    area: &[[f64; 3]],
    dirs: &[[f64; 3]],
    thickness: &[f64],
    layers: usize,
    mut visit: impl FnMut(usize, f64),
) {
    for (t, tri) in triangles.iter().enumerate() {
        let face = scale(area[t], 1.0 / norm(area[t]));
        let mut s = *tri;
        s.sort_unstable();
        for k in 0..layers {
            for tet in layer_tets(s, k) {
                let at = |dir: &dyn Fn(u32) -> [f64; 3]| {
                    tet.map(|(v, level)| {
                        add(positions[v as usize], scale(dir(v), level_offset(thickness[v as usize], level, layers)))
                    })
                };
                let a = at(&|v| dirs[v as usize]);
                let b = at(&|_| face);
                let actual = signed_volume(a[0], a[1], a[2], a[3]);
                let straight = signed_volume(b[0], b[1], b[2], b[3]);
                visit(t, actual / straight);
            }
        }
    }
}

fn weak_vertices(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    area: &[[f64; 3]],
    dirs: &[[f64; 3]],
    thickness: &[f64],
    layers: usize,
) -> Vec<u32> {
    let mut weak = Vec::new();
    for_each_ratio(positions, triangles, area, dirs, thickness, layers, |t, ratio| {
        if ratio < PRISM_MIN_VOLUME_RATIO {
            weak.extend_from_slice(&triangles[t]);
        }
    });
    weak.sort_unstable();
    weak.dedup();
    weak
}

fn min_ratio(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    area: &[[f64; 3]],
    dirs: &[[f64; 3]],
    thickness: &[f64],
    layers: usize,
) -> (f64, usize) {
    let mut worst = (f64::INFINITY, 0);
    for_each_ratio(positions, triangles, area, dirs, thickness, layers, |t, ratio| {
        if ratio < worst.0 {
            worst = (ratio, t);
        }
    });
    worst
}

/// Distance from `x` to the triangle `abc` (closest point by the Voronoi region of the triangle it falls in).
pub(crate) fn point_triangle_distance(x: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ax = sub(x, a);
    let d1 = dot(ab, ax);
    let d2 = dot(ac, ax);
    if d1 <= 0.0 && d2 <= 0.0 {
        return norm(ax);
    }
    let bx = sub(x, b);
    let d3 = dot(ab, bx);
    let d4 = dot(ac, bx);
    if d3 >= 0.0 && d4 <= d3 {
        return norm(bx);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let s = d1 / (d1 - d3);
        return norm(sub(x, add(a, scale(ab, s))));
    }
    let cx = sub(x, c);
    let d5 = dot(ab, cx);
    let d6 = dot(ac, cx);
    if d6 >= 0.0 && d5 <= d6 {
        return norm(cx);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let s = d2 / (d2 - d6);
        return norm(sub(x, add(a, scale(ac, s))));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let s = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return norm(sub(x, add(b, scale(sub(c, b), s))));
    }
    let denom = 1.0 / (va + vb + vc);
    let closest = add(a, add(scale(ab, vb * denom), scale(ac, vc * denom)));
    norm(sub(x, closest))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_triangle_distance_in_every_region() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]);
        let d = |x| point_triangle_distance(x, a, b, c);
        assert!((d([0.5, 0.5, 3.0]) - 3.0).abs() < 1e-12, "face");
        assert!((d([-1.0, -1.0, 0.0]) - 2f64.sqrt()).abs() < 1e-12, "vertex a");
        assert!((d([3.0, 0.0, 1.0]) - 2f64.sqrt()).abs() < 1e-12, "vertex b");
        assert!((d([0.0, 4.0, 0.0]) - 2.0).abs() < 1e-12, "vertex c");
        assert!((d([1.0, -2.0, 0.0]) - 2.0).abs() < 1e-12, "edge ab");
        assert!((d([-3.0, 1.0, 0.0]) - 3.0).abs() < 1e-12, "edge ac");
        assert!((d([2.0, 2.0, 0.0]) - 2f64.sqrt()).abs() < 1e-12, "edge bc");
    }
}
