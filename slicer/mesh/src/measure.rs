//! Volume, area and bounds.
use crate::{Mesh, Vec3};

/// Axis-aligned bounds of a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: Vec3,
    pub max: Vec3,
}

impl Bounds {
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
}

impl Mesh {
    /// Bounds of the vertices that triangles use; `None` for a mesh without triangles.
    pub fn bounds(&self) -> Option<Bounds> {
        let mut used = self.triangles.iter().flatten().map(|&v| self.vertices[v as usize]);
        let first = used.next()?;
        let (min, max) = used.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v)));
        Some(Bounds { min, max })
    }

    /// Signed enclosed volume (positive when normals point out), by the
    /// divergence theorem. Meaningful for closed meshes only.
    pub fn volume(&self) -> f64 {
        // Relative to a vertex of the mesh, so far-away parts lose no precision.
        let Some(origin) = self.bounds().map(|b| b.center()) else { return 0.0 };
        self.corners().map(|[a, b, c]| (a - origin).dot((b - origin).cross(c - origin))).sum::<f64>() / 6.0
    }

    pub fn surface_area(&self) -> f64 {
        self.corners().map(|[a, b, c]| (b - a).cross(c - a).length() * 0.5).sum()
    }
}
