//! A sparse symmetric positive definite system, factored once (faer's sparse Cholesky with its fill-reducing
//! ordering) and solved for many right-hand sides: ARAP's global step has the same matrix every iteration.
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

use crate::ParamError;

pub(crate) struct Spd {
    llt: Llt<u32, f64>,
    n: usize,
}

impl std::fmt::Debug for Spd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Spd").field("n", &self.n).finish_non_exhaustive()
    }
}

impl Spd {
    /// Factors the matrix whose entries are the sums of `entries` (row, column, value) with row ≥ column: only the
    /// lower triangle is read.
    pub(crate) fn new(n: usize, entries: &[(u32, u32, f64)]) -> Result<Self, ParamError> {
        let triplets: Vec<Triplet<u32, u32, f64>> =
            entries.iter().filter(|e| e.0 >= e.1).map(|&(r, c, v)| Triplet::new(r, c, v)).collect();
        let matrix = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, &triplets)
            .map_err(|e| ParamError::Solver(format!("matrix assembly: {e:?}")))?;
        let llt = matrix
            .sp_cholesky(Side::Lower)
            .map_err(|e| ParamError::Solver(format!("Cholesky factorisation (matrix not positive definite): {e:?}")))?;
        Ok(Self { llt, n })
    }

    /// Solves for two right-hand sides at once (u and v), in place.
    pub(crate) fn solve2(&self, u: &mut [f64], v: &mut [f64]) -> Result<(), ParamError> {
        let mut rhs = Mat::<f64>::from_fn(self.n, 2, |i, j| if j == 0 { u[i] } else { v[i] });
        self.llt.solve_in_place(rhs.as_mut());
        for i in 0..self.n {
            u[i] = rhs[(i, 0)];
            v[i] = rhs[(i, 1)];
        }
        if u.iter().chain(v.iter()).all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(ParamError::Solver("the solve produced non-finite values".into()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_entries_add_up() {
        // [[2, -1], [-1, 2]] given as 1 + 1 on the diagonal.
        let spd = Spd::new(2, &[(0, 0, 1.0), (0, 0, 1.0), (1, 1, 2.0), (1, 0, -1.0), (0, 1, -1.0)]).unwrap();
        let (mut u, mut v) = (vec![1.0, 0.0], vec![0.0, 3.0]);
        spd.solve2(&mut u, &mut v).unwrap();
        assert!((u[0] - 2.0 / 3.0).abs() < 1e-12 && (u[1] - 1.0 / 3.0).abs() < 1e-12);
        assert!((v[0] - 1.0).abs() < 1e-12 && (v[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn an_indefinite_matrix_is_an_error() {
        assert!(Spd::new(2, &[(0, 0, 1.0), (1, 1, -1.0)]).is_err());
    }
}
