//! As-rigid-as-possible flattening (Liu, Zhang, Xu, Gotsman, Gortler 2008), local/global.
//!
//! Energy: Σ_t A_t ‖J_t − R_t‖²_F, with J_t the Jacobian of triangle t's map from its own 3D plane to uv and R_t
//! a rotation. The local step sets each R_t to the rotation closest to J_t (closed form for 2×2, never a
//! reflection); the global step solves the cotangent-Laplacian system for uv, whose matrix does not change, so it
//! is factored once. Liu et al. take the full global step; here a step is shortened to keep every triangle
//! counter-clockwise (the exact largest step from each triangle's area quadratic) and the boundary simple, so a
//! bijective start stays bijective. The energy still falls: the global energy is convex in uv and the full step is
//! its minimum, so any shorter step along the way lowers it too.
use dualtile_mesh::Mesh;
use robust::{Coord, orient2d};

use crate::solve::Spd;
use crate::topology::NONE;
use crate::{ParamError, ParamOptions};

/// What one ARAP run did.
#[derive(Debug, Clone)]
pub(crate) struct Arap {
    pub(crate) uv: Vec<[f64; 2]>,
    pub(crate) iterations: usize,
    /// Energy at the start and at the end.
    #[allow(dead_code)]
    pub(crate) energy: (f64, f64),
    /// The last iterate of a plain (unconstrained) run that was bijective.
    last_bijective: Option<Vec<[f64; 2]>>,
}

/// A triangle in its own plane: corners at (0, 0), (x1, 0), (x2, y2), and the cotangents opposite each edge.
#[derive(Debug, Clone, Copy)]
struct Frame {
    x: [[f64; 2]; 3],
    /// cot of the angle opposite edge (k, k+1).
    cot: [f64; 3],
    area: f64,
    /// Inverse of the matrix with columns x1 − x0, x2 − x0, row major.
    inv: [f64; 4],
}

fn frames(mesh: &Mesh) -> Vec<Frame> {
    mesh.corners()
        .map(|[p0, p1, p2]| {
            let e1 = p1 - p0;
            let e2 = p2 - p0;
            let l = e1.length();
            let ex = e1 / l;
            let x2 = e2.dot(ex);
            let y2 = e1.cross(e2).length() / l;
            let x = [[0.0, 0.0], [l, 0.0], [x2, y2]];
            let area = 0.5 * l * y2;
            let cot = [0, 1, 2].map(|k| {
                let o = x[(k + 2) % 3];
                let (a, b) = (x[k], x[(k + 1) % 3]);
                let (u, v) = ([a[0] - o[0], a[1] - o[1]], [b[0] - o[0], b[1] - o[1]]);
                (u[0] * v[0] + u[1] * v[1]) / (u[0] * v[1] - u[1] * v[0]).abs()
            });
            // [[l, x2], [0, y2]]⁻¹
            let det = l * y2;
            let inv = [y2 / det, -x2 / det, 0.0, l / det];
            Frame { x, cot, area, inv }
        })
        .collect()
}

fn jacobian(f: &Frame, u: [[f64; 2]; 3]) -> [f64; 4] {
    let (a, b) = ([u[1][0] - u[0][0], u[1][1] - u[0][1]], [u[2][0] - u[0][0], u[2][1] - u[0][1]]);
    // [a b] · inv, [a b] as columns.
    [
        a[0] * f.inv[0] + b[0] * f.inv[2],
        a[0] * f.inv[1] + b[0] * f.inv[3],
        a[1] * f.inv[0] + b[1] * f.inv[2],
        a[1] * f.inv[1] + b[1] * f.inv[3],
    ]
}

/// The rotation closest to `j` in the Frobenius norm, as (cos, sin): the polar rotation when det j > 0, and the
/// best proper rotation (not a reflection) otherwise.
fn closest_rotation(j: [f64; 4]) -> (f64, f64) {
    let (e, h) = (j[0] + j[3], j[2] - j[1]);
    let r = e.hypot(h);
    if r > 0.0 { (e / r, h / r) } else { (1.0, 0.0) }
}

fn corner_uv(uv: &[[f64; 2]], t: [u32; 3]) -> [[f64; 2]; 3] {
    t.map(|v| uv[v as usize])
}

/// Runs ARAP from `start`, which must be bijective; the result is too.
pub(crate) fn arap(
    mesh: &Mesh,
    boundary: &[u32],
    start: Vec<[f64; 2]>,
    options: &ParamOptions,
) -> Result<Arap, ParamError> {
    let n = mesh.vertices.len();
    let frames = frames(mesh);
    let pin = boundary.first().copied().unwrap_or(0) as usize;
    let index: Vec<u32> = (0..n).map(|v| if v == pin { NONE } else { (v - usize::from(v > pin)) as u32 }).collect();
    let mut entries = Vec::with_capacity(mesh.triangles.len() * 9);
    for (t, f) in mesh.triangles.iter().zip(&frames) {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let w = f.cot[k];
            let (ia, ib) = (index[a], index[b]);
            if ia != NONE {
                entries.push((ia, ia, w));
            }
            if ib != NONE {
                entries.push((ib, ib, w));
            }
            if ia != NONE && ib != NONE {
                entries.push((ia, ib, -w));
                entries.push((ib, ia, -w));
            }
        }
    }
    let spd = Spd::new(n - 1, &entries)?;
    let system = System { mesh, boundary, frames: &frames, index: &index, spd: &spd };
    // Liu et al.'s plain iteration first: it converges best, and full steps that flip triangles on the way often
    // unflip them later. If it ends bijective, that is the answer; if not, constrained steps go on from its last
    // bijective iterate (at worst the Tutte start).
    let free = system.iterate(start.clone(), options, false)?;
    if all_positive(mesh, &free.uv) && boundary_is_simple(boundary, &free.uv) {
        return Ok(free);
    }
    let mut safe = system.iterate(free.last_bijective.unwrap_or(start), options, true)?;
    safe.iterations += free.iterations;
    Ok(safe)
}

struct System<'a> {
    mesh: &'a Mesh,
    boundary: &'a [u32],
    frames: &'a [Frame],
    index: &'a [u32],
    spd: &'a Spd,
}

impl System<'_> {
    /// ARAP iterations from `uv`; with `injective`, every step is shortened to keep the map bijective.
    fn iterate(&self, mut uv: Vec<[f64; 2]>, options: &ParamOptions, injective: bool) -> Result<Arap, ParamError> {
        let Self { mesh, boundary, frames, index, spd } = *self;
        let n = mesh.vertices.len();
        let mut rotations = vec![(1.0, 0.0); mesh.triangles.len()];
        let mut previous = f64::INFINITY;
        let mut first = f64::NAN;
        let mut iterations = 0;
        let mut last_bijective = None;
        let mut bu = vec![0.0; n - 1];
        let mut bv = vec![0.0; n - 1];
        for _ in 0..options.arap_iterations {
            // Local step, and the energy of the current uv with its best rotations.
            let mut energy = 0.0;
            for ((t, f), rot) in mesh.triangles.iter().zip(frames).zip(&mut rotations) {
                let j = jacobian(f, corner_uv(&uv, *t));
                *rot = closest_rotation(j);
                let (c, s) = *rot;
                energy += f.area * ((j[0] - c).powi(2) + (j[1] + s).powi(2) + (j[2] - s).powi(2) + (j[3] - c).powi(2));
            }
            if first.is_nan() {
                first = energy;
            }
            if previous.is_finite() && previous - energy <= options.tolerance * previous {
                previous = previous.min(energy);
                break;
            }
            previous = energy;
            iterations += 1;
            // Global step: L u = Σ w R (x_a − x_b), with the pinned vertex moved to the right-hand side.
            bu.fill(0.0);
            bv.fill(0.0);
            for ((t, f), &(c, s)) in mesh.triangles.iter().zip(frames).zip(&rotations) {
                for k in 0..3 {
                    let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
                    let w = f.cot[k];
                    let d = [f.x[k][0] - f.x[(k + 1) % 3][0], f.x[k][1] - f.x[(k + 1) % 3][1]];
                    let rd = [c * d[0] - s * d[1], s * d[0] + c * d[1]];
                    let (ia, ib) = (index[a], index[b]);
                    if ia != NONE {
                        bu[ia as usize] += w * rd[0];
                        bv[ia as usize] += w * rd[1];
                        if ib == NONE {
                            bu[ia as usize] += w * uv[b][0];
                            bv[ia as usize] += w * uv[b][1];
                        }
                    }
                    if ib != NONE {
                        bu[ib as usize] -= w * rd[0];
                        bv[ib as usize] -= w * rd[1];
                        if ia == NONE {
                            bu[ib as usize] += w * uv[a][0];
                            bv[ib as usize] += w * uv[a][1];
                        }
                    }
                }
            }
            spd.solve2(&mut bu, &mut bv)?;
            let target: Vec<[f64; 2]> = (0..n)
                .map(|v| if index[v] == NONE { uv[v] } else { [bu[index[v] as usize], bv[index[v] as usize]] })
                .collect();
            if injective {
                match injective_step(mesh, boundary, &uv, &target) {
                    Some(next) => uv = next,
                    None => break,
                }
            } else {
                uv = target;
                if all_positive(mesh, &uv) && boundary_is_simple(boundary, &uv) {
                    last_bijective = Some(uv.clone());
                }
            }
        }
        Ok(Arap { uv, iterations, energy: (first, previous), last_bijective })
    }
}

/// The longest step from `uv` towards `target` (at most all the way) that keeps every triangle strictly
/// counter-clockwise and the boundary simple; `None` when no useful step is left.
fn injective_step(mesh: &Mesh, boundary: &[u32], uv: &[[f64; 2]], target: &[[f64; 2]]) -> Option<Vec<[f64; 2]>> {
    let mut t_max = 1.0f64;
    for t in &mesh.triangles {
        let p = corner_uv(uv, *t);
        let q = corner_uv(target, *t);
        let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1]];
        let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1]];
        let f1 = [q[1][0] - q[0][0] - e1[0], q[1][1] - q[0][1] - e1[1]];
        let f2 = [q[2][0] - q[0][0] - e2[0], q[2][1] - q[0][1] - e2[1]];
        let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
        // 2·area(s) = c0 + c1 s + c2 s², positive at s = 0.
        let (c0, c1, c2) = (cross(e1, e2), cross(e1, f2) + cross(f1, e2), cross(f1, f2));
        if let Some(root) = first_positive_root(c0, c1, c2) {
            t_max = t_max.min(0.8 * root);
        }
    }
    let mut step = t_max;
    for _ in 0..30 {
        if step < 1e-9 {
            return None;
        }
        let next: Vec<[f64; 2]> =
            uv.iter().zip(target).map(|(p, q)| [p[0] + step * (q[0] - p[0]), p[1] + step * (q[1] - p[1])]).collect();
        if all_positive(mesh, &next) && boundary_is_simple(boundary, &next) {
            return Some(next);
        }
        step *= 0.5;
    }
    None
}

/// Smallest s > 0 with c0 + c1 s + c2 s² = 0, if any.
fn first_positive_root(c0: f64, c1: f64, c2: f64) -> Option<f64> {
    let scale = c0.abs().max(c1.abs()).max(c2.abs());
    if scale == 0.0 {
        return None;
    }
    if c2.abs() <= 1e-12 * scale {
        return (c1 != 0.0 && -c0 / c1 > 0.0).then(|| -c0 / c1);
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return None;
    }
    // Roots without cancellation: q = −(c1 + sign(c1)√disc)/2, roots q/c2 and c0/q.
    let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
    let mut roots = [q / c2, if q == 0.0 { f64::NAN } else { c0 / q }];
    roots.sort_by(f64::total_cmp);
    roots.into_iter().find(|r| *r > 0.0)
}

fn coord(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Every triangle strictly counter-clockwise, by the exact orientation predicate.
pub(crate) fn all_positive(mesh: &Mesh, uv: &[[f64; 2]]) -> bool {
    mesh.triangles
        .iter()
        .all(|t| orient2d(coord(uv[t[0] as usize]), coord(uv[t[1] as usize]), coord(uv[t[2] as usize])) > 0.0)
}

/// Whether the closed polygon through `boundary` is simple: no two edges meet except neighbours at their shared
/// vertex, and no neighbours fold back onto each other. Exact predicates; edges sorted by x to skip far pairs.
pub(crate) fn boundary_is_simple(boundary: &[u32], uv: &[[f64; 2]]) -> bool {
    let m = boundary.len();
    if m < 3 {
        return false;
    }
    let seg = |i: usize| (uv[boundary[i] as usize], uv[boundary[(i + 1) % m] as usize]);
    for i in 0..m {
        let (a, b) = seg(i);
        let c = uv[boundary[(i + 2) % m] as usize];
        // b → c must not run back along a → b.
        let o = orient2d(coord(a), coord(b), coord(c));
        if o == 0.0 && (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]) <= 0.0 {
            return false;
        }
    }
    let mut order: Vec<usize> = (0..m).collect();
    let xmin = |i: usize| {
        let (a, b) = seg(i);
        a[0].min(b[0])
    };
    order.sort_by(|&i, &j| xmin(i).total_cmp(&xmin(j)));
    for (k, &i) in order.iter().enumerate() {
        let (a, b) = seg(i);
        let xmax = a[0].max(b[0]);
        for &j in &order[k + 1..] {
            if xmin(j) > xmax {
                break;
            }
            let adjacent = (i + 1) % m == j || (j + 1) % m == i;
            if adjacent {
                continue;
            }
            let (c, d) = seg(j);
            if segments_meet(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

/// Whether closed segments ab and cd share a point.
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (o1, o2) = (orient2d(coord(a), coord(b), coord(c)), orient2d(coord(a), coord(b), coord(d)));
    let (o3, o4) = (orient2d(coord(c), coord(d), coord(a)), orient2d(coord(c), coord(d), coord(b)));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let within = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1])
    };
    (o1 == 0.0 && within(a, b, c))
        || (o2 == 0.0 && within(a, b, d))
        || (o3 == 0.0 && within(c, d, a))
        || (o4 == 0.0 && within(c, d, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_rotation_of_a_rotation_is_itself_and_of_a_reflection_is_proper() {
        let a = 0.7f64;
        let (c, s) = closest_rotation([a.cos(), -a.sin(), a.sin(), a.cos()]);
        assert!((c - a.cos()).abs() < 1e-15 && (s - a.sin()).abs() < 1e-15);
        // A mirror: the best proper rotation still has det +1 by construction.
        let (c, s) = closest_rotation([1.0, 0.0, 0.0, -1.0]);
        assert!((c * c + s * s - 1.0).abs() < 1e-15);
    }

    #[test]
    fn roots_of_the_area_quadratic() {
        // (1 − s)(2 − s) = 2 − 3s + s²
        assert!((first_positive_root(2.0, -3.0, 1.0).unwrap() - 1.0).abs() < 1e-15);
        assert!(first_positive_root(1.0, 1.0, 0.0).is_none());
        assert!((first_positive_root(1.0, -4.0, 0.0).unwrap() - 0.25).abs() < 1e-15);
        assert!(first_positive_root(1.0, 0.0, 1.0).is_none());
    }

    #[test]
    fn a_bow_tie_boundary_is_not_simple() {
        let uv = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
        assert!(!boundary_is_simple(&[0, 1, 2, 3], &uv));
        assert!(boundary_is_simple(&[0, 1, 3, 2], &uv));
    }
}
