//! Element formulas for straight-sided tetrahedra: 4-node (linear) and 10-node (quadratic).
//!
//! Both share the barycentric gradients of the corner tetrahedron: with straight edges and midside nodes at the edge
//! midpoints the Jacobian is constant, so the quadratic element needs no isoparametric map.

/// Local edges of a 10-node tetrahedron in VTK `VTK_QUADRATIC_TETRA` order: midside node `4 + k` sits on `EDGES[k]`.
pub const EDGES: [[usize; 2]; 6] = [[0, 1], [1, 2], [0, 2], [0, 3], [1, 3], [2, 3]];

/// Lamé parameters from Young's modulus and Poisson's ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lame {
    pub lambda: f64,
    pub mu: f64,
}

impl Lame {
    pub fn new(youngs_modulus: f64, poisson_ratio: f64) -> Self {
        let (e, nu) = (youngs_modulus, poisson_ratio);
        Self { lambda: e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), mu: e / (2.0 * (1.0 + nu)) }
    }
}

/// Signed volume of a tetrahedron (positive when `d` lies on the side `(b-a)x(c-a)` points to).
pub fn signed_volume(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let u = sub(b, a);
    let v = sub(c, a);
    let w = sub(d, a);
    dot(cross(u, v), w) / 6.0
}

/// Gradients of the four barycentric coordinates and the volume; `None` for a degenerate element.
pub fn barycentric_gradients(x: &[[f64; 3]; 4]) -> Option<([[f64; 3]; 4], f64)> {
    let e1 = sub(x[1], x[0]);
    let e2 = sub(x[2], x[0]);
    let e3 = sub(x[3], x[0]);
    let det = dot(cross(e1, e2), e3);
    if det.abs() <= f64::MIN_POSITIVE || !det.is_finite() {
        return None;
    }
    // Rows of the inverse Jacobian are the gradients of L1, L2, L3.
    let g1 = scale(cross(e2, e3), 1.0 / det);
    let g2 = scale(cross(e3, e1), 1.0 / det);
    let g3 = scale(cross(e1, e2), 1.0 / det);
    let g0 = scale(add(add(g1, g2), g3), -1.0);
    Some(([g0, g1, g2, g3], det / 6.0))
}

/// Shape-function gradients at barycentric point `l` (10-node when `quadratic`, else 4-node).
fn shape_gradients(g: &[[f64; 3]; 4], l: [f64; 4], quadratic: bool, out: &mut [[f64; 3]; 10]) -> usize {
    if !quadratic {
        out[..4].copy_from_slice(g);
        return 4;
    }
    for i in 0..4 {
        out[i] = scale(g[i], 4.0 * l[i] - 1.0);
    }
    for (k, [i, j]) in EDGES.iter().copied().enumerate() {
        out[4 + k] = scale(add(scale(g[j], l[i]), scale(g[i], l[j])), 4.0);
    }
    10
}

/// Degree-2 exact rule: four points, equal weights (Keast / Hammer). Enough for the quadratic element, whose
/// stiffness integrand is quadratic.
const GAUSS4: [[f64; 4]; 4] = {
    const A: f64 = 0.585_410_196_624_968_5;
    const B: f64 = 0.138_196_601_125_010_5;
    [[A, B, B, B], [B, A, B, B], [B, B, A, B], [B, B, B, A]]
};

/// Number of nodes of an element.
pub const fn nodes_per_element(quadratic: bool) -> usize {
    if quadratic { 10 } else { 4 }
}

/// Element stiffness, row-major `(3n) x (3n)` into `k` (length at least `9 n^2`).
///
/// Block `(a, b)` is `lambda ∇Na ∇Nbᵀ + mu ∇Nb ∇Naᵀ + mu (∇Na·∇Nb) I` integrated over the element.
pub fn stiffness(g: &[[f64; 3]; 4], volume: f64, quadratic: bool, lame: Lame, k: &mut [f64]) {
    let n = nodes_per_element(quadratic);
    let dim = 3 * n;
    k[..dim * dim].fill(0.0);
    let points: &[[f64; 4]] = if quadratic { &GAUSS4 } else { &GAUSS4[..1] };
    let weight = volume / points.len() as f64;
    let mut dn = [[0.0; 3]; 10];
    for &l in points {
        shape_gradients(g, l, quadratic, &mut dn);
        // K is symmetric: the blocks with b ≥ a are integrated, the others mirrored below.
        for a in 0..n {
            for b in a..n {
                let ga = dn[a];
                let gb = dn[b];
                let d = dot(ga, gb) * lame.mu;
                for i in 0..3 {
                    let row = (3 * a + i) * dim + 3 * b;
                    for j in 0..3 {
                        let mut v = lame.lambda * ga[i] * gb[j] + lame.mu * ga[j] * gb[i];
                        if i == j {
                            v += d;
                        }
                        k[row + j] += weight * v;
                    }
                }
            }
        }
    }
    for r in 0..dim {
        for c in (r / 3 * 3)..dim {
            if c / 3 > r / 3 {
                k[c * dim + r] = k[r * dim + c];
            }
        }
    }
}

/// Cauchy stress (Voigt: xx, yy, zz, yz, zx, xy) at barycentric point `l` from element nodal displacements.
pub fn stress_at(g: &[[f64; 3]; 4], l: [f64; 4], quadratic: bool, lame: Lame, u: &[[f64; 3]]) -> [f64; 6] {
    let mut dn = [[0.0; 3]; 10];
    let n = shape_gradients(g, l, quadratic, &mut dn);
    // Displacement gradient H[i][j] = d u_i / d x_j.
    let mut h = [[0.0; 3]; 3];
    for a in 0..n {
        for i in 0..3 {
            for j in 0..3 {
                h[i][j] += u[a][i] * dn[a][j];
            }
        }
    }
    let tr = h[0][0] + h[1][1] + h[2][2];
    let lt = lame.lambda * tr;
    [
        lt + 2.0 * lame.mu * h[0][0],
        lt + 2.0 * lame.mu * h[1][1],
        lt + 2.0 * lame.mu * h[2][2],
        lame.mu * (h[1][2] + h[2][1]),
        lame.mu * (h[2][0] + h[0][2]),
        lame.mu * (h[0][1] + h[1][0]),
    ]
}

/// Barycentric coordinates of the element's nodes (corners, then midsides).
pub fn node_barycentric(node: usize) -> [f64; 4] {
    let mut l = [0.0; 4];
    if node < 4 {
        l[node] = 1.0;
    } else {
        let [i, j] = EDGES[node - 4];
        l[i] = 0.5;
        l[j] = 0.5;
    }
    l
}

/// Von Mises equivalent stress of a Voigt stress.
pub fn von_mises(s: &[f64; 6]) -> f64 {
    let [xx, yy, zz, yz, zx, xy] = *s;
    (0.5 * ((xx - yy).powi(2) + (yy - zz).powi(2) + (zz - xx).powi(2)) + 3.0 * (yz * yz + zx * zx + xy * xy)).sqrt()
}

/// Consistent nodal weights of a uniform body load (fractions of the element volume), per element node.
pub fn body_load_weights(quadratic: bool) -> &'static [f64] {
    // For the quadratic element the corner weights are negative: that is the consistent load, not a sign error.
    const LIN: [f64; 4] = [0.25; 4];
    const QUAD: [f64; 10] = [-0.05, -0.05, -0.05, -0.05, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2];
    if quadratic { &QUAD } else { &LIN }
}

/// Consistent nodal weights of a uniform traction on a triangle face (fractions of the face force): corners then
/// midsides for the 6-node face.
pub fn face_load_weights(quadratic: bool) -> &'static [f64] {
    const LIN: [f64; 3] = [1.0 / 3.0; 3];
    const QUAD: [f64; 6] = [0.0, 0.0, 0.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0];
    if quadratic { &QUAD } else { &LIN }
}

pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    type Mode = Box<dyn Fn([f64; 3]) -> [f64; 3]>;

    fn unit_tet() -> [[f64; 3]; 4] {
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    }

    /// A rigid motion produces no force and a linear field no stress error: the stiffness annihilates the six
    /// rigid-body modes and is symmetric, for both element orders.
    #[test]
    fn stiffness_is_symmetric_and_annihilates_rigid_motion() {
        let x = [[0.1, 0.0, 0.2], [1.3, 0.1, 0.0], [0.2, 1.1, 0.3], [0.4, 0.2, 1.5]];
        let (g, v) = barycentric_gradients(&x).unwrap();
        assert!(v > 0.0);
        for quadratic in [false, true] {
            let n = nodes_per_element(quadratic);
            let dim = 3 * n;
            let mut k = vec![0.0; dim * dim];
            stiffness(&g, v, quadratic, Lame::new(3500.0, 0.36), &mut k);
            let scale_k = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..dim {
                for j in 0..dim {
                    assert!((k[i * dim + j] - k[j * dim + i]).abs() < 1e-10 * scale_k);
                }
            }
            let pos: Vec<[f64; 3]> = (0..n)
                .map(|a| {
                    let l = node_barycentric(a);
                    let mut p = [0.0; 3];
                    for c in 0..4 {
                        p = add(p, scale(x[c], l[c]));
                    }
                    p
                })
                .collect();
            let modes: [Mode; 6] = [
                Box::new(|_| [1.0, 0.0, 0.0]),
                Box::new(|_| [0.0, 1.0, 0.0]),
                Box::new(|_| [0.0, 0.0, 1.0]),
                Box::new(|p| cross([1.0, 0.0, 0.0], p)),
                Box::new(|p| cross([0.0, 1.0, 0.0], p)),
                Box::new(|p| cross([0.0, 0.0, 1.0], p)),
            ];
            for mode in &modes {
                let u: Vec<f64> = pos.iter().flat_map(|&p| mode(p)).collect();
                for i in 0..dim {
                    let f: f64 = (0..dim).map(|j| k[i * dim + j] * u[j]).sum();
                    assert!(f.abs() < 1e-9 * scale_k, "quadratic={quadratic} f={f}");
                }
            }
        }
    }

    /// A uniaxial strain field gives the textbook stress at every point, for both orders.
    #[test]
    fn linear_displacement_gives_exact_stress() {
        let x = unit_tet();
        let (g, _) = barycentric_gradients(&x).unwrap();
        let lame = Lame::new(1000.0, 0.25);
        for quadratic in [false, true] {
            let n = nodes_per_element(quadratic);
            let u: Vec<[f64; 3]> = (0..n)
                .map(|a| {
                    let l = node_barycentric(a);
                    let px: f64 = (0..4).map(|c| x[c][0] * l[c]).sum();
                    [1e-3 * px, 0.0, 0.0]
                })
                .collect();
            let s = stress_at(&g, [0.25; 4], quadratic, lame, &u);
            let expect_xx = (lame.lambda + 2.0 * lame.mu) * 1e-3;
            assert!((s[0] - expect_xx).abs() < 1e-9);
            assert!((s[1] - lame.lambda * 1e-3).abs() < 1e-9);
            assert!(s[3].abs() < 1e-12 && s[4].abs() < 1e-12 && s[5].abs() < 1e-12);
        }
    }

    #[test]
    fn load_weights_sum_to_one() {
        for q in [false, true] {
            assert!((body_load_weights(q).iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!((face_load_weights(q).iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn von_mises_of_uniaxial_and_pure_shear() {
        assert!((von_mises(&[20.0, 0.0, 0.0, 0.0, 0.0, 0.0]) - 20.0).abs() < 1e-12);
        assert!((von_mises(&[0.0, 0.0, 0.0, 0.0, 0.0, 10.0]) - 10.0 * 3f64.sqrt()).abs() < 1e-12);
    }
}
