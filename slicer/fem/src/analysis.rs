//! One strength check: mesh + load case + material → stress report.
use serde::{Deserialize, Serialize};

use crate::error::FemError;
use crate::factor::SolverOptions;
use crate::load::LoadCase;
use crate::mesh::{QualityReport, TetMesh};
use crate::model::{Discretization, Elastic, ElementOrder, NodalBc};
use crate::solve::{Solution, SolveStats, solve_with};

/// Options of [`analyse`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct FemOptions {
    /// Default quadratic: accurate in bending with two layers through a wall.
    pub order: ElementOrder,
    /// The part passes when `yield / max von Mises >= required_safety_factor`. Default 1.0: below yield, as in
    /// Liu et al.
    pub required_safety_factor: f64,
    /// Ordering and factorisation precision of the sparse solve.
    #[serde(default)]
    pub solver: SolverOptions,
    /// Polled before and during assembly and before the solve (and by [`crate::enhance`] per
    /// iteration); once set the analysis returns [`FemError::Cancelled`]. Default: never.
    #[serde(skip)]
    pub cancel: dualtile_cancel::Cancel,
}

impl Default for FemOptions {
    fn default() -> Self {
        Self {
            order: ElementOrder::Quadratic,
            required_safety_factor: 1.0,
            solver: SolverOptions::default(),
            cancel: dualtile_cancel::Cancel::never(),
        }
    }
}

/// The figures of one analysis, as written to `fem.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StressReport {
    /// Largest node-averaged von Mises stress.
    pub max_von_mises_mpa: f64,
    pub max_von_mises_at: [f64; 3],
    /// Largest element-centroid von Mises stress (less smoothing, for comparison).
    pub max_element_von_mises_mpa: f64,
    pub max_displacement_mm: f64,
    pub max_displacement_at: [f64; 3],
    pub yield_strength_mpa: f64,
    /// Yield strength over the largest von Mises stress.
    pub safety_factor: f64,
    pub required_safety_factor: f64,
    pub passes: bool,
    pub volume_mm3: f64,
    pub total_force_n: [f64; 3],
    pub order: ElementOrder,
    pub dofs: usize,
    pub solve_s: f64,
    pub stats: SolveStats,
    pub quality: QualityReport,
}

/// A finished analysis: the discretisation, its loads and its solution, plus the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    pub disc: Discretization,
    pub bc: NodalBc,
    pub solution: Solution,
    pub report: StressReport,
}

/// Analyses `mesh` under `case`.
pub fn analyse(
    mesh: &TetMesh,
    case: &LoadCase,
    material: &Elastic,
    options: &FemOptions,
) -> Result<Analysis, FemError> {
    material.validate()?;
    if !(options.required_safety_factor.is_finite() && options.required_safety_factor > 0.0) {
        return Err(FemError::Material {
            what: "required safety factor",
            value: options.required_safety_factor,
            expected: "it must be positive",
        });
    }
    options.cancel.check().map_err(|_| FemError::Cancelled)?;
    let disc = Discretization::new(mesh, options.order);
    let bc = NodalBc::resolve(mesh, &disc, case, material)?;
    let solution = solve_with(&disc, material, &bc, &options.solver, &options.cancel)?;
    let report = summarise(mesh, &disc, &bc, &solution, material, options);
    Ok(Analysis { disc, bc, solution, report })
}

fn summarise(
    mesh: &TetMesh,
    disc: &Discretization,
    bc: &NodalBc,
    s: &Solution,
    material: &Elastic,
    options: &FemOptions,
) -> StressReport {
    let argmax = |v: &mut dyn Iterator<Item = f64>| {
        v.enumerate().fold((0usize, f64::NEG_INFINITY), |best, (i, x)| if x > best.1 { (i, x) } else { best })
    };
    let (vm_node, vm) = argmax(&mut s.nodal_von_mises.iter().copied());
    let (_, vm_el) = argmax(&mut s.element_von_mises.iter().copied());
    let (d_node, d) = argmax(&mut s.displacement.iter().map(|u| crate::element::norm(*u)));
    let safety_factor = if vm > 0.0 { material.yield_strength_mpa / vm } else { f64::INFINITY };
    StressReport {
        max_von_mises_mpa: vm,
        max_von_mises_at: disc.nodes[vm_node],
        max_element_von_mises_mpa: vm_el,
        max_displacement_mm: d,
        max_displacement_at: disc.nodes[d_node],
        yield_strength_mpa: material.yield_strength_mpa,
        safety_factor,
        required_safety_factor: options.required_safety_factor,
        passes: safety_factor >= options.required_safety_factor,
        volume_mm3: mesh.volume(),
        total_force_n: bc.total_force(),
        order: disc.order,
        dofs: s.stats.dofs,
        solve_s: s.stats.total_s,
        stats: s.stats,
        quality: mesh.quality(),
    }
}
