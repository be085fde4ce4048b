//! Refuses under-constrained cases before the factorisation: for every connected part, the supports must stop all
//! six rigid-body motions. A singular solve would otherwise return garbage or a bare "zero pivot".
use crate::element::{cross, sub};
use crate::error::FemError;
use crate::model::{Discretization, NodalBc};
use crate::tolerance::RIGID_MODE_REL;

/// For each part, the Gram matrix of the six rigid modes restricted to the held components must be non-singular.
pub fn check_rigid_modes(disc: &Discretization, bc: &NodalBc, used: &[bool]) -> Result<(), FemError> {
    let parts = disc.components;
    let mut lo = vec![[f64::INFINITY; 3]; parts];
    let mut hi = vec![[f64::NEG_INFINITY; 3]; parts];
    for (n, p) in disc.nodes.iter().enumerate() {
        if !used[n] {
            continue;
        }
        let c = disc.component[n] as usize;
        for k in 0..3 {
            lo[c][k] = lo[c][k].min(p[k]);
            hi[c][k] = hi[c][k].max(p[k]);
        }
    }
    let mut gram = vec![[[0.0f64; 6]; 6]; parts];
    for (n, p) in disc.nodes.iter().enumerate() {
        if !used[n] {
            continue;
        }
        let c = disc.component[n] as usize;
        let centre = [0, 1, 2].map(|k| 0.5 * (lo[c][k] + hi[c][k]));
        let size = crate::element::norm(sub(hi[c], lo[c])).max(f64::MIN_POSITIVE);
        // Rotations about the part's centre, scaled by its size, so all six modes have comparable magnitude.
        let r = sub(*p, centre).map(|x| x / size);
        for axis in 0..3 {
            if !bc.fixed[n][axis] {
                continue;
            }
            let mut row = [0.0; 6];
            row[axis] = 1.0;
            for k in 0..3 {
                let mut e = [0.0; 3];
                e[k] = 1.0;
                row[3 + k] = cross(e, r)[axis];
            }
            for i in 0..6 {
                for j in 0..6 {
                    gram[c][i][j] += row[i] * row[j];
                }
            }
        }
    }
    for (c, g) in gram.iter().enumerate() {
        if lo[c][0] > hi[c][0] {
            continue; // no used node: not a part of the solid
        }
        let eig = jacobi_eigenvalues(*g);
        let top = eig.iter().fold(0.0f64, |m, &v| m.max(v));
        let free = eig.iter().filter(|&&v| v <= RIGID_MODE_REL * top.max(1e-300)).count();
        let free_modes = if top == 0.0 { 6 } else { free };
        if free_modes > 0 {
            let near = [0, 1, 2].map(|k| 0.5 * (lo[c][k] + hi[c][k]));
            return Err(FemError::RigidBodyMotion { component: c, near, free_modes });
        }
    }
    Ok(())
}

/// Eigenvalues of a symmetric 6×6 matrix by cyclic Jacobi rotations.
fn jacobi_eigenvalues(mut a: [[f64; 6]; 6]) -> [f64; 6] {
    for _ in 0..100 {
        let off: f64 = (0..6)
            .flat_map(|i| (0..6).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let diag: f64 = (0..6).map(|i| a[i][i] * a[i][i]).sum();
        if off <= 1e-30 * diag.max(1e-300) {
            break;
        }
        for p in 0..6 {
            for q in p + 1..6 {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..6 {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..6 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    [0, 1, 2, 3, 4, 5].map(|i| a[i][i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_finds_known_eigenvalues() {
        let mut a = [[0.0; 6]; 6];
        for i in 0..6 {
            a[i][i] = 2.0;
            if i + 1 < 6 {
                a[i][i + 1] = -1.0;
                a[i + 1][i] = -1.0;
            }
        }
        let mut e = jacobi_eigenvalues(a);
        e.sort_by(f64::total_cmp);
        for (k, v) in e.iter().enumerate() {
            let exact = 2.0 - 2.0 * ((k + 1) as f64 * std::f64::consts::PI / 7.0).cos();
            assert!((v - exact).abs() < 1e-10, "{v} vs {exact}");
        }
    }
}
