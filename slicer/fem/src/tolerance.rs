//! Every tolerance of the FEM crate, in one place. Relative values are fractions of the mesh's bounding-box diagonal
//! (lengths) or of its cube (volumes).

/// A tetrahedron with |volume| below this × diag³ is rejected as degenerate.
pub const DEGENERATE_VOLUME_REL: f64 = 1e-15;

/// Region comparisons (`z<=2`) accept points this far (× diag) on the wrong side, so nodes that lie on the plane
/// up to round-off are included.
pub const REGION_REL: f64 = 1e-9;

/// Smallest eigenvalue (relative to the largest) of the 6×6 rigid-mode Gram matrix of a component's supports
/// below which the component is reported as free to move.
pub const RIGID_MODE_REL: f64 = 1e-10;

/// Relative residual ‖K u − f‖ / ‖f‖ above which a solve is reported as numerically singular.
pub const RESIDUAL_REL: f64 = 1e-6;

/// The extrusion's offset directions average the face normals within this many wall thicknesses of each vertex
/// (see [`crate::offset`]): smooth at the scale of the offset, so a triangle much smaller than the wall does not
/// turn over when its corners are offset.
pub const NORMAL_SMOOTHING_THICKNESSES: f64 = 0.5;

/// A prism tetrahedron whose volume is below this fraction of the same tetrahedron's volume in the straight prism
/// (all three corners offset along the face's own normal) gets its corners' directions relaxed towards their
/// neighbours'; one still at or below zero after [`PRISM_RELAX_ROUNDS`] is an error.
pub const PRISM_MIN_VOLUME_RATIO: f64 = 0.05;

/// Rounds of local relaxation of offset directions at prisms below [`PRISM_MIN_VOLUME_RATIO`].
pub const PRISM_RELAX_ROUNDS: usize = 32;
