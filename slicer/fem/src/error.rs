//! Typed errors of the FEM stage.
use thiserror::Error;

/// A tetrahedral mesh that cannot be analysed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MeshError {
    #[error("the mesh has no tetrahedra")]
    Empty,
    #[error("node {node} has a non-finite coordinate")]
    NonFiniteNode { node: usize },
    #[error("tetrahedron {tet} refers to node {node}, but the mesh has {nodes} nodes")]
    NodeIndex { tet: usize, node: usize, nodes: usize },
    #[error("tetrahedron {tet} is degenerate (volume {volume:e} mm³)")]
    Degenerate { tet: usize, volume: f64 },
    #[error("sheet flags must have one entry per node ({nodes}); got outer {outer}, inner {inner}")]
    SheetFlags { nodes: usize, outer: usize, inner: usize },
    #[error("face {nodes:?} is shared by {tets} tetrahedra (at most 2 in a conforming mesh)")]
    NonManifoldFace { nodes: [u32; 3], tets: usize },
    #[error("the boundary is not closed and consistently oriented at edge {edge:?}")]
    OpenBoundary { edge: [u32; 2] },
}

/// A mid-surface and thickness field that cannot be extruded.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ShellError {
    #[error("the mid-surface has no triangles")]
    NoTriangles,
    #[error("at least one element layer through the wall is needed")]
    NoLayers,
    #[error("thickness has {thickness} values for {vertices} vertices")]
    ThicknessLength { vertices: usize, thickness: usize },
    #[error("thickness at vertex {vertex} is {value} mm; it must be positive and finite")]
    Thickness { vertex: usize, value: f64 },
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite { vertex: usize },
    #[error("triangle {triangle} refers to vertex {vertex}, but the surface has {vertices} vertices")]
    VertexIndex { triangle: usize, vertex: usize, vertices: usize },
    #[error("triangle {triangle} is degenerate")]
    DegenerateTriangle { triangle: usize },
    #[error(
        "the wall cannot be offset without turning a prism inside out at triangle {triangle} (near {at:?} mm; \
         volume ratio {ratio:.3}): the mid-surface folds tighter than its wall there"
    )]
    InvertedPrism { triangle: usize, at: [f64; 3], ratio: f64 },
    #[error("extruded solid: {0}")]
    Mesh(MeshError),
}

/// A load-case text that does not parse.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum ParseError {
    #[error("empty {what}")]
    Empty { what: &'static str },
    #[error("`{text}`: expected an axis comparison such as `z<=2` (axis x, y or z; operator <=, >=, < or >)")]
    Comparison { text: String },
    #[error("`{text}`: `{number}` is not a finite number")]
    Number { text: String, number: String },
    #[error("`{text}`: unknown fixed components `{dofs}` (use letters from xyz, e.g. `x<=0:x`)")]
    Dofs { text: String, dofs: String },
    #[error("`{text}`: expected `force=FX,FY,FZ@REGION`, `pressure=P` (MPa, optionally `@REGION`) or `gravity`")]
    Load { text: String },
    #[error("`{text}`: a force needs three components FX,FY,FZ in N")]
    ForceComponents { text: String },
}

/// Why an analysis could not be carried out.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FemError {
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error("material `{name}` has no elastic properties (a laser sheet?)")]
    NoMechanical { name: String },
    #[error("material: {what} is {value}; {expected}")]
    Material { what: &'static str, value: f64, expected: &'static str },
    #[error("no node is fixed: the part would move as a rigid body; add a support such as `--fix \"z<=2\"`")]
    NothingFixed,
    #[error("support `{region}` selects no node of the mesh (bounding box {lo:?} .. {hi:?})")]
    EmptySupport { region: String, lo: [f64; 3], hi: [f64; 3] },
    #[error("load `{load}` selects no face of the outer surface (bounding box {lo:?} .. {hi:?})")]
    EmptyLoadRegion { load: String, lo: [f64; 3], hi: [f64; 3] },
    #[error(
        "under-constrained: part {component} of the mesh (near {near:?}) can still move rigidly ({free_modes} of 6 \
         rigid modes unrestrained: fixed nodes missing or collinear); fix more of it"
    )]
    RigidBodyMotion { component: usize, near: [f64; 3], free_modes: usize },
    #[error("the stiffness matrix is singular or not positive definite ({detail}); check supports and elements")]
    Singular { detail: String },
    #[error("the solver ran out of memory or failed: {detail}")]
    Solver { detail: String },
    #[error("no load: the case applies no force, so there is nothing to analyse")]
    NoLoad,
    #[error("the analysis was cancelled")]
    Cancelled,
}
