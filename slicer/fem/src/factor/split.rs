//! The two-domain preconditioner: the node graph is cut by one separator `C` into halves `A` and `B`, and the
//! halves are factorised at the same time, one per core.
//!
//! Why: faer's supernodal Cholesky is left-looking, one supernode after the other, so on the shells we mesh it
//! keeps one core busy (the bench's 50k-tetrahedron shell: wall time equal to CPU time). With `C` ordered last, K is
//!
//! ```text
//!     ⎡ A    0    Aᶜ ⎤            L_A = chol ⎡ A    Aᶜ ⎤        S = C − Aᶜᵀ A⁻¹ Aᶜ − Bᶜᵀ B⁻¹ Bᶜ
//! K = ⎢ 0    B    Bᶜ ⎥                       ⎣ Aᶜᵀ  C  ⎦          = Ŝ_A + Ŝ_B − C
//!     ⎣ Aᶜᵀ  Bᶜᵀ  C  ⎦
//! ```
//!
//! where each half's factor is faer's sparse Cholesky of a principal submatrix of K (so it exists whenever K is
//! positive definite), and its last block `L_CC` gives that half's `Ŝ = L_CC L_CCᵀ = C − Aᶜᵀ A⁻¹ Aᶜ`. The
//! separator's Schur complement `S` is dense and small (a cross-section of the shell), factorised densely. One
//! dissection level also lowers the work: the halves' factors cost less than the whole's.
//!
//! Like the whole-matrix factor, this one is computed in single precision on the Jacobi-scaled matrix and used to
//! precondition conjugate gradients in double precision, so the answer is the double-precision solution to the
//! same tolerance; [`try_solve`] gives up (and the caller uses the whole-matrix path) wherever a step fails.
use std::time::Instant;

use faer::linalg::solvers::Solve;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Mat, Par, Side};

use super::{
    Lower, NodeGraph, Solved, SolverOptions, conjugate_gradients, factor_flops, factorise, jacobi_scale, residual,
};
use crate::tolerance::RESIDUAL_REL;

/// A separator with more unknowns than this makes the dense Schur complement too dear: the whole-matrix path
/// runs instead (a cross-section of a 1.2 mm shell has a few thousand).
const MAX_SEPARATOR_DOFS: usize = 6000;

/// A half after ordering: its unknowns in factor order, how many are interior, its symbolic factor, and its
/// principal submatrix (pattern and scaled values).
type Symbolic = (Vec<u32>, usize, SymbolicCholesky<u32>, SymbolicSparseColMat<u32>, Vec<f32>);

/// One half: its unknowns (then the separator's) in factor order, and its single-precision factor.
struct Half {
    /// Factor position → unknown of K, over the half's `interior` unknowns, then the separator's.
    dofs: Vec<u32>,
    interior: usize,
    symbolic: SymbolicCholesky<u32>,
    values: Vec<f32>,
}

/// The split and both halves' symbolic factors: what [`Prepared::solve`] needs, and what the choice between this
/// and the whole-matrix factor is made on.
pub(super) struct Prepared {
    separator: Vec<u32>,
    scale: Vec<f64>,
    halves: [Symbolic; 2],
    pub symbolic_s: f64,
}

impl Prepared {
    /// Multiply-adds of the costlier half's factorisation: the two run side by side, so this sets the time.
    pub fn larger_half_flops(&self) -> f64 {
        self.halves.iter().map(|h| factor_flops(&h.2)).fold(0.0, f64::max)
    }
}

/// Splits the node graph and orders and analyses both halves, or returns `None` when this matrix does not suit
/// the two-domain solve (not connected, no balanced separator, a separator too large).
#[allow(clippy::default_trait_access)]
pub(super) fn prepare(k: &Lower<'_>, n: usize) -> Option<Prepared> {
    let t0 = Instant::now();
    let graph = NodeGraph::new(k);
    let (a_nodes, c_nodes, b_nodes) = crate::dissection::split(&graph.graph())?;
    let unknowns = |compact: &[u32]| -> Vec<u32> {
        compact
            .iter()
            .flat_map(|&c| {
                let v = graph.nodes[c as usize] as usize;
                k.node_first[v]..k.node_first[v] + u32::from(k.node_count[v])
            })
            .collect()
    };
    let separator = unknowns(&c_nodes);
    if separator.len() > MAX_SEPARATOR_DOFS {
        return None;
    }
    let order_half = |side: &[u32]| crate::dissection::amd_order(&graph.graph(), side).ok();
    let (order_a, order_b) = rayon::join(|| order_half(&a_nodes), || order_half(&b_nodes));
    let (order_a, order_b) = (order_a?, order_b?);
    let scale = jacobi_scale(k, n);
    let symbolic_half = |order: &[u32]| -> Option<Symbolic> {
        let mut dofs = unknowns(order);
        let interior = dofs.len();
        dofs.extend_from_slice(&separator);
        // The submatrix is numbered in K's order (so its lower triangle is K's); the factor's order is `dofs`.
        let mut sorted: Vec<u32> = dofs.clone();
        sorted.sort_unstable();
        let (pattern, values) = submatrix(k, &scale, &sorted, n);
        let mut local = vec![u32::MAX; n];
        for (i, &d) in sorted.iter().enumerate() {
            local[d as usize] = i as u32;
        }
        let fwd: Vec<u32> = dofs.iter().map(|&d| local[d as usize]).collect();
        let mut inv = vec![0u32; fwd.len()];
        for (p, &l) in fwd.iter().enumerate() {
            inv[l as usize] = p as u32;
        }
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Lower,
            SymmetricOrdering::Custom(PermRef::new_checked(&fwd, &inv, fwd.len())),
            Default::default(),
        )
        .ok()?;
        Some((dofs, interior, symbolic, pattern, values))
    };
    let (a, b) = rayon::join(|| symbolic_half(&order_a), || symbolic_half(&order_b));
    let (a, b) = (a?, b?);
    if [&a, &b].iter().any(|h| !matches!(h.2.raw(), SymbolicCholeskyRaw::Supernodal(_))) {
        return None;
    }
    Some(Prepared { separator, scale, halves: [a, b], symbolic_s: t0.elapsed().as_secs_f64() })
}

impl Prepared {
    /// Factorises both halves (side by side) and the separator's Schur complement, then runs CG; `None` when a
    /// factorisation fails or CG does not converge.
    #[allow(clippy::too_many_lines)]
    pub fn solve(self, k: &Lower<'_>, f: &[f64], options: &SolverOptions) -> Option<Solved> {
        let n = f.len();
        let Self { separator, scale, halves: [a, b], symbolic_s } = self;
        let t1 = Instant::now();
        let numeric_half = |(dofs, interior, symbolic, pattern, values): Symbolic| {
            let a = SparseColMatRef::<u32, f32>::new(pattern.as_ref(), &values);
            let l = factorise::<f32>(&symbolic, a, super::MIXED_PIVOT_FLOOR, Par::Seq).ok()?;
            Some(Half { dofs, interior, symbolic, values: l })
        };
        let (a, b) = rayon::join(|| numeric_half(a), || numeric_half(b));
        let halves = [a?, b?];
        let m = separator.len();
        // S = Ŝ_A + Ŝ_B − C, in double precision from the single-precision blocks.
        let mut schur = Mat::<f64>::zeros(m, m);
        for half in &halves {
            let lcc = separator_block(half, m);
            faer::linalg::matmul::matmul(
                schur.as_mut(),
                faer::Accum::Add,
                lcc.as_ref(),
                lcc.transpose(),
                1.0,
                faer::get_global_parallelism(),
            );
        }
        let mut position = vec![u32::MAX; n];
        for (t, &d) in separator.iter().enumerate() {
            position[d as usize] = t as u32;
        }
        for (j, &d) in separator.iter().enumerate() {
            let col = d as usize;
            for s in k.col_ptr[col] as usize..k.col_ptr[col + 1] as usize {
                let row = k.row_idx[s] as usize;
                let i = position[row];
                if i != u32::MAX {
                    let v = k.values[s] * scale[row] * scale[col];
                    let i = i as usize;
                    schur[(i, j)] -= v;
                    if i != j {
                        schur[(j, i)] -= v;
                    }
                }
            }
        }
        let schur = schur.llt(Side::Lower).ok()?;
        let flops = halves.iter().map(|h| factor_flops(&h.symbolic)).sum::<f64>() + (m as f64).powi(3) / 3.0;
        let factor_nnz = halves.iter().map(|h| h.values.len()).sum::<usize>() + m * (m + 1) / 2;
        let numeric_s = t1.elapsed().as_secs_f64();

        let t2 = Instant::now();
        let precondition = |r: &[f64], z: &mut [f64]| {
            let forward = |half: &Half| {
                let mut w = vec![0.0f32; half.dofs.len()];
                for (p, &d) in half.dofs[..half.interior].iter().enumerate() {
                    w[p] = (r[d as usize] * scale[d as usize]) as f32;
                }
                partial_forward(half, &mut w);
                w
            };
            let (mut wa, mut wb) = rayon::join(|| forward(&halves[0]), || forward(&halves[1]));
            let mut g = Mat::<f64>::from_fn(m, 1, |t, _| {
                let d = separator[t] as usize;
                r[d] * scale[d] + f64::from(wa[halves[0].interior + t]) + f64::from(wb[halves[1].interior + t])
            });
            schur.solve_in_place(g.as_mut());
            let backward = |half: &Half, w: &mut Vec<f32>| {
                for t in 0..m {
                    w[half.interior + t] = g[(t, 0)] as f32;
                }
                partial_backward(half, w);
            };
            rayon::join(|| backward(&halves[0], &mut wa), || backward(&halves[1], &mut wb));
            for (half, w) in [(&halves[0], &wa), (&halves[1], &wb)] {
                for (p, &d) in half.dofs[..half.interior].iter().enumerate() {
                    z[d as usize] = f64::from(w[p]) * scale[d as usize];
                }
            }
            for (t, &d) in separator.iter().enumerate() {
                z[d as usize] = g[(t, 0)] * scale[d as usize];
            }
        };
        let cg = conjugate_gradients(k, f, precondition, options.cg_tolerance, options.cg_max_iterations);
        if !cg.converged {
            return None;
        }
        let relative_residual = residual(k, &cg.u, f);
        if relative_residual > RESIDUAL_REL {
            return None;
        }
        Some(Solved {
            u: cg.u,
            relative_residual,
            factor_nnz,
            factor_flops: flops,
            symbolic_s,
            numeric_s,
            solve_s: t2.elapsed().as_secs_f64(),
            iterations: cg.iterations,
            separator_dofs: m,
        })
    }
}

/// K's principal submatrix on the unknowns `sorted` (ascending), Jacobi-scaled and rounded to single precision,
/// numbered in order.
fn submatrix(k: &Lower<'_>, scale: &[f64], sorted: &[u32], n: usize) -> (SymbolicSparseColMat<u32>, Vec<f32>) {
    let mut local = vec![u32::MAX; n];
    for (i, &d) in sorted.iter().enumerate() {
        local[d as usize] = i as u32;
    }
    let mut col_ptr = Vec::with_capacity(sorted.len() + 1);
    let mut row_idx = Vec::new();
    let mut values = Vec::new();
    col_ptr.push(0u32);
    for &d in sorted {
        let col = d as usize;
        for s in k.col_ptr[col] as usize..k.col_ptr[col + 1] as usize {
            let row = k.row_idx[s] as usize;
            let l = local[row];
            if l != u32::MAX {
                row_idx.push(l);
                values.push((k.values[s] * scale[row] * scale[col]) as f32);
            }
        }
        col_ptr.push(row_idx.len() as u32);
    }
    let m = sorted.len();
    (SymbolicSparseColMat::new_checked(m, m, col_ptr, None, row_idx), values)
}

/// One supernode of a half's factor: its first and past-the-last column, the rows below its diagonal block, and
/// its values (column-major, `ncols + below.len()` rows).
struct Supernode<'a> {
    start: usize,
    end: usize,
    below: &'a [u32],
    block: &'a [f32],
}

impl Supernode<'_> {
    fn ncols(&self) -> usize {
        self.end - self.start
    }

    /// Column `j` (from the supernode's first) over all its rows.
    fn column(&self, j: usize) -> &[f32] {
        let nrows = self.ncols() + self.below.len();
        &self.block[j * nrows..(j + 1) * nrows]
    }
}

/// The supernodes of a half's factor, in elimination order (empty if the factor is not supernodal).
fn supernodes(half: &Half) -> Vec<Supernode<'_>> {
    let SymbolicCholeskyRaw::Supernodal(s) = half.symbolic.raw() else { return Vec::new() };
    let (begin, end) = (s.supernode_begin(), s.supernode_end());
    let (rows_ptr, vals_ptr, rows) = (s.col_ptr_for_row_idx(), s.col_ptr_for_val(), s.row_idx());
    (0..s.n_supernodes())
        .map(|sn| Supernode {
            start: begin[sn] as usize,
            end: end[sn] as usize,
            below: &rows[rows_ptr[sn] as usize..rows_ptr[sn + 1] as usize],
            block: &half.values[vals_ptr[sn] as usize..vals_ptr[sn + 1] as usize],
        })
        .collect()
}

/// The factor's last `m` columns (the separator's rows and columns) as a dense lower-triangular matrix.
fn separator_block(half: &Half, m: usize) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(m, m);
    let first = half.interior;
    for sn in supernodes(half).iter().filter(|sn| sn.end > first) {
        let ncols = sn.ncols();
        for col in sn.start.max(first)..sn.end {
            let j = col - sn.start;
            for (r, &v) in sn.column(j).iter().enumerate().skip(j) {
                let row = if r < ncols { sn.start + r } else { sn.below[r - ncols] as usize };
                out[(row - first, col - first)] = f64::from(v);
            }
        }
    }
    out
}

/// Forward substitution with the factor's interior columns only: afterwards `w`'s interior holds `L_A⁻¹ w_A` and
/// its separator part has had `L_CA (L_A⁻¹ w_A)` subtracted.
fn partial_forward(half: &Half, w: &mut [f32]) {
    let mut below = Vec::new();
    for sn in supernodes(half).iter().take_while(|sn| sn.start < half.interior) {
        let (start, end, ncols) = (sn.start, sn.end, sn.ncols());
        below.clear();
        below.resize(sn.below.len(), 0.0f32);
        for j in 0..end.min(half.interior) - start {
            let column = sn.column(j);
            let xj = w[start + j] / column[j];
            w[start + j] = xj;
            for (wi, &l) in w[start + j + 1..end].iter_mut().zip(&column[j + 1..ncols]) {
                *wi -= l * xj;
            }
            for (bi, &l) in below.iter_mut().zip(&column[ncols..]) {
                *bi += l * xj;
            }
        }
        for (&row, &b) in sn.below.iter().zip(&below) {
            w[row as usize] -= b;
        }
    }
}

/// Back substitution with the factor's interior columns only, the separator part of `w` already solved.
fn partial_backward(half: &Half, w: &mut [f32]) {
    let mut gathered = Vec::new();
    for sn in supernodes(half).iter().rev().filter(|sn| sn.start < half.interior) {
        let (start, end, ncols) = (sn.start, sn.end, sn.ncols());
        gathered.clear();
        gathered.extend(sn.below.iter().map(|&row| w[row as usize]));
        for j in (0..end.min(half.interior) - start).rev() {
            let column = sn.column(j);
            let top = dot(&column[j + 1..ncols], &w[start + j + 1..end]);
            let bottom = dot(&column[ncols..], &gathered);
            w[start + j] = (w[start + j] - top - bottom) / column[j];
        }
    }
}

/// A dot product in eight lanes, so the compiler can keep it in SIMD registers.
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let (ac, bc) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ar, br) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        for l in 0..8 {
            lanes[l] += x[l] * y[l];
        }
    }
    lanes.iter().sum::<f32>() + ar.iter().zip(br).map(|(x, y)| x * y).sum::<f32>()
}
