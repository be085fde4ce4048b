//! `midsurface.json`: how a shell or panel stage hands its design to the FEM stage without re-deriving it from a
//! watertight STL (which has lost the wall's mid-surface and thickness field).
//!
//! Here, below both the stages that make a mid-surface (`pattern`, `shell`) and the one that reads it (`fem`), so
//! that a 2D stage need not depend on the FEM's linear algebra to hand it its part.
use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// An indexed triangle mesh (mm): the shell's mid-surface. Triangles are counter-clockwise seen from the outer side.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SurfaceMesh {
    pub positions: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// A shell's mid-surface (triangles counter-clockwise seen from outside), its wall thickness per vertex, and the
/// tiling vertices that became connectors (3D positions on the mid-surface).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MidSurface {
    pub surface: SurfaceMesh,
    pub thickness_mm: Vec<f64>,
    #[serde(default)]
    pub connectors: Vec<[f64; 3]>,
}

/// Why a midsurface.json could not be used.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum MidSurfaceError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("not a midsurface.json: {0}")]
    Json(String),
    #[error("midsurface.json: {field}: {message}")]
    Field { field: String, message: String },
}

impl MidSurface {
    pub fn from_json(text: &str) -> Result<Self, MidSurfaceError> {
        let mid: Self = serde_json::from_str(text).map_err(|e| MidSurfaceError::Json(e.to_string()))?;
        mid.validate()?;
        Ok(mid)
    }

    pub fn read(path: &Path) -> Result<Self, MidSurfaceError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| MidSurfaceError::Io { path: path.display().to_string(), message: e.to_string() })?;
        Self::from_json(&text)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a mid-surface always serialises") + "\n"
    }

    fn validate(&self) -> Result<(), MidSurfaceError> {
        let bad = |field: String, message: String| Err(MidSurfaceError::Field { field, message });
        let nv = self.surface.positions.len();
        if self.surface.triangles.is_empty() {
            return bad("surface.triangles".into(), "no triangles".into());
        }
        if let Some(v) = self.surface.positions.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
            return bad(format!("surface.positions[{v}]"), "coordinates must be finite".into());
        }
        for (t, tri) in self.surface.triangles.iter().enumerate() {
            if let Some(v) = tri.iter().find(|&&v| v as usize >= nv) {
                return bad(format!("surface.triangles[{t}]"), format!("vertex {v} does not exist ({nv} vertices)"));
            }
        }
        if self.thickness_mm.len() != nv {
            return bad("thickness_mm".into(), format!("{} values for {nv} vertices", self.thickness_mm.len()));
        }
        if let Some(v) = self.thickness_mm.iter().position(|t| !(t.is_finite() && *t > 0.0)) {
            return bad(format!("thickness_mm[{v}]"), format!("{} is not a positive thickness", self.thickness_mm[v]));
        }
        if let Some(c) = self.connectors.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
            return bad(format!("connectors[{c}]"), "coordinates must be finite".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 30 × 20 mm rectangle as `nx × ny` cells of two triangles each, in z = 0.
    fn grid(nx: u32, ny: u32) -> SurfaceMesh {
        let positions = (0..=ny)
            .flat_map(|j| {
                (0..=nx).map(move |i| [30.0 * f64::from(i) / f64::from(nx), 20.0 * f64::from(j) / f64::from(ny), 0.0])
            })
            .collect();
        let id = |i: u32, j: u32| i + (nx + 1) * j;
        let triangles = (0..ny)
            .flat_map(|j| {
                (0..nx).flat_map(move |i| {
                    [[id(i, j), id(i + 1, j), id(i + 1, j + 1)], [id(i, j), id(i + 1, j + 1), id(i, j + 1)]]
                })
            })
            .collect();
        SurfaceMesh { positions, triangles }
    }

    #[test]
    fn a_mid_surface_round_trips_and_bad_fields_are_named() {
        let surface = grid(3, 2);
        let thickness = vec![1.2; surface.positions.len()];
        let mid = MidSurface { surface, thickness_mm: thickness, connectors: vec![[15.0, 10.0, 0.0]] };
        assert_eq!(MidSurface::from_json(&mid.to_json()).unwrap(), mid);

        let mut short = mid.clone();
        short.thickness_mm.pop();
        let err = MidSurface::from_json(&short.to_json()).unwrap_err().to_string();
        assert!(err.contains("thickness_mm") && err.contains("values for"), "{err}");

        let mut negative = mid.clone();
        negative.thickness_mm[2] = -1.0;
        let err = MidSurface::from_json(&negative.to_json()).unwrap_err().to_string();
        assert!(err.contains("thickness_mm[2]"), "{err}");

        let mut dangling = mid;
        dangling.surface.triangles[0][1] = 999;
        let err = MidSurface::from_json(&dangling.to_json()).unwrap_err().to_string();
        assert!(err.contains("surface.triangles[0]") && err.contains("999"), "{err}");

        assert!(matches!(MidSurface::from_json("{"), Err(MidSurfaceError::Json(_))));
    }
}
