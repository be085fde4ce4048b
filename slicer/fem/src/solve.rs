//! Assembly of the stiffness matrix (lower triangle, CSC), the rigid-body check, the sparse Cholesky solve and the
//! stress recovery.
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::element::{Lame, barycentric_gradients, node_barycentric, stiffness, stress_at, von_mises};
use crate::error::FemError;
use crate::factor::{Lower, SolverOptions, factor_and_solve};
use crate::model::{Discretization, Elastic, NodalBc};
use crate::rigid::check_rigid_modes;

/// Times and sizes of one solve.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SolveStats {
    pub nodes: usize,
    pub elements: usize,
    /// Free degrees of freedom (unknowns).
    pub dofs: usize,
    /// Stored entries of the lower triangle of K.
    pub nnz: usize,
    /// Stored entries of the Cholesky factor (fill-in included).
    pub factor_nnz: usize,
    /// Multiply-adds of the numeric factorisation, Σ over the factor's columns of (entries in the column)².
    #[serde(default)]
    pub factor_flops: f64,
    pub assembly_s: f64,
    pub symbolic_s: f64,
    pub numeric_s: f64,
    /// Triangular solves and stress recovery.
    pub recovery_s: f64,
    /// Everything from assembly to stresses.
    pub total_s: f64,
    /// ‖K u − f‖ / ‖f‖.
    pub relative_residual: f64,
    /// Conjugate-gradient steps after a single-precision factorisation (0 for the double-precision direct solve).
    #[serde(default)]
    pub iterations: usize,
    /// Unknowns on the separator of the two-domain preconditioner (0 when the whole matrix was factorised).
    #[serde(default)]
    pub separator_dofs: usize,
}

/// Displacements and stresses on the nodes of a discretisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub displacement: Vec<[f64; 3]>,
    /// Von Mises stress averaged over the elements around each node (MPa).
    pub nodal_von_mises: Vec<f64>,
    /// Von Mises stress at each element's centroid (MPa).
    pub element_von_mises: Vec<f64>,
    pub stats: SolveStats,
}

/// Where each node's free components sit among the unknowns.
struct DofMap {
    /// First unknown of the node (meaningful only when it has any free component).
    first: Vec<u32>,
    free: Vec<[bool; 3]>,
    count: usize,
}

impl DofMap {
    fn new(bc: &NodalBc, used: &[bool]) -> Self {
        let mut first = vec![0; used.len()];
        let mut free = vec![[false; 3]; used.len()];
        let mut count = 0u32;
        for n in 0..used.len() {
            first[n] = count;
            if used[n] {
                for c in 0..3 {
                    if !bc.fixed[n][c] {
                        free[n][c] = true;
                        count += 1;
                    }
                }
            }
        }
        Self { first, free, count: count as usize }
    }
    fn nfree(&self, n: usize) -> usize {
        self.free[n].iter().filter(|&&f| f).count()
    }
    /// Rank of component `c` among the node's free components.
    fn rank(&self, n: usize, c: usize) -> usize {
        self.free[n][..c].iter().filter(|&&f| f).count()
    }
}

/// The lower-triangular pattern: node-major unknowns, so each column lists first the rest of its own node's
/// unknowns, then those of each higher-numbered neighbour in order.
struct Pattern {
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    /// Per node: neighbours with a higher number that carry unknowns (CSR), and the running count of their unknowns.
    up_ptr: Vec<usize>,
    up_node: Vec<u32>,
    up_off: Vec<u32>,
}

impl Pattern {
    fn new(disc: &Discretization, dofs: &DofMap) -> Self {
        let nn = disc.nodes.len();
        let npe = disc.nodes_per_element();
        // Elements around each node (CSR).
        let mut deg = vec![0usize; nn + 1];
        for &n in &disc.conn {
            deg[n as usize + 1] += 1;
        }
        for i in 0..nn {
            deg[i + 1] += deg[i];
        }
        let mut fill = deg.clone();
        let mut around = vec![0u32; disc.conn.len()];
        for (k, &n) in disc.conn.iter().enumerate() {
            around[fill[n as usize]] = (k / npe) as u32;
            fill[n as usize] += 1;
        }
        let ups: Vec<Vec<u32>> = (0..nn)
            .into_par_iter()
            .map(|n| {
                let mut v: Vec<u32> = around[deg[n]..deg[n + 1]]
                    .iter()
                    .flat_map(|&e| disc.element(e as usize).iter().copied())
                    .filter(|&m| m as usize > n && dofs.nfree(m as usize) > 0)
                    .collect();
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect();
        let mut up_ptr = Vec::with_capacity(nn + 1);
        up_ptr.push(0);
        let mut up_node = Vec::new();
        let mut up_off = Vec::new();
        for u in &ups {
            let mut off = 0u32;
            for &m in u {
                up_node.push(m);
                up_off.push(off);
                off += dofs.nfree(m as usize) as u32;
            }
            up_ptr.push(up_node.len());
        }
        let mut col_ptr = Vec::with_capacity(dofs.count + 1);
        col_ptr.push(0u32);
        let mut row_idx = Vec::new();
        for n in 0..nn {
            let f = dofs.nfree(n);
            for r in 0..f {
                for rr in r..f {
                    row_idx.push(dofs.first[n] + rr as u32);
                }
                for &m in &up_node[up_ptr[n]..up_ptr[n + 1]] {
                    for k in 0..dofs.nfree(m as usize) {
                        row_idx.push(dofs.first[m as usize] + k as u32);
                    }
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        Self { col_ptr, row_idx, up_ptr, up_node, up_off }
    }
}

impl Pattern {
    /// Index of the first stored entry of node `n`'s columns (the end of the matrix for `n` = node count).
    fn node_start(&self, dofs: &DofMap, n: usize) -> usize {
        let col = if n < dofs.first.len() { dofs.first[n] as usize } else { dofs.count };
        self.col_ptr[col] as usize
    }

    /// Adds the 3×3 block of node pair (`row` >= `col`) to the stored lower triangle: one neighbour search per
    /// block rather than per entry.
    /// `values` holds the stored entries from index `base` on.
    fn add_block(
        &self,
        dofs: &DofMap,
        row: usize,
        col: usize,
        k: impl Fn(usize, usize) -> f64,
        values: &mut [f64],
        base: usize,
    ) {
        let offset = if row == col {
            None
        } else {
            let ups = &self.up_node[self.up_ptr[col]..self.up_ptr[col + 1]];
            let Ok(i) = ups.binary_search(&(row as u32)) else {
                return; // the row node carries no unknowns
            };
            Some(self.up_off[self.up_ptr[col] + i] as usize)
        };
        let own = dofs.nfree(col);
        for cc in 0..3 {
            if !dofs.free[col][cc] {
                continue;
            }
            let rcol = dofs.rank(col, cc);
            let start = self.col_ptr[dofs.first[col] as usize + rcol] as usize;
            for rc in 0..3 {
                if !dofs.free[row][rc] {
                    continue;
                }
                let rrow = dofs.rank(row, rc);
                let slot = match offset {
                    None if rrow >= rcol => start + rrow - rcol,
                    None => continue,
                    Some(off) => start + own - rcol + off + rrow,
                };
                values[slot - base] += k(rc, cc);
            }
        }
    }
}

/// Elements per batch whose stiffness is computed in parallel before the scatter: large enough to keep both cores
/// busy, small enough that the batch (900 values per quadratic element) stays in a few MB.
const BATCH: usize = 2048;

/// Solves the linear-elastic problem.
pub fn solve(disc: &Discretization, material: &Elastic, bc: &NodalBc) -> Result<Solution, FemError> {
    solve_with(disc, material, bc, &SolverOptions::default(), &dualtile_cancel::Cancel::never())
}

/// [`solve`] with a choice of ordering and factorisation precision, polling `cancel` per assembly batch and
/// between assembly and factorisation (the factorisation itself, inside faer, cannot be interrupted).
// faer's parameter structs (symbolic params, regularisation, Spec) live deep in its module tree; their defaults
// read better as `Default::default()`.
#[allow(clippy::default_trait_access)]
pub fn solve_with(
    disc: &Discretization,
    material: &Elastic,
    bc: &NodalBc,
    options: &SolverOptions,
    cancel: &dualtile_cancel::Cancel,
) -> Result<Solution, FemError> {
    material.validate()?;
    let t0 = Instant::now();
    let nn = disc.nodes.len();
    let mut used = vec![false; nn];
    for &n in &disc.conn {
        used[n as usize] = true;
    }
    if !bc.fixed.iter().zip(&used).any(|(f, &u)| u && f.iter().any(|&x| x)) {
        return Err(FemError::NothingFixed);
    }
    if bc.force.iter().all(|f| f.iter().all(|&c| c == 0.0)) {
        return Err(FemError::NoLoad);
    }
    check_rigid_modes(disc, bc, &used)?;
    let dofs = DofMap::new(bc, &used);
    let pattern = Pattern::new(disc, &dofs);
    let lame = Lame::new(material.youngs_modulus_mpa, material.poisson_ratio);
    let quadratic = disc.quadratic();
    let npe = disc.nodes_per_element();
    let dim = 3 * npe;
    let mut values = vec![0.0f64; pattern.row_idx.len()];
    // The scatter runs in parallel too: each part owns the columns of a run of consecutive nodes (a contiguous
    // slice of the stored values, about equal in size), and adds only the blocks that land in its columns.
    let parts = rayon::current_num_threads().clamp(1, 16);
    let mut bounds = vec![0usize];
    for p in 1..parts {
        let target = values.len() * p / parts;
        // node_start is non-decreasing in n: bisect for the first node starting at or after the target.
        let (mut lo, mut hi) = (0, nn);
        while lo < hi {
            let mid = usize::midpoint(lo, hi);
            if pattern.node_start(&dofs, mid) < target { lo = mid + 1 } else { hi = mid }
        }
        bounds.push(lo.max(*bounds.last().unwrap_or(&0)));
    }
    bounds.push(nn);
    let mut owned: Vec<(usize, usize, &mut [f64])> = Vec::with_capacity(parts);
    let mut rest: &mut [f64] = &mut values;
    for w in bounds.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        let len = pattern.node_start(&dofs, hi) - pattern.node_start(&dofs, lo);
        let (mine, tail) = std::mem::take(&mut rest).split_at_mut(len);
        owned.push((lo, hi, mine));
        rest = tail;
    }
    let mut local = vec![0.0f64; BATCH * dim * dim];
    for start in (0..disc.elements()).step_by(BATCH) {
        cancel.check().map_err(|_| FemError::Cancelled)?;
        let end = (start + BATCH).min(disc.elements());
        local[..(end - start) * dim * dim].par_chunks_mut(dim * dim).enumerate().for_each(|(i, k)| {
            if let Some((g, v)) = barycentric_gradients(&disc.corner_points(start + i)) {
                stiffness(&g, v, quadratic, lame, k);
            } else {
                k.fill(0.0);
            }
        });
        let local = &local;
        owned.par_iter_mut().for_each(|(lo, hi, vals)| {
            let base = pattern.node_start(&dofs, *lo);
            for e in start..end {
                let k = &local[(e - start) * dim * dim..(e - start + 1) * dim * dim];
                let conn = disc.element(e);
                for b in 0..npe {
                    let nb = conn[b] as usize;
                    if nb < *lo || nb >= *hi {
                        continue;
                    }
                    for a in 0..npe {
                        let na = conn[a] as usize;
                        if na >= nb {
                            pattern.add_block(&dofs, na, nb, |ca, cb| k[(3 * a + ca) * dim + 3 * b + cb], vals, base);
                        }
                    }
                }
            }
        });
    }
    drop(owned);
    let assembly_s = t0.elapsed().as_secs_f64();
    cancel.check().map_err(|_| FemError::Cancelled)?;

    let n = dofs.count;
    let mut rhs = vec![0.0; n];
    for node in 0..nn {
        for c in 0..3 {
            if dofs.free[node][c] {
                rhs[dofs.first[node] as usize + dofs.rank(node, c)] = bc.force[node][c];
            }
        }
    }
    let node_count: Vec<u8> = (0..nn).map(|v| dofs.nfree(v) as u8).collect();
    let lower = Lower {
        col_ptr: &pattern.col_ptr,
        row_idx: &pattern.row_idx,
        values: &values,
        node_first: &dofs.first,
        node_count: &node_count,
        up_ptr: &pattern.up_ptr,
        up_node: &pattern.up_node,
    };
    let solved = factor_and_solve(&lower, &rhs, options)?;
    let t3 = Instant::now();
    let u = &solved.u;
    let relative_residual = solved.relative_residual;
    let mut displacement = vec![[0.0; 3]; nn];
    for node in 0..nn {
        for c in 0..3 {
            if dofs.free[node][c] {
                displacement[node][c] = u[dofs.first[node] as usize + dofs.rank(node, c)];
            }
        }
    }
    let (nodal_von_mises, element_von_mises) = recover_stress(disc, lame, &displacement);
    let recovery_s = solved.solve_s + t3.elapsed().as_secs_f64();
    Ok(Solution {
        displacement,
        nodal_von_mises,
        element_von_mises,
        stats: SolveStats {
            nodes: nn,
            elements: disc.elements(),
            dofs: n,
            nnz: values.len(),
            factor_nnz: solved.factor_nnz,
            factor_flops: solved.factor_flops,
            assembly_s,
            symbolic_s: solved.symbolic_s,
            numeric_s: solved.numeric_s,
            iterations: solved.iterations,
            separator_dofs: solved.separator_dofs,
            recovery_s,
            total_s: t0.elapsed().as_secs_f64(),
            relative_residual,
        },
    })
}

/// Element-centroid von Mises and the nodal average of each element's value at the node.
fn recover_stress(disc: &Discretization, lame: Lame, disp: &[[f64; 3]]) -> (Vec<f64>, Vec<f64>) {
    let quadratic = disc.quadratic();
    let npe = disc.nodes_per_element();
    let per_element: Vec<(f64, [f64; 10])> = (0..disc.elements())
        .into_par_iter()
        .map(|e| {
            let Some((g, _)) = barycentric_gradients(&disc.corner_points(e)) else {
                return (0.0, [0.0; 10]);
            };
            let u: Vec<[f64; 3]> = disc.element(e).iter().map(|&n| disp[n as usize]).collect();
            let centre = von_mises(&stress_at(&g, [0.25; 4], quadratic, lame, &u));
            let mut at = [0.0; 10];
            for (k, a) in at.iter_mut().enumerate().take(npe) {
                *a = von_mises(&stress_at(&g, node_barycentric(k), quadratic, lame, &u));
            }
            (centre, at)
        })
        .collect();
    let mut sum = vec![0.0; disc.nodes.len()];
    let mut count = vec![0u32; disc.nodes.len()];
    for (e, (_, at)) in per_element.iter().enumerate() {
        for (k, &n) in disc.element(e).iter().enumerate() {
            sum[n as usize] += at[k];
            count[n as usize] += 1;
        }
    }
    let nodal = sum.iter().zip(&count).map(|(s, &c)| if c > 0 { s / f64::from(c) } else { 0.0 }).collect();
    (nodal, per_element.into_iter().map(|(c, _)| c).collect())
}
