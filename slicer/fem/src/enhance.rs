//! The structural enhancement loop of Liu et al. (2020) Eq. 4: minimise volume subject to the stress limit, by
//! (a) widening the connectors at weak tiling vertices, step by step up to 1 % of the bounding-box diagonal, then
//! (b) thickening the wall locally at weak surface vertices; re-mesh and re-solve after every change.
//!
//! The loop owns no geometry: a [`Design`] rebuilds the solid from [`DesignParams`], so the shell stage can plug in
//! its own re-meshing (connectors are re-cut in 2D, then the wall extruded).
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::analysis::{Analysis, FemOptions, analyse};
use crate::element::{norm, sub};
use crate::error::FemError;
use crate::load::LoadCase;
use crate::mesh::TetMesh;
use crate::model::Elastic;

/// What the loop may change: one width per connector (tiling vertex) and one wall thickness per surface vertex.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignParams {
    pub connector_width_mm: Vec<f64>,
    pub thickness_mm: Vec<f64>,
}

/// A solid built from parameters, with the surface vertex each mesh node belongs to.
#[derive(Debug, Clone, PartialEq)]
pub struct BuiltDesign {
    pub mesh: TetMesh,
    /// Per mesh node: the surface vertex (index into `thickness_mm`) it was extruded from.
    pub vertex_of_node: Vec<u32>,
}

/// A parametric solid the loop can rebuild.
pub trait Design {
    fn initial(&self) -> DesignParams;
    /// Where the connectors (tiling vertices) are, one per `connector_width_mm` entry.
    fn connector_positions(&self) -> Vec<[f64; 3]>;
    /// Every place each connector's width applies, one list per `connector_width_mm` entry. A periodic pattern
    /// has one width per tiling vertex of its period, which applies at every copy of that vertex over the part;
    /// the loop widens the connector when any copy is near an over-stressed node. Default: the one position of
    /// [`Design::connector_positions`].
    fn connector_sites(&self) -> Vec<Vec<[f64; 3]>> {
        self.connector_positions().into_iter().map(|p| vec![p]).collect()
    }
    /// Mid-surface vertex positions, one per `thickness_mm` entry.
    fn vertex_positions(&self) -> Vec<[f64; 3]>;
    fn build(&self, params: &DesignParams) -> Result<BuiltDesign, String>;
    /// Why this design cannot widen its connectors, if it cannot (a bare mid-surface has lost the 2D pattern the
    /// connectors were cut from); the loop then goes straight to thickening and says so in [`Enhanced::notes`].
    /// Default `None`: [`Design::build`] honours `connector_width_mm`.
    fn connector_widening_unavailable(&self) -> Option<String> {
        None
    }
    /// Whether the part the loop settled on is still watertight. Default: the analysed solid's boundary is
    /// closed and consistently oriented. A design that writes its own printable mesh checks that one instead.
    fn check_final(&self, params: &DesignParams, built: &BuiltDesign) -> Result<(), String> {
        let _ = params;
        built.mesh.check_watertight().map_err(|e| e.to_string())
    }
}

/// Options of [`enhance`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct EnhanceOptions {
    pub fem: FemOptions,
    /// Solves at most (default 16).
    pub max_iterations: usize,
    /// Connector width bound as a fraction of the bounding-box diagonal (default 0.01, Liu et al.).
    pub max_connector_width_frac: f64,
    /// Widening steps from the initial width to the bound (default 4).
    pub connector_steps: usize,
    /// A connector is weak when an over-limit node lies within this many bound widths of it (default 3).
    pub connector_reach_widths: f64,
    /// Factor applied to a weak vertex's thickness per iteration (default 1.25).
    pub thickness_growth: f64,
    /// Bound on any vertex's thickness as a multiple of its initial value (default 4).
    pub max_thickness_factor: f64,
    /// Vertices within this many local thicknesses of a weak vertex grow with it, so the wall changes smoothly
    /// (default 1).
    pub spread_thicknesses: f64,
}

impl Default for EnhanceOptions {
    fn default() -> Self {
        Self {
            fem: FemOptions::default(),
            max_iterations: 16,
            max_connector_width_frac: 0.01,
            connector_steps: 4,
            connector_reach_widths: 3.0,
            thickness_growth: 1.25,
            max_thickness_factor: 4.0,
            spread_thicknesses: 1.0,
        }
    }
}

/// What the step before a solve changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Initial,
    Connectors,
    Thickness,
}

/// One solve of the loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Iteration {
    pub index: usize,
    pub phase: Phase,
    pub volume_mm3: f64,
    pub max_von_mises_mpa: f64,
    pub max_von_mises_at: [f64; 3],
    pub max_displacement_mm: f64,
    pub dofs: usize,
    pub solve_s: f64,
    /// Connectors widened / vertices thickened by the step before this solve.
    pub changed: usize,
}

impl Iteration {
    pub fn from_analysis(index: usize, phase: Phase, changed: usize, a: &Analysis) -> Self {
        Self {
            index,
            phase,
            volume_mm3: a.report.volume_mm3,
            max_von_mises_mpa: a.report.max_von_mises_mpa,
            max_von_mises_at: a.report.max_von_mises_at,
            max_displacement_mm: a.report.max_displacement_mm,
            dofs: a.report.dofs,
            solve_s: a.report.solve_s,
            changed,
        }
    }
}

/// Why the loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The maximum von Mises stress is below yield / required safety factor.
    BelowLimit,
    /// Every weak connector is at its width bound and every weak vertex at its thickness bound.
    BoundReached,
    /// `max_iterations` solves were made.
    IterationLimit,
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::BelowLimit => "below the stress limit",
            Self::BoundReached => {
                "stress still above the limit: every weak connector and wall vertex at its bound (or not adjustable)"
            }
            Self::IterationLimit => "stress still above the limit: iteration limit reached",
        })
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EnhanceError {
    #[error("rebuilding the design failed at iteration {iteration}: {detail}")]
    Build { iteration: usize, detail: String },
    #[error("analysis at iteration {iteration}: {source}")]
    Fem { iteration: usize, source: FemError },
    #[error("design parameters do not match the design: {detail}")]
    Params { detail: String },
}

/// The loop's result: final parameters and analysis, the history and the reason it stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct Enhanced {
    pub params: DesignParams,
    pub built: BuiltDesign,
    pub analysis: Analysis,
    pub iterations: Vec<Iteration>,
    pub stop: Stop,
    /// What the loop could not do and why (e.g. connector widening unavailable for this design).
    pub notes: Vec<String>,
}

pub fn enhance(
    design: &dyn Design,
    case: &LoadCase,
    material: &Elastic,
    options: &EnhanceOptions,
) -> Result<Enhanced, EnhanceError> {
    let mut params = design.initial();
    let connectors = design.connector_sites();
    let vertices = design.vertex_positions();
    if connectors.len() != params.connector_width_mm.len() || vertices.len() != params.thickness_mm.len() {
        return Err(EnhanceError::Params {
            detail: format!(
                "{} connectors for {} widths, {} vertices for {} thicknesses",
                connectors.len(),
                params.connector_width_mm.len(),
                vertices.len(),
                params.thickness_mm.len()
            ),
        });
    }
    let limit = material.yield_strength_mpa / options.fem.required_safety_factor;
    let max_thickness: Vec<f64> = params.thickness_mm.iter().map(|t| t * options.max_thickness_factor).collect();
    let mut iterations = Vec::new();
    let mut phase = Phase::Initial;
    let mut changed = 0;
    let mut max_width = None;
    let no_widening = design.connector_widening_unavailable();
    let notes: Vec<String> = no_widening
        .iter()
        .filter(|_| !connectors.is_empty())
        .map(|why| format!("connector widening skipped: {why}; only the wall was thickened"))
        .collect();
    loop {
        let index = iterations.len();
        if options.fem.cancel.is_cancelled() {
            return Err(EnhanceError::Fem { iteration: index, source: FemError::Cancelled });
        }
        let built = design.build(&params).map_err(|detail| EnhanceError::Build { iteration: index, detail })?;
        let analysis = analyse(&built.mesh, case, material, &options.fem)
            .map_err(|source| EnhanceError::Fem { iteration: index, source })?;
        iterations.push(Iteration::from_analysis(index, phase, changed, &analysis));
        let bound = *max_width.get_or_insert(options.max_connector_width_frac * built.mesh.bbox_diagonal());
        let stop = if analysis.report.max_von_mises_mpa <= limit {
            Some(Stop::BelowLimit)
        } else if iterations.len() >= options.max_iterations {
            Some(Stop::IterationLimit)
        } else {
            None
        };
        if let Some(stop) = stop {
            return Ok(Enhanced { params, built, analysis, iterations, stop, notes });
        }
        // Corners of every element with a node over the limit (a midside node may carry the maximum).
        let vm = &analysis.solution.nodal_von_mises;
        let mut is_hot = vec![false; built.mesh.nodes.len()];
        for e in 0..analysis.disc.elements() {
            let nodes = analysis.disc.element(e);
            if nodes.iter().any(|&n| vm[n as usize] > limit) {
                for &c in &nodes[..4] {
                    is_hot[c as usize] = true;
                }
            }
        }
        let hot: Vec<usize> = (0..is_hot.len()).filter(|&n| is_hot[n]).collect();
        // (a) connectors near over-limit nodes, one step wider.
        let reach = options.connector_reach_widths * bound;
        let step = bound / options.connector_steps.max(1) as f64;
        changed = 0;
        for (c, sites) in connectors.iter().enumerate().filter(|_| no_widening.is_none()) {
            let w = params.connector_width_mm[c];
            let near = |pos: &[f64; 3]| hot.iter().any(|&n| norm(sub(built.mesh.nodes[n], *pos)) <= reach);
            if w >= bound || !sites.iter().any(near) {
                continue;
            }
            params.connector_width_mm[c] = (w + step).min(bound);
            changed += 1;
        }
        if changed > 0 {
            phase = Phase::Connectors;
            continue;
        }
        // (b) thicken the wall at weak vertices and their neighbourhood.
        let mut weak = vec![false; vertices.len()];
        for &n in &hot {
            weak[built.vertex_of_node[n] as usize] = true;
        }
        let weak_list: Vec<usize> = (0..vertices.len()).filter(|&v| weak[v]).collect();
        let mut grow = vec![false; vertices.len()];
        for (v, g) in grow.iter_mut().enumerate() {
            let r = options.spread_thicknesses * params.thickness_mm[v];
            *g = weak[v] || weak_list.iter().any(|&wv| norm(sub(vertices[wv], vertices[v])) <= r);
        }
        for v in 0..vertices.len() {
            let t = params.thickness_mm[v];
            if grow[v] && t < max_thickness[v] {
                params.thickness_mm[v] = (t * options.thickness_growth).min(max_thickness[v]);
                changed += 1;
            }
        }
        if changed == 0 {
            return Ok(Enhanced { params, built, analysis, iterations, stop: Stop::BoundReached, notes });
        }
        phase = Phase::Thickness;
    }
}
