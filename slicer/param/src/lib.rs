//! Flattening a triangle mesh onto the plane, for laying a 2D pattern over a 3D model.
//!
//! [`parametrise`] takes a mesh of disk topology (one boundary loop) or a closed genus-0 mesh, which it first cuts
//! into a disk along a seam placed low on the model (along [`ParamOptions::seam_direction`]). The flattening is
//! as-rigid-as-possible (Liu, Zhang, Xu, Gotsman, Gortler 2008, the fabricable-tessellation paper's ref. 36),
//! started from a Tutte embedding with the boundary on a circle, which is bijective for any disk. Every ARAP step is
//! shortened so that no triangle flips and the boundary never crosses itself, so the result stays bijective.
//!
//! Units: uv coordinates are millimetres, scaled so that the total uv area equals the 3D surface area.
mod arap;
mod check;
mod distortion;
mod seam;
mod solve;
mod svg;
mod topology;
mod tutte;

pub use distortion::{DistortionSummary, FaceDistortion};
use dualtile_mesh::Mesh;
use serde::{Deserialize, Serialize};

/// Options of [`parametrise`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ParamOptions {
    /// Where the seam of a closed model goes: it starts at the vertex furthest along this direction and prefers
    /// paths that stay far along it. Default `[0, 0, -1]`: the bottom of a model standing on the XY plane.
    pub seam_direction: [f64; 3],
    /// Most ARAP local/global iterations per flattening. Default 100.
    pub arap_iterations: usize,
    /// ARAP stops once an iteration lowers the energy by less than this fraction of it. Default 1e-5.
    pub tolerance: f64,
    /// Most branches added to a closed model's seam, each from the worst-stretched point to the seam so far
    /// (Gu, Gortler, Hoppe 2002, "Geometry images"). Default 6.
    pub max_seam_branches: usize,
    /// The seam stops growing once 95 % of the surface area has a stretch (the larger of σ₁ and 1/σ₂ of the face
    /// Jacobian) below this. Default 1.5.
    pub target_stretch: f64,
    /// How strongly a seam path avoids height (distance against `seam_direction`): an edge at the top costs
    /// `1 + seam_height_weight` times its length, one at the bottom its length. Default 4.
    pub seam_height_weight: f64,
    /// A seam branch that lowers the 95th-percentile stretch by less than this fraction is the last: more seam
    /// would cut the model up for little gain. Default 0.03; 0 keeps branching up to `max_seam_branches`.
    pub min_branch_gain: f64,
}

impl Default for ParamOptions {
    fn default() -> Self {
        Self {
            seam_direction: [0.0, 0.0, -1.0],
            arap_iterations: 100,
            tolerance: 1e-5,
            max_seam_branches: 6,
            target_stretch: 1.5,
            seam_height_weight: 4.0,
            min_branch_gain: 0.03,
        }
    }
}

impl ParamOptions {
    fn validate(&self) -> Result<(), ParamError> {
        let d = self.seam_direction;
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !len.is_finite() || len < 1e-12 {
            return Err(ParamError::Options(format!("seam_direction {d:?} has no length")));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(ParamError::Options(format!("tolerance {} must be a number ≥ 0", self.tolerance)));
        }
        if !(self.target_stretch.is_finite() && self.target_stretch >= 1.0) {
            return Err(ParamError::Options(format!("target_stretch {} must be ≥ 1", self.target_stretch)));
        }
        if !(self.seam_height_weight.is_finite() && self.seam_height_weight >= 0.0) {
            return Err(ParamError::Options(format!(
                "seam_height_weight {} must be a number ≥ 0",
                self.seam_height_weight
            )));
        }
        if !(self.min_branch_gain.is_finite() && (0.0..1.0).contains(&self.min_branch_gain)) {
            return Err(ParamError::Options(format!("min_branch_gain {} must be in [0, 1)", self.min_branch_gain)));
        }
        Ok(())
    }
}

/// Why a mesh could not be flattened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParamError {
    #[error("invalid parametrisation options: {0}")]
    Options(String),
    #[error("the mesh has no triangles")]
    Empty,
    #[error(
        "{count} degenerate triangle(s) (repeated vertex or area below {min_area_mm2:e} mm²), e.g. triangle {first}; \
         clean the mesh first (Mesh::clean)"
    )]
    Degenerate { count: usize, first: usize, min_area_mm2: f64 },
    #[error("{count} non-manifold edge(s) (shared by more than two triangles): cannot flatten")]
    NonManifoldEdges { count: usize },
    #[error("{count} non-manifold vertex/vertices (surface sheets touching at a point): cannot flatten")]
    NonManifoldVertices { count: usize },
    #[error("{count} edge(s) where neighbouring triangles disagree on orientation: fix the winding first")]
    Misoriented { count: usize },
    #[error("the mesh has {count} separate parts: flatten one connected surface at a time")]
    Components { count: usize },
    #[error(
        "the surface has genus {genus} ({boundaries} boundary loop(s)): only genus-0 surfaces (a disk, or a closed \
         sphere-like model) can be flattened into one piece"
    )]
    Genus { genus: usize, boundaries: usize },
    #[error(
        "the surface has {count} boundary loops: only a disk (one boundary loop) or a closed surface can be flattened"
    )]
    Boundaries { count: usize },
    #[error("linear solver failed: {0}")]
    Solver(String),
}

/// A flattening of a mesh: the mesh cut into a disk and one uv point per vertex.
#[derive(Debug, Clone)]
pub struct Parametrisation {
    /// The input cut open into a disk: vertices on the seam appear once per side of the seam; triangles keep the
    /// input's order and winding (triangle `i` here is triangle `i` of the input).
    pub mesh: Mesh,
    /// One point per vertex of `mesh`, in mm; triangles are counter-clockwise in uv.
    pub uv: Vec<[f64; 2]>,
    /// Index of each vertex of `mesh` in the input mesh.
    pub vertex_origin: Vec<u32>,
    /// Seam edges in input-mesh vertex indices (empty for a mesh that was a disk already).
    pub seam: Vec<[u32; 2]>,
    /// The uv domain's outline: vertices of `mesh` in counter-clockwise order.
    pub boundary: Vec<u32>,
    /// Per triangle, in the order of `mesh.triangles`.
    pub distortion: Vec<FaceDistortion>,
    pub summary: DistortionSummary,
    /// ARAP iterations the final flattening took (it stops early once the energy no longer falls).
    pub arap_iterations: usize,
}

/// Flattens `mesh` (a disk or a closed genus-0 surface) as rigidly as possible. See the crate documentation.
pub fn parametrise(mesh: &Mesh, options: &ParamOptions) -> Result<Parametrisation, ParamError> {
    options.validate()?;
    let info = check::check(mesh)?;
    if info.closed {
        seam::parametrise_closed(mesh, options)
    } else {
        let disk = topology::cut(mesh, &std::collections::HashSet::new());
        flatten(mesh, disk, Vec::new(), options)
    }
}

/// Tutte, then ARAP, then scaling and the report, for a mesh already cut into a disk.
pub(crate) fn flatten(
    input: &Mesh,
    disk: topology::Disk,
    seam: Vec<[u32; 2]>,
    options: &ParamOptions,
) -> Result<Parametrisation, ParamError> {
    let boundary = topology::boundary_loop(&disk.mesh);
    let start = tutte::embed(&disk.mesh, &boundary)?;
    let run = arap::arap(&disk.mesh, &boundary, start, options)?;
    let mut uv = run.uv;
    let area3: f64 = input.surface_area();
    let area2: f64 = distortion::uv_area(&disk.mesh, &uv);
    let s = (area3 / area2).sqrt();
    for p in &mut uv {
        *p = [p[0] * s, p[1] * s];
    }
    let distortion = distortion::per_face(&disk.mesh, &uv);
    let summary = DistortionSummary::new(&disk.mesh, &distortion);
    Ok(Parametrisation {
        mesh: disk.mesh,
        uv,
        vertex_origin: disk.origin,
        seam,
        boundary,
        distortion,
        summary,
        arap_iterations: run.iterations,
    })
}

impl Parametrisation {
    /// Whether the uv map is one-to-one: every triangle strictly counter-clockwise (exact predicate) and the
    /// boundary a simple polygon. Together these mean no two triangles overlap.
    pub fn is_bijective(&self) -> bool {
        arap::all_positive(&self.mesh, &self.uv) && arap::boundary_is_simple(&self.boundary, &self.uv)
    }

    /// An SVG of the uv layout, triangles coloured by angle distortion (white 0°, red ≥ 30°), seam sides in blue.
    pub fn svg(&self) -> String {
        svg::render(self)
    }
}
