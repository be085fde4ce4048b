//! Indexed triangle meshes for every dualtile stage that works in 3D.
//!
//! * Coordinates are `f64` millimetres ([`Vec3`] is `glam::DVec3`).
//! * Triangles index into the vertex list and wind counter-clockwise seen from
//!   outside (the right-hand normal points out), as STL and 3MF expect.
//! * Readers never panic on arbitrary bytes: anything malformed is a
//!   [`MeshError`] that names what is wrong.
mod measure;
pub mod midsurface;
mod obj;
mod repair;
pub mod shapes;
mod stl;
mod threemf;

use std::path::Path;

pub use glam::DVec3;
pub use measure::Bounds;
pub use midsurface::{MidSurface, MidSurfaceError, SurfaceMesh};
pub use repair::{Cleanup, TopologyReport};

/// A point or vector in millimetres.
pub type Vec3 = DVec3;

/// Largest coordinate magnitude a reader accepts (the 2D grid's limit).
pub const MAX_COORDINATE_MM: f64 = 50_000.0;

/// Why a mesh could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("{format}: {message}")]
    Malformed { format: &'static str, message: String },
    #[error("vertex {index} is not finite or outside ±{MAX_COORDINATE_MM} mm")]
    BadVertex { index: usize },
    #[error("triangle {index} refers to vertex {vertex}, but there are only {count}")]
    BadIndex { index: usize, vertex: usize, count: usize },
    #[error("the mesh has no triangles")]
    Empty,
    #[error("unknown mesh format `{0}`: expected .stl, .obj or .3mf")]
    UnknownFormat(String),
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
}

impl MeshError {
    pub(crate) fn malformed(format: &'static str, message: impl Into<String>) -> Self {
        Self::Malformed { format, message: message.into() }
    }
}

/// File formats the readers and writers know.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Stl,
    Obj,
    ThreeMf,
}

impl Format {
    /// The format a file name's extension says, if known.
    pub fn from_path(path: &Path) -> Result<Self, MeshError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "stl" => Ok(Self::Stl),
            "obj" => Ok(Self::Obj),
            "3mf" => Ok(Self::ThreeMf),
            _ => Err(MeshError::UnknownFormat(ext)),
        }
    }
}

/// An indexed triangle mesh.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// A mesh after checking every index and coordinate.
    pub fn new(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        for (index, v) in vertices.iter().enumerate() {
            if !v.is_finite() || v.abs().max_element() > MAX_COORDINATE_MM {
                return Err(MeshError::BadVertex { index });
            }
        }
        for (index, t) in triangles.iter().enumerate() {
            if let Some(&vertex) = t.iter().find(|&&v| v as usize >= vertices.len()) {
                return Err(MeshError::BadIndex { index, vertex: vertex as usize, count: vertices.len() });
            }
        }
        Ok(Self { vertices, triangles })
    }

    /// A mesh from a triangle soup (three corners per triangle), welded exactly.
    pub fn from_soup(corners: &[[Vec3; 3]]) -> Result<Self, MeshError> {
        let mut vertices = Vec::with_capacity(corners.len() * 3);
        for tri in corners {
            vertices.extend_from_slice(tri);
        }
        let triangles = (0..corners.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let mut mesh = Self::new(vertices, triangles)?;
        mesh.weld(0.0);
        Ok(mesh)
    }

    /// Reads a file, choosing the reader by the file's extension.
    pub fn read(path: &Path) -> Result<Self, MeshError> {
        let format = Format::from_path(path)?;
        let bytes = std::fs::read(path).map_err(|source| MeshError::Io { path: path.display().to_string(), source })?;
        Self::parse(format, &bytes)
    }

    /// Parses bytes in a known format. Never panics.
    pub fn parse(format: Format, bytes: &[u8]) -> Result<Self, MeshError> {
        let mesh = match format {
            Format::Stl => stl::read(bytes)?,
            Format::Obj => obj::read(bytes)?,
            Format::ThreeMf => threemf::read(bytes)?,
        };
        if mesh.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        Ok(mesh)
    }

    /// Binary STL bytes.
    pub fn to_binary_stl(&self) -> Vec<u8> {
        stl::write_binary(self)
    }

    /// A 3MF package (zip with the core model).
    pub fn to_3mf(&self) -> Vec<u8> {
        threemf::write(self)
    }

    pub fn triangle(&self, index: usize) -> [Vec3; 3] {
        self.triangles[index].map(|v| self.vertices[v as usize])
    }

    pub fn corners(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        (0..self.triangles.len()).map(|i| self.triangle(i))
    }

    #[must_use]
    pub fn translated(&self, offset: Vec3) -> Self {
        Self { vertices: self.vertices.iter().map(|v| *v + offset).collect(), triangles: self.triangles.clone() }
    }

    /// Scaled per axis about the origin. A reflection (an odd number of
    /// negative factors) reverses every triangle so normals still point out.
    #[must_use]
    pub fn scaled(&self, factors: Vec3) -> Self {
        let mut triangles = self.triangles.clone();
        if factors.x * factors.y * factors.z < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        Self { vertices: self.vertices.iter().map(|v| *v * factors).collect(), triangles }
    }
}
