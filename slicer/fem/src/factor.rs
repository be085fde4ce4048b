//! The sparse symmetric solve behind [`crate::solve`]: a fill-reducing ordering, faer's Cholesky factorisation in
//! double precision (direct) or single precision (a preconditioner for conjugate gradients in double precision),
//! and the residual check.
//!
//! Why single precision is offered: the factorisation is the dominant cost, and faer's dense kernels do twice the
//! multiply-adds per SIMD instruction and move half the bytes in `f32`. The factor of `K` rounded to `f32` is
//! `K + δK` with `‖δK‖` about `ε₃₂ ‖K‖`, so as a preconditioner it leaves CG only the few stiffness modes softer
//! than that to clean up; the answer is still the double-precision solution to `cg_tolerance`. Where the
//! single-precision factorisation breaks down (a pivot lost to rounding) or CG stalls, the double-precision direct
//! solve runs instead, so the option can cost time but never accuracy.
use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::{
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Side};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

mod split;

use crate::error::FemError;
use crate::tolerance::RESIDUAL_REL;

/// The fill-reducing ordering handed to the symbolic factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ordering {
    /// faer's AMD on the scalar matrix (one vertex per unknown).
    ScalarAmd,
    /// AMD on the node graph (one vertex per node, about a ninth of the scalar matrix's entries), each node's
    /// unknowns kept together. Default: the same fill within a few per cent, the ordering several times faster.
    #[default]
    NodeAmd,
}

/// Precision of the numeric factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    /// Double-precision Cholesky, then one direct solve.
    Double,
    /// Single-precision Cholesky as a preconditioner of double-precision conjugate gradients (falls back to
    /// [`Precision::Double`] when it breaks down or stalls).
    #[default]
    Mixed,
}

/// Options of [`crate::solve::solve_with`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
#[non_exhaustive]
pub struct SolverOptions {
    pub ordering: Ordering,
    pub precision: Precision,
    /// CG stops when ‖K u − f‖ / ‖f‖ is below this (default 1e-10; the direct solve reaches about 1e-13).
    pub cg_tolerance: f64,
    /// CG steps before falling back to the double-precision factorisation (default 60).
    pub cg_max_iterations: usize,
    /// [`Precision::Mixed`] is used only for factorisations of at least this many multiply-adds (default 2e10):
    /// below it the CG steps cost more than single precision saves (bench: 6.9 G, 1.43 s direct against 1.68 s
    /// mixed; 95 G, 13.9 s against 10.1 s).
    pub mixed_min_flops: f64,
    /// With [`Precision::Mixed`], systems of at least this many unknowns are first tried with the two-domain
    /// preconditioner (`split.rs`: the halves factorised in parallel), the whole-matrix path being the fallback.
    /// Default 100 000; `usize::MAX` turns it off.
    pub split_min_dofs: usize,
    /// The two-domain solve is taken only when the larger half's factorisation needs this many times fewer
    /// multiply-adds than the whole matrix's (AMD's estimate). Default 1.25: on 2 cores 58 G against 95 G on the
    /// bench's 50k shell took 2.2–2.5 s against 3.5 s (idle machine), while 141 G against 137 G on the two-layer
    /// shell and 219 G against 264 G on the solid box were slower than the whole.
    pub split_min_advantage: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            ordering: Ordering::default(),
            precision: Precision::default(),
            cg_tolerance: 1e-10,
            cg_max_iterations: 60,
            mixed_min_flops: 2e10,
            split_min_dofs: 100_000,
            split_min_advantage: 1.25,
        }
    }
}

/// The lower triangle of K in CSC with node-major unknowns, and the node graph it came from.
pub(crate) struct Lower<'a> {
    pub col_ptr: &'a [u32],
    pub row_idx: &'a [u32],
    pub values: &'a [f64],
    /// Per node: its first unknown and how many it has (0 for a node without unknowns).
    pub node_first: &'a [u32],
    pub node_count: &'a [u8],
    /// Per node, CSR: the higher-numbered neighbours that carry unknowns.
    pub up_ptr: &'a [usize],
    pub up_node: &'a [u32],
}

/// What the solve produced and what it cost.
pub(crate) struct Solved {
    pub u: Vec<f64>,
    pub relative_residual: f64,
    pub factor_nnz: usize,
    pub factor_flops: f64,
    pub symbolic_s: f64,
    pub numeric_s: f64,
    pub solve_s: f64,
    pub iterations: usize,
    pub separator_dofs: usize,
}

fn solver_err(what: &str, e: &dyn std::fmt::Debug) -> FemError {
    FemError::Solver { detail: format!("{what}: {e:?}") }
}

/// Orders, factorises and solves `K u = f`.
// faer's parameter structs live deep in its module tree; their defaults read better as `Default::default()`.
#[allow(clippy::default_trait_access)]
pub(crate) fn factor_and_solve(k: &Lower<'_>, f: &[f64], options: &SolverOptions) -> Result<Solved, FemError> {
    let n = f.len();
    let t0 = Instant::now();
    let (perm, prepared) = match options.ordering {
        Ordering::ScalarAmd => (None, None),
        Ordering::NodeAmd if options.precision == Precision::Mixed && n >= options.split_min_dofs => {
            let (whole, prepared) = rayon::join(|| node_amd(k, n), || split::prepare(k, n));
            (Some(whole?), prepared)
        }
        Ordering::NodeAmd => (Some(node_amd(k, n)?), None),
    };
    if let (Some((_, _, whole_flops)), Some(prepared)) = (&perm, prepared) {
        // The halves run side by side, but the split costs a Schur complement and usually a few more multiply-
        // adds in all: it is taken when the larger half is clearly cheaper than the whole.
        if prepared.larger_half_flops() * options.split_min_advantage < *whole_flops {
            if let Some(mut solved) = prepared.solve(k, f, options) {
                solved.symbolic_s = t0.elapsed().as_secs_f64() - solved.numeric_s - solved.solve_s;
                return Ok(solved);
            }
        }
    }
    let pattern = SymbolicSparseColMat::<u32>::new_checked(n, n, k.col_ptr.to_vec(), None, k.row_idx.to_vec());
    let perm = perm.map(|(fwd, inv, _)| (fwd, inv));
    let ordering = match &perm {
        None => SymmetricOrdering::Amd,
        Some((fwd, inv)) => SymmetricOrdering::Custom(PermRef::new_checked(fwd, inv, n)),
    };
    let symbolic = factorize_symbolic_cholesky(pattern.as_ref(), Side::Lower, ordering, Default::default())
        .map_err(|e| solver_err("symbolic factorisation", &e))?;
    let factor_flops = factor_flops(&symbolic);
    let symbolic_s = t0.elapsed().as_secs_f64();
    let k_ref = SparseColMatRef::<u32, f64>::new(pattern.as_ref(), k.values);
    let mut out = Solved {
        u: Vec::new(),
        relative_residual: f64::NAN,
        factor_nnz: symbolic.len_val(),
        factor_flops,
        symbolic_s,
        numeric_s: 0.0,
        solve_s: 0.0,
        iterations: 0,
        separator_dofs: 0,
    };
    if options.precision == Precision::Mixed && factor_flops >= options.mixed_min_flops {
        let t1 = Instant::now();
        // Symmetric Jacobi scaling first: unit diagonal, so single precision's range is spent evenly and the
        // pivot threshold below is relative.
        let scale = jacobi_scale(k, n);
        let scale_ref = &scale;
        let values32: Vec<f32> = (0..n)
            .into_par_iter()
            .flat_map_iter(|j| {
                let range = k.col_ptr[j] as usize..k.col_ptr[j + 1] as usize;
                let sj = scale[j];
                range.map(move |s| (k.values[s] * sj * scale_ref[k.row_idx[s] as usize]) as f32)
            })
            .collect();
        let k32 = SparseColMatRef::<u32, f32>::new(pattern.as_ref(), &values32);
        let factored = factorise::<f32>(&symbolic, k32, MIXED_PIVOT_FLOOR, faer::get_global_parallelism());
        out.numeric_s = t1.elapsed().as_secs_f64();
        if let Ok(l32) = factored {
            let t2 = Instant::now();
            let precondition = |r: &[f64], z: &mut [f64]| {
                let mut rhs = Mat::<f32>::from_fn(n, 1, |i, _| (r[i] * scale[i]) as f32);
                solve_in_place(&symbolic, &l32, &mut rhs);
                for (i, zi) in z.iter_mut().enumerate() {
                    *zi = f64::from(rhs[(i, 0)]) * scale[i];
                }
            };
            let cg = conjugate_gradients(k, f, precondition, options.cg_tolerance, options.cg_max_iterations);
            out.solve_s = t2.elapsed().as_secs_f64();
            out.iterations = cg.iterations;
            if cg.converged {
                out.u = cg.u;
                out.relative_residual = residual(k, &out.u, f);
                if out.relative_residual <= RESIDUAL_REL {
                    return Ok(out);
                }
            }
        }
        // Single precision was not enough for this matrix: the double-precision direct solve decides.
    }
    let t1 = Instant::now();
    let l = factorise::<f64>(&symbolic, k_ref, 0.0, faer::get_global_parallelism())
        .map_err(|detail| FemError::Singular { detail })?;
    out.numeric_s += t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| f[i]);
    solve_in_place(&symbolic, &l, &mut rhs);
    out.u = (0..n).map(|i| rhs[(i, 0)]).collect();
    out.solve_s += t2.elapsed().as_secs_f64();
    out.relative_residual = residual(k, &out.u, f);
    if out.relative_residual.is_nan() || out.relative_residual > RESIDUAL_REL {
        return Err(FemError::Singular {
            detail: format!("relative residual {:e} after the solve", out.relative_residual),
        });
    }
    Ok(out)
}

/// In the single-precision factor of the unit-diagonal matrix, a pivot at or below this is rounding noise (the
/// true one is softer than single precision resolves) and is replaced by it: the factor stays a positive-definite
/// preconditioner, and CG makes up for the few modes it gets wrong.
const MIXED_PIVOT_FLOOR: f64 = 1e-5;

/// `diag(K)^(-1/2)`.
fn jacobi_scale(k: &Lower<'_>, n: usize) -> Vec<f64> {
    (0..n)
        .into_par_iter()
        .map(|j| {
            // Node-major columns list their diagonal first.
            let d = k.values[k.col_ptr[j] as usize];
            if d > 0.0 { 1.0 / d.sqrt() } else { 1.0 }
        })
        .collect()
}

/// The numeric factor's values; pivots at or below `floor` (when positive) are replaced by it.
#[allow(clippy::default_trait_access)]
fn factorise<T: faer::traits::ComplexField<Real = T> + Copy>(
    symbolic: &SymbolicCholesky<u32>,
    a: SparseColMatRef<'_, u32, T>,
    floor: f64,
    par: faer::Par,
) -> Result<Vec<T>, String> {
    let mut values = Vec::new();
    values.try_reserve_exact(symbolic.len_val()).map_err(|e| format!("factor storage: {e}"))?;
    values.resize(symbolic.len_val(), T::zero_impl());
    let mut mem = MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<T>(par, Default::default()))
        .map_err(|e| format!("workspace: {e:?}"))?;
    symbolic
        .factorize_numeric_llt(
            &mut values,
            a,
            Side::Lower,
            LltRegularization {
                dynamic_regularization_delta: T::from_f64_impl(floor),
                dynamic_regularization_epsilon: T::from_f64_impl(floor),
            },
            par,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|e| format!("{e:?}"))?;
    Ok(values)
}

fn solve_in_place<T: faer::traits::ComplexField + Copy>(
    symbolic: &SymbolicCholesky<u32>,
    values: &[T],
    rhs: &mut Mat<T>,
) {
    let par = faer::get_global_parallelism();
    let llt = faer::sparse::linalg::cholesky::LltRef::new(symbolic, values);
    let mut mem = MemBuffer::new(symbolic.solve_in_place_scratch::<T>(1, par));
    llt.solve_in_place_with_conj(Conj::No, rhs.as_mut(), par, MemStack::new(&mut mem));
}

/// AMD on the node graph, expanded to the unknowns (each node's unknowns consecutive, in their own order).
/// AMD of the node graph expanded to the unknowns (forward and inverse permutations), with AMD's estimate of the
/// factorisation's multiply-adds scaled from nodes to their unknowns.
fn node_amd(k: &Lower<'_>, n: usize) -> Result<(Vec<u32>, Vec<u32>, f64), FemError> {
    let nodes: Vec<u32> = (0..k.node_count.len() as u32).filter(|&v| k.node_count[v as usize] > 0).collect();
    let mut compact = vec![u32::MAX; k.node_count.len()];
    for (i, &v) in nodes.iter().enumerate() {
        compact[v as usize] = i as u32;
    }
    let m = nodes.len();
    let mut col_ptr = Vec::with_capacity(m + 1);
    let mut row_idx = Vec::with_capacity(k.up_node.len() + m);
    col_ptr.push(0u32);
    for &v in &nodes {
        row_idx.push(compact[v as usize]);
        row_idx.extend(k.up_node[k.up_ptr[v as usize]..k.up_ptr[v as usize + 1]].iter().map(|&w| compact[w as usize]));
        col_ptr.push(row_idx.len() as u32);
    }
    let graph = SymbolicSparseColMatRef::new_checked(m, m, &col_ptr, None, &row_idx);
    let mut perm = vec![0u32; m];
    let mut perm_inv = vec![0u32; m];
    let mut mem = MemBuffer::try_new(amd::order_scratch::<u32>(m, row_idx.len()))
        .map_err(|e| solver_err("ordering workspace", &e))?;
    let count = amd::order(&mut perm, &mut perm_inv, graph, amd::Control::default(), MemStack::new(&mut mem))
        .map_err(|e| solver_err("node ordering", &e))?;
    // A node column of c entries stands for d unknowns' columns of about d·c entries each: d³ c², with d the
    // mean number of unknowns per node; AMD counts c(c+1)/2 per column.
    let d = n as f64 / m.max(1) as f64;
    let flops = 2.0 * d.powi(3) * count.n_mult_subs_ldl;
    let mut fwd = Vec::with_capacity(n);
    for &c in &perm {
        let v = nodes[c as usize] as usize;
        fwd.extend(k.node_first[v]..k.node_first[v] + u32::from(k.node_count[v]));
    }
    let mut inv = vec![0u32; n];
    for (i, &d) in fwd.iter().enumerate() {
        inv[d as usize] = i as u32;
    }
    Ok((fwd, inv, flops))
}

/// The node graph of K: its nodes that carry unknowns (compact index → node) and their symmetric adjacency in CSR
/// form over compact indices.
pub(crate) struct NodeGraph {
    pub nodes: Vec<u32>,
    pub ptr: Vec<usize>,
    pub adj: Vec<u32>,
}

impl NodeGraph {
    pub fn new(k: &Lower<'_>) -> Self {
        let nodes: Vec<u32> = (0..k.node_count.len() as u32).filter(|&v| k.node_count[v as usize] > 0).collect();
        let mut compact = vec![u32::MAX; k.node_count.len()];
        for (i, &v) in nodes.iter().enumerate() {
            compact[v as usize] = i as u32;
        }
        let m = nodes.len();
        // Both directions of every upper edge.
        let mut degree = vec![0usize; m];
        for (i, &v) in nodes.iter().enumerate() {
            for &w in &k.up_node[k.up_ptr[v as usize]..k.up_ptr[v as usize + 1]] {
                degree[i] += 1;
                degree[compact[w as usize] as usize] += 1;
            }
        }
        let mut ptr = vec![0usize; m + 1];
        for i in 0..m {
            ptr[i + 1] = ptr[i] + degree[i];
        }
        let mut fill = ptr.clone();
        let mut adj = vec![0u32; ptr[m]];
        for (i, &v) in nodes.iter().enumerate() {
            for &w in &k.up_node[k.up_ptr[v as usize]..k.up_ptr[v as usize + 1]] {
                let j = compact[w as usize] as usize;
                adj[fill[i]] = j as u32;
                fill[i] += 1;
                adj[fill[j]] = i as u32;
                fill[j] += 1;
            }
        }
        Self { nodes, ptr, adj }
    }

    pub fn graph(&self) -> crate::dissection::Graph<'_> {
        crate::dissection::Graph { ptr: &self.ptr, adj: &self.adj }
    }
}

/// Σ (column count)² over the factor: the multiply-adds of a left-looking or multifrontal factorisation.
fn factor_flops(symbolic: &SymbolicCholesky<u32>) -> f64 {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(s) => {
            let (begin, end, rows) = (s.supernode_begin(), s.supernode_end(), s.col_ptr_for_row_idx());
            (0..s.n_supernodes())
                .map(|k| {
                    let below = (rows[k + 1] - rows[k]) as f64;
                    (0..end[k] - begin[k]).map(|j| (f64::from(j) + 1.0 + below).powi(2)).sum::<f64>()
                })
                .sum()
        }
        SymbolicCholeskyRaw::Simplicial(s) => {
            let ptr = s.col_ptr();
            (0..s.ncols()).map(|j| f64::from(ptr[j + 1] - ptr[j]).powi(2)).sum()
        }
    }
}

/// `K u` with K stored as its lower triangle; the columns are split between the threads, each adding into its own
/// vector, so no two threads write the same entry.
fn multiply(k: &Lower<'_>, u: &[f64], out: &mut [f64]) {
    let n = u.len();
    // A fixed number of parts, not one per thread: the sums come out the same on any machine.
    let parts = MULTIPLY_PARTS;
    let chunk = n.div_ceil(parts);
    let partial: Vec<Vec<f64>> = (0..parts)
        .into_par_iter()
        .map(|p| {
            let mut ku = vec![0.0; n];
            for j in p * chunk..((p + 1) * chunk).min(n) {
                let uj = u[j];
                let mut sum = 0.0;
                for s in k.col_ptr[j] as usize..k.col_ptr[j + 1] as usize {
                    let i = k.row_idx[s] as usize;
                    let v = k.values[s];
                    ku[i] += v * uj;
                    if i != j {
                        sum += v * u[i];
                    }
                }
                ku[j] += sum;
            }
            ku
        })
        .collect();
    out.par_iter_mut().enumerate().for_each(|(i, o)| *o = partial.iter().map(|p| p[i]).sum());
}

/// ‖K u − f‖ / ‖f‖ with K stored as its lower triangle.
fn residual(k: &Lower<'_>, u: &[f64], f: &[f64]) -> f64 {
    let mut ku = vec![0.0; u.len()];
    multiply(k, u, &mut ku);
    let r: Vec<f64> = ku.iter().zip(f).map(|(a, b)| a - b).collect();
    let (r2, f2) = (dot(&r, &r), dot(f, f));
    (r2 / f2.max(f64::MIN_POSITIVE)).sqrt()
}

struct Cg {
    u: Vec<f64>,
    iterations: usize,
    converged: bool,
}

/// Parts of the matrix-vector product, and entries per partial sum of a dot product: fixed, so that results do not
/// depend on the thread count or on rayon's splitting.
const MULTIPLY_PARTS: usize = 4;
const DOT_CHUNK: usize = 8192;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(DOT_CHUNK)
        .zip(b.par_chunks(DOT_CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum())
        .collect();
    partial.iter().sum()
}

/// Preconditioned conjugate gradients from u = 0.
fn conjugate_gradients(
    k: &Lower<'_>,
    f: &[f64],
    precondition: impl Fn(&[f64], &mut [f64]),
    tolerance: f64,
    max_iterations: usize,
) -> Cg {
    let n = f.len();
    let f_norm = dot(f, f).sqrt();
    let mut u = vec![0.0; n];
    let mut r = f.to_vec();
    let mut z = vec![0.0; n];
    precondition(&r, &mut z);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut kp = vec![0.0; n];
    for it in 1..=max_iterations {
        multiply(k, &p, &mut kp);
        let pkp = dot(&p, &kp);
        if !(pkp.is_finite() && pkp > 0.0 && rz.is_finite()) {
            return Cg { u, iterations: it, converged: false };
        }
        let alpha = rz / pkp;
        u.par_iter_mut().zip(&p).for_each(|(ui, pi)| *ui += alpha * pi);
        r.par_iter_mut().zip(&kp).for_each(|(ri, ki)| *ri -= alpha * ki);
        if dot(&r, &r).sqrt() <= tolerance * f_norm {
            return Cg { u, iterations: it, converged: true };
        }
        precondition(&r, &mut z);
        let rz_next = dot(&r, &z);
        let beta = rz_next / rz;
        rz = rz_next;
        p.par_iter_mut().zip(&z).for_each(|(pi, zi)| *pi = zi + beta * *pi);
    }
    Cg { u, iterations: max_iterations, converged: false }
}
