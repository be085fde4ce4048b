//! The FEM stage as the pipeline and `dualtile fem` run it: a shell's `midsurface.json` and a load case in;
//! `fem.json`, `fem.vtu`, `stress.png` (and, when optimising, the thickened `midsurface.json`) out.
//!
//! Optimising needs a [`Design`]. [`MidSurfaceDesign`] is the one a bare mid-surface offers: it can thicken the wall
//! per vertex but cannot widen connectors, because the 2D pattern they were cut from is not in `midsurface.json`.
//! The shell stage, which owns that pattern, can pass its own re-cutting design to [`run_design`] instead.
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::analysis::{Analysis, FemOptions, analyse};
use crate::enhance::{BuiltDesign, Design, DesignParams, EnhanceError, EnhanceOptions, Iteration, Phase, enhance};
use crate::error::{FemError, ShellError};
use crate::load::LoadCase;
use crate::midsurface::{MidSurface, MidSurfaceError};
use crate::model::Elastic;
use crate::output::{FemJson, RenderOptions, write_json, write_png, write_vtu};
use crate::shell::{ShellOptions, extrude_shell};

/// Options of [`run`] and [`run_design`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[non_exhaustive]
pub struct StageOptions {
    /// Run the enhancement loop (Liu et al. Eq. 4) instead of a single check. Default false.
    pub optimize: bool,
    /// Element order, required safety factor and the loop's bounds; `enhance.fem` is used for the single check too.
    pub enhance: EnhanceOptions,
    /// How the mid-surface becomes a solid (layers through the wall). Default one layer, for quadratic elements.
    pub shell: ShellOptions,
    pub render: RenderOptions,
}

impl StageOptions {
    pub fn fem(&self) -> &FemOptions {
        &self.enhance.fem
    }
}

/// Why the stage failed. [`StageError::is_user_error`] tells a bad input from an internal fault.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum StageError {
    #[error(transparent)]
    MidSurface(#[from] MidSurfaceError),
    #[error("the mid-surface cannot be extruded into a solid: {0}")]
    Shell(#[from] ShellError),
    #[error(transparent)]
    Fem(#[from] FemError),
    #[error(transparent)]
    Enhance(#[from] EnhanceError),
    #[error("the final mesh is not watertight: {0}")]
    NotWatertight(String),
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
}

impl StageError {
    /// Whether the input (files, load case, material) is at fault rather than the program.
    pub fn is_user_error(&self) -> bool {
        let fem_user = |e: &FemError| !matches!(e, FemError::Solver { .. });
        match self {
            Self::MidSurface(_) | Self::Shell(_) => true,
            Self::Fem(e) => fem_user(e),
            Self::Enhance(EnhanceError::Fem { source, .. }) => fem_user(source),
            Self::Enhance(_) | Self::NotWatertight(_) | Self::Write { .. } => false,
        }
    }
}

/// A mid-surface as a [`Design`]: the wall thickness per vertex is adjustable, the connectors are not.
#[derive(Debug, Clone, PartialEq)]
pub struct MidSurfaceDesign {
    pub mid: MidSurface,
    pub shell: ShellOptions,
}

impl Design for MidSurfaceDesign {
    /// Connector widths are not stored in a mid-surface: they start (and stay) at 0, a placeholder.
    fn initial(&self) -> DesignParams {
        DesignParams {
            connector_width_mm: vec![0.0; self.mid.connectors.len()],
            thickness_mm: self.mid.thickness_mm.clone(),
        }
    }
    fn connector_positions(&self) -> Vec<[f64; 3]> {
        self.mid.connectors.clone()
    }
    fn vertex_positions(&self) -> Vec<[f64; 3]> {
        self.mid.surface.positions.clone()
    }
    fn build(&self, params: &DesignParams) -> Result<BuiltDesign, String> {
        let solid = extrude_shell(&self.mid.surface, &params.thickness_mm, &self.shell).map_err(|e| e.to_string())?;
        Ok(BuiltDesign { mesh: solid.mesh, vertex_of_node: solid.vertex_of_node })
    }
    fn connector_widening_unavailable(&self) -> Option<String> {
        Some(
            "a bare midsurface.json does not carry the 2D pattern its connectors were cut from, so they cannot be \
             re-cut wider (the shell stage's own design can)"
                .to_owned(),
        )
    }
}

/// The file a shell stage's output folder hands to this stage.
pub const MIDSURFACE_FILE: &str = "midsurface.json";

/// Reads `dir/midsurface.json`, with an error that says what `dir` should be when it is missing.
pub fn read_shell_dir(dir: &Path) -> Result<MidSurface, StageError> {
    let path = dir.join(MIDSURFACE_FILE);
    if !path.is_file() {
        return Err(StageError::MidSurface(MidSurfaceError::Io {
            path: path.display().to_string(),
            message: if dir.is_dir() {
                "no such file: is this a `dualtile shell` output folder?".to_owned()
            } else {
                format!("{} is not a folder", dir.display())
            },
        }));
    }
    Ok(MidSurface::read(&path)?)
}

/// What the stage produced.
#[derive(Debug, Clone, PartialEq)]
pub struct StageOutcome {
    pub json: FemJson,
    pub analysis: Analysis,
    /// The final wall thickness per mid-surface vertex (the input's when not optimising).
    pub thickness_mm: Vec<f64>,
    /// The final design parameters (connector widths and thickness), what a design rebuilds the part from.
    pub params: DesignParams,
}

/// Checks (or, with `optimize`, enhances) the shell whose mid-surface is `mid`.
pub fn run(
    mid: &MidSurface,
    case: &LoadCase,
    material: &Elastic,
    options: &StageOptions,
) -> Result<StageOutcome, StageError> {
    let design = MidSurfaceDesign { mid: mid.clone(), shell: options.shell.clone() };
    run_design(&design, case, material, options)
}

/// [`run`] for any design, e.g. the shell stage's, which can re-cut connectors.
pub fn run_design(
    design: &dyn Design,
    case: &LoadCase,
    material: &Elastic,
    options: &StageOptions,
) -> Result<StageOutcome, StageError> {
    material.validate()?;
    let (analysis, iterations, stop, notes, params) = if options.optimize {
        let e = enhance(design, case, material, &options.enhance)?;
        design.check_final(&e.params, &e.built).map_err(StageError::NotWatertight)?;
        (e.analysis, e.iterations, Some(e.stop.to_string()), e.notes, e.params)
    } else {
        let params = design.initial();
        let built = design.build(&params).map_err(|detail| EnhanceError::Build { iteration: 0, detail })?;
        let analysis = analyse(&built.mesh, case, material, options.fem())?;
        let first = Iteration::from_analysis(0, Phase::Initial, 0, &analysis);
        (analysis, vec![first], None, Vec::new(), params)
    };
    let json = FemJson {
        report: analysis.report.clone(),
        material: *material,
        load_case: case.clone(),
        iterations,
        stop,
        notes,
    };
    Ok(StageOutcome { json, analysis, thickness_mm: params.thickness_mm.clone(), params })
}

/// Writes `fem.json`, `fem.vtu` and `stress.png` into `dir` (created if missing), and with `mid` the mid-surface
/// with the outcome's thickness as `optimized_midsurface.json` (what an optimised shell should be rebuilt from; a
/// different name, so an `--out` equal to the shell folder never overwrites the input). Returns the files written.
pub fn write(
    dir: &Path,
    outcome: &StageOutcome,
    mid: Option<&MidSurface>,
    render: &RenderOptions,
) -> Result<Vec<PathBuf>, StageError> {
    let err =
        |path: &Path, e: std::io::Error| StageError::Write { path: path.display().to_string(), message: e.to_string() };
    std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
    let mut files = Vec::new();
    let path = dir.join("fem.json");
    write_json(&path, &outcome.json).map_err(|e| err(&path, e))?;
    files.push(path);
    let path = dir.join("fem.vtu");
    write_vtu(&path, &outcome.analysis).map_err(|e| err(&path, e))?;
    files.push(path);
    let path = dir.join("stress.png");
    write_png(&path, &outcome.analysis, render).map_err(|e| err(&path, e))?;
    files.push(path);
    if let Some(mid) = mid {
        let thickened = MidSurface { thickness_mm: outcome.thickness_mm.clone(), ..mid.clone() };
        let path = dir.join("optimized_midsurface.json");
        std::fs::write(&path, thickened.to_json()).map_err(|e| err(&path, e))?;
        files.push(path);
    }
    Ok(files)
}
