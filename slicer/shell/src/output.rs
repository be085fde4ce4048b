//! The shell's files: shell.stl, shell.3mf, shell.json, shell.png and midsurface.json (the FEM stage's input).
use std::path::{Path, PathBuf};

use dualtile_fem::{MidSurface, SurfaceMesh};
use serde::Serialize;

use crate::check::BodyReport;
use crate::cut::CutSurface;
use crate::placement::Placement;
use crate::surface::MappedSurface;
use crate::thicken::Thickened;
use crate::{Shell, ShellError, ShellOptions};

/// The paper's sphere (Liu et al. 2020, Table 1), to print next to ours.
pub const PAPER_SPHERE: PaperReference = PaperReference { size_cm: [10.0, 10.0, 10.0], volume_cm3: 35.0, tiles: 146 };

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperReference {
    pub size_cm: [f64; 3],
    pub volume_cm3: f64,
    pub tiles: usize,
}

/// How much the map stretches, over all faces and over the faces where holes may be cut.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DistortionSummary {
    /// 3D area over map area, smallest and largest over the faces, and the area-weighted mean.
    pub area_ratio_min: f64,
    pub area_ratio_max: f64,
    pub area_ratio_mean: f64,
    /// Largest and area-weighted mean angle distortion (degrees).
    pub angle_distortion_max_deg: f64,
    pub angle_distortion_mean_deg: f64,
    pub faces: usize,
}

/// shell.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShellReport {
    /// Hollow tiles cut through the wall.
    pub tiles_cut: usize,
    /// Hollow tiles over the surface left solid (the map stretches too much there, or a rim is too near).
    pub tiles_left_solid: usize,
    /// Of those, the ones left solid because they came within the margin of the map's outline (a closed model's
    /// seam, an open surface's rim).
    pub tiles_left_solid_at_boundary: usize,
    /// Of `tiles_cut`, the holes that are pieces of hollow tiles clipped at a rim or seam instead of left solid.
    pub tiles_clipped: usize,
    /// Share of the surface's area left out of the pattern: farther than half a tile from every hole cut and
    /// outside the half-tile bands along rims and seams (see [`crate::coverage`]).
    pub uncut_area_fraction: f64,
    /// The figures `uncut_area_fraction` comes from.
    pub coverage: crate::coverage::Coverage,
    pub seams: Vec<String>,
    pub placement: Option<Placement>,
    pub wall_mm: f64,
    /// Thinnest wall measured on the body (mm).
    pub min_wall_mm: f64,
    pub volume_cm3: f64,
    pub bounding_box_mm: [[f64; 3]; 2],
    pub size_mm: [f64; 3],
    pub distortion_all_faces: DistortionSummary,
    pub distortion_cut_faces: DistortionSummary,
    /// Vertices where the offset was clamped because the surface bends tighter than half the wall.
    pub clamped_vertices: usize,
    pub min_radius_of_curvature_mm: f64,
    /// Boundary loops of the cut mid-surface (holes plus the surface's own rims).
    pub boundary_loops: usize,
    pub body: BodyReport,
    pub paper_sphere: PaperReference,
    /// How a user's model was repaired and mapped (absent for primitives).
    pub model: Option<crate::ModelSummary>,
}

impl ShellReport {
    pub(crate) fn new(
        surface: &MappedSurface,
        cut: &CutSurface,
        thick: &Thickened,
        body: &BodyReport,
        min_wall_mm: f64,
        placement: Option<Placement>,
        options: &ShellOptions,
    ) -> Self {
        let bounds = thick.mesh.bounds().expect("a shell has triangles");
        let stretch = surface.stretch();
        let areas: Vec<f64> = (0..stretch.len()).map(|t| surface.uv_signed_area(t).abs()).collect();
        let summarise = |keep: &dyn Fn(usize) -> bool| {
            let faces: Vec<usize> = (0..stretch.len()).filter(|&t| keep(t) && stretch[t].sigma_min > 0.0).collect();
            let total: f64 = faces.iter().map(|&t| areas[t]).sum::<f64>().max(f64::MIN_POSITIVE);
            let ratio = |t: usize| stretch[t].area_ratio();
            let angle = |t: usize| stretch[t].angle_distortion_deg();
            DistortionSummary {
                area_ratio_min: faces.iter().map(|&t| ratio(t)).fold(f64::INFINITY, f64::min),
                area_ratio_max: faces.iter().map(|&t| ratio(t)).fold(0.0, f64::max),
                area_ratio_mean: faces.iter().map(|&t| ratio(t) * areas[t]).sum::<f64>() / total,
                angle_distortion_max_deg: faces.iter().map(|&t| angle(t)).fold(0.0, f64::max),
                angle_distortion_mean_deg: faces.iter().map(|&t| angle(t) * areas[t]).sum::<f64>() / total,
                faces: faces.len(),
            }
        };
        let c = &options.cut;
        let faithful = |t: usize| {
            stretch[t].sigma_min >= c.min_stretch && stretch[t].sigma_max <= c.max_anisotropy * stretch[t].sigma_min
        };
        Self {
            tiles_cut: cut.holes_cut,
            tiles_left_solid: cut.holes_dropped,
            tiles_left_solid_at_boundary: cut.holes_dropped_at_boundary,
            tiles_clipped: cut.holes_clipped,
            uncut_area_fraction: 0.0,
            coverage: crate::coverage::Coverage::default(),
            seams: surface.seams.clone(),
            placement,
            wall_mm: options.wall_mm,
            min_wall_mm,
            volume_cm3: body.volume_mm3 / 1000.0,
            bounding_box_mm: [bounds.min.to_array(), bounds.max.to_array()],
            size_mm: bounds.size().to_array(),
            distortion_all_faces: summarise(&|_| true),
            distortion_cut_faces: summarise(&faithful),
            clamped_vertices: thick.clamped_vertices,
            min_radius_of_curvature_mm: thick.min_radius_mm,
            boundary_loops: cut.boundary_loops,
            body: *body,
            paper_sphere: PAPER_SPHERE,
            model: None,
        }
    }
}

impl ShellReport {
    /// The report with its coverage figures (see [`crate::coverage`]).
    pub(crate) fn with_coverage(self, coverage: crate::coverage::Coverage) -> Self {
        Self { uncut_area_fraction: coverage.uncut_area_fraction, coverage, ..self }
    }
}

impl Shell {
    /// The FEM stage's input: the cut mid-surface, its thickness and the connector sites.
    pub fn midsurface(&self) -> MidSurface {
        MidSurface {
            surface: SurfaceMesh {
                positions: self.mid.vertices.iter().map(glam::DVec3::to_array).collect(),
                triangles: self.mid.triangles.clone(),
            },
            thickness_mm: self.thickness_mm.clone(),
            connectors: self.connectors.iter().map(glam::DVec3::to_array).collect(),
        }
    }

    pub fn report_json(&self) -> String {
        serde_json::to_string_pretty(&self.report).expect("a report always serialises") + "\n"
    }

    /// Writes the five files into `dir` (created if missing) and returns their paths.
    pub fn write(&self, dir: &Path, render_px: u32) -> Result<Vec<PathBuf>, ShellError> {
        let io = |path: &Path, source| ShellError::Io { path: path.display().to_string(), source };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let files: Vec<(&str, Vec<u8>)> = vec![
            ("shell.stl", self.mesh.to_binary_stl()),
            ("shell.3mf", self.mesh.to_3mf()),
            ("shell.json", self.report_json().into_bytes()),
            (
                "shell.png",
                crate::render::render_textured(
                    &self.mesh,
                    render_px,
                    Some(self.mid.vertices.len()),
                    self.texture.as_deref(),
                )?,
            ),
            ("midsurface.json", self.midsurface().to_json().into_bytes()),
        ];
        let mut paths = Vec::new();
        for (name, bytes) in files {
            let path = dir.join(name);
            std::fs::write(&path, bytes).map_err(|e| io(&path, e))?;
            paths.push(path);
        }
        Ok(paths)
    }
}
