//! Linear-elastic tetrahedral FEM for printed shells and panels: the strength check of Liu et al. (2020, §4.3)
//! and their thickening loop (Eq. 4), in-process.
//!
//! Units throughout: mm, N, MPa (N/mm²), g/cm³ for densities.
//!
//! Pipeline: a [`TetMesh`] (from [`extrude_shell`] for a shell's mid-surface and thickness) → [`analyse`] with a
//! [`LoadCase`] and the profile's material → a [`StressReport`] with the von Mises field, written as `fem.json`,
//! `fem.vtu` and `stress.png`; [`enhance`] repeats this while it grows connectors and the wall.
// Index loops over 3-vectors and element blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod dissection;
pub mod element;
pub mod enhance;
pub mod error;
pub mod factor;
pub mod generate;
pub mod load;
pub mod mesh;
/// The mid-surface a shell or panel stage hands the FEM; it lives in `dualtile-mesh`, below both.
pub mod midsurface {
    pub use dualtile_mesh::midsurface::*;
}
pub mod model;
pub mod offset;
pub mod output;
pub mod rigid;
pub mod shell;
pub mod solve;
pub mod stage;
pub mod tolerance;

pub use analysis::{Analysis, FemOptions, StressReport, analyse};
pub use enhance::{BuiltDesign, Design, DesignParams, EnhanceOptions, Enhanced, Iteration, Stop, enhance};
pub use error::{FemError, MeshError, ParseError, ShellError};
pub use factor::{Ordering, Precision, SolverOptions};
pub use load::{Load, LoadCase, Region, Support, Surface};
pub use mesh::{QualityReport, TetMesh};
pub use midsurface::{MidSurface, MidSurfaceError};
pub use model::{Discretization, Elastic, ElementOrder, NodalBc};
pub use shell::{ShellOptions, ShellSolid, SurfaceMesh, extrude_shell};
pub use solve::{Solution, SolveStats, solve, solve_with};
pub use stage::{MidSurfaceDesign, StageError, StageOptions, StageOutcome};
