//! The shell as a design the FEM loop ([`dualtile_fem::enhance`]) can rebuild: it keeps the surface, the tiling
//! and the placement, so it can re-cut the holes with wider connectors, which a bare `midsurface.json` cannot.
//!
//! Parameters:
//! - one connector width per placed connector copy of the initial shell ([`Shell::connectors`] of
//!   [`ShellDesign::base`], each with its point in the map's plane): the loop widens only the copies near
//!   over-stressed nodes, and [`crate::shell_with_widened_copies`] re-cuts just the holes around them
//!   ([`crate::widen`]), so the added volume stays where the stress is (Liu Eq. 4 minimises it). A copy's width
//!   never falls below the initial uniform one;
//! - one wall thickness per vertex of the *initial* mid-surface ([`ShellDesign::base`]). Re-cutting with other
//!   widths moves the hole outlines and re-meshes the surface, so its vertices change; each new vertex takes the
//!   thickness of the nearest initial vertex (by 3D position). Thickening is therefore exact away from the holes and
//!   follows the nearest old vertex next to a re-cut outline.
use std::sync::{Arc, Mutex};

use dualtile_fem::stage::{self, StageError, StageOptions, StageOutcome};
use dualtile_fem::{BuiltDesign, Design, DesignParams, Elastic, LoadCase, SurfaceMesh, extrude_shell};
use dualtile_mesh::{Mesh, Vec3};
use dualtile_tiling::Tiling;

use crate::from_model::ModelSurface;
use crate::placement::Placement;
use crate::surface::MappedSurface;
use crate::widen::LocalWidening;
use crate::{
    Shell, ShellError, ShellOptions, body_report, choose_placement, min_thickness, shell_with_widened_copies, thicken,
};

/// A re-cut of the holes for one set of connector widths: the shell at the uniform wall.
struct Recut {
    widths: Vec<f64>,
    shell: Shell,
}

/// A shell that can be rebuilt with other connector widths and wall thicknesses.
pub struct ShellDesign {
    surface: MappedSurface,
    tiling: Tiling,
    placement: Placement,
    options: ShellOptions,
    solid: dualtile_fem::ShellOptions,
    base: Shell,
    sites: Vec<Vec<[f64; 3]>>,
    /// Cells of the base mid-surface's vertices, to find the nearest one fast.
    grid: VertexGrid,
    /// The last re-cut: the loop rebuilds with the same widths while it thickens.
    last: Mutex<Option<Arc<Recut>>>,
    /// The placed pattern at each uniform width a copy has been widened to (the loop steps through a few).
    wide: Mutex<Vec<(f64, dualtile_geom::PeriodicPattern)>>,
}

impl std::fmt::Debug for ShellDesign {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShellDesign")
            .field("placement", &self.placement)
            .field("connectors", &self.sites.len())
            .field("vertices", &self.base.mid.vertices.len())
            .finish_non_exhaustive()
    }
}

impl ShellDesign {
    /// The design at `options`' uniform connector width and wall, placed as [`crate::make_shell`] places it;
    /// `solid` says how the FEM meshes the wall (layers through it).
    pub fn new(
        surface: &MappedSurface,
        tiling: &Tiling,
        options: &ShellOptions,
        solid: dualtile_fem::ShellOptions,
    ) -> Result<Self, ShellError> {
        options.validate()?;
        surface.validate()?;
        let placement = choose_placement(surface, tiling, options)?;
        Self::with_placement(surface, tiling, placement, options, solid)
    }

    /// As [`ShellDesign::new`] with a given placement.
    pub fn with_placement(
        surface: &MappedSurface,
        tiling: &Tiling,
        placement: Placement,
        options: &ShellOptions,
        solid: dualtile_fem::ShellOptions,
    ) -> Result<Self, ShellError> {
        options.validate()?;
        let base = shell_with_widened_copies(
            surface,
            tiling,
            placement,
            options.connector_width_mm,
            &LocalWidening::default(),
            options,
        )?;
        let widths = vec![options.connector_width_mm; base.connectors.len()];
        let sites = base.connectors.iter().map(|p| vec![p.to_array()]).collect();
        let grid = VertexGrid::new(&base.mid.vertices, options.cut.edge_mm);
        let recut = Arc::new(Recut { widths, shell: base.clone() });
        Ok(Self {
            surface: surface.clone(),
            tiling: tiling.clone(),
            placement,
            options: options.clone(),
            solid,
            base,
            sites,
            grid,
            last: Mutex::new(Some(recut)),
            wide: Mutex::new(Vec::new()),
        })
    }

    pub fn placement(&self) -> Placement {
        self.placement
    }

    /// The shell at the initial parameters; its mid-surface vertices are the ones thickness is given for.
    pub fn base(&self) -> &Shell {
        &self.base
    }

    /// The printable shell for `params`: holes re-cut with its connector widths, the wall thickened by its
    /// thickness (mapped to the re-cut mid-surface by nearest initial vertex).
    pub fn shell(&self, params: &DesignParams) -> Result<Shell, ShellError> {
        let r = self.recut(params)?;
        let thickness = self.thickness_on(&r.shell.mid, params);
        let mut shell = r.shell.clone();
        let thick = thicken(&shell.mid, &thickness)?;
        let body = body_report(&thick.mesh);
        if !body.is_one_closed_outward_body() {
            return Err(ShellError::Shell(format!("the thickened shell is not one closed outward body: {body:?}")));
        }
        let widest = thickness.iter().copied().fold(self.options.wall_mm, f64::max);
        let report = &mut shell.report;
        report.min_wall_mm = min_thickness(&thick.mesh, 3.0 * widest);
        report.volume_cm3 = body.volume_mm3 / 1000.0;
        report.clamped_vertices = thick.clamped_vertices;
        report.body = body;
        if let Some(bounds) = thick.mesh.bounds() {
            report.bounding_box_mm = [bounds.min.to_array(), bounds.max.to_array()];
            report.size_mm = bounds.size().to_array();
        }
        shell.mesh = thick.mesh;
        shell.thickness_mm = thickness;
        Ok(shell)
    }

    fn check(&self, params: &DesignParams) -> Result<(), ShellError> {
        let (nw, nt) = (self.sites.len(), self.base.mid.vertices.len());
        if params.connector_width_mm.len() != nw || params.thickness_mm.len() != nt {
            return Err(ShellError::Options(format!(
                "{} connector widths for {nw} connector copies, {} thicknesses for {nt} mid-surface vertices",
                params.connector_width_mm.len(),
                params.thickness_mm.len()
            )));
        }
        Ok(())
    }

    fn recut(&self, params: &DesignParams) -> Result<Arc<Recut>, ShellError> {
        self.check(params)?;
        let mut last = self.last.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(r) = last.as_ref().filter(|r| r.widths == params.connector_width_mm) {
            return Ok(Arc::clone(r));
        }
        let widening = self.widening(&params.connector_width_mm)?;
        let shell = shell_with_widened_copies(
            &self.surface,
            &self.tiling,
            self.placement,
            self.options.connector_width_mm,
            &widening,
            &self.options,
        )?;
        let r = Arc::new(Recut { widths: params.connector_width_mm.clone(), shell });
        *last = Some(Arc::clone(&r));
        Ok(r)
    }

    /// The copies wider than the uniform width, with the placed pattern at each width they use (fabricated once
    /// per width and kept).
    fn widening(&self, widths: &[f64]) -> Result<LocalWidening, ShellError> {
        let base = self.options.connector_width_mm;
        let mut wide = self.wide.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let mut used: Vec<(f64, dualtile_geom::PeriodicPattern)> = Vec::new();
        let mut sites = Vec::new();
        for (k, &w) in widths.iter().enumerate() {
            if !(w.is_finite() && w >= base) {
                return Err(ShellError::Options(format!(
                    "connector copy {k}: width {w} mm is below the uniform {base} mm (copies may only widen)"
                )));
            }
            if w == base {
                continue;
            }
            let slot = if let Some(i) = used.iter().position(|(u, _)| *u == w) {
                i
            } else {
                let pattern = if let Some((_, p)) = wide.iter().find(|(u, _)| *u == w) {
                    p.clone()
                } else {
                    let widths = vec![w; self.tiling.tiling_vertices.len()];
                    let p = crate::pattern::placed_pattern(&self.tiling, &self.placement, &widths)?.hollows;
                    wide.push((w, p.clone()));
                    p
                };
                used.push((w, pattern));
                used.len() - 1
            };
            sites.push((self.base.connector_uv[k], slot));
        }
        Ok(LocalWidening { patterns: used, sites, u_period: self.surface.u_period, min_side_mm: base })
    }

    /// For each vertex of a re-cut mid-surface, the initial vertex whose thickness it takes.
    fn nearest_base(&self, mid: &Mesh) -> Vec<u32> {
        mid.vertices.iter().map(|&p| self.grid.nearest(&self.base.mid.vertices, p)).collect()
    }

    fn thickness_on(&self, mid: &Mesh, params: &DesignParams) -> Vec<f64> {
        self.nearest_base(mid).iter().map(|&b| params.thickness_mm[b as usize]).collect()
    }
}

impl Design for ShellDesign {
    fn initial(&self) -> DesignParams {
        DesignParams {
            connector_width_mm: vec![self.options.connector_width_mm; self.sites.len()],
            thickness_mm: self.base.thickness_mm.clone(),
        }
    }

    fn connector_positions(&self) -> Vec<[f64; 3]> {
        self.sites.iter().map(|s| s[0]).collect()
    }

    fn connector_sites(&self) -> Vec<Vec<[f64; 3]>> {
        self.sites.clone()
    }

    fn vertex_positions(&self) -> Vec<[f64; 3]> {
        self.base.mid.vertices.iter().map(Vec3::to_array).collect()
    }

    fn build(&self, params: &DesignParams) -> Result<BuiltDesign, String> {
        let r = self.recut(params).map_err(|e| e.to_string())?;
        let nearest = self.nearest_base(&r.shell.mid);
        let thickness: Vec<f64> = nearest.iter().map(|&b| params.thickness_mm[b as usize]).collect();
        let surface = SurfaceMesh {
            positions: r.shell.mid.vertices.iter().map(Vec3::to_array).collect(),
            triangles: r.shell.mid.triangles.clone(),
        };
        let solid = extrude_shell(&surface, &thickness, &self.solid).map_err(|e| e.to_string())?;
        let vertex_of_node = solid.vertex_of_node.iter().map(|&v| nearest[v as usize]).collect();
        Ok(BuiltDesign { mesh: solid.mesh, vertex_of_node })
    }

    /// Both meshes must be sound: the analysed solid closed and consistently oriented (the FEM's own check, so
    /// the stress the loop settled on is a closed part's), and the printed mesh, the thickened shell, closed,
    /// manifold, outward and one body.
    fn check_final(&self, params: &DesignParams, built: &BuiltDesign) -> Result<(), String> {
        built.mesh.check_watertight().map_err(|e| format!("the analysed solid: {e}"))?;
        self.shell(params).map(|_| ()).map_err(|e| e.to_string())
    }
}

/// A uniform grid of points for nearest-point queries; cells about one re-meshing edge wide.
#[derive(Debug, Clone)]
struct VertexGrid {
    origin: Vec3,
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl VertexGrid {
    fn new(points: &[Vec3], cell: f64) -> Self {
        let lo = points.iter().fold(Vec3::splat(f64::INFINITY), |m, p| m.min(*p));
        let hi = points.iter().fold(Vec3::splat(f64::NEG_INFINITY), |m, p| m.max(*p));
        let extent = (hi - lo).max(Vec3::ZERO);
        // At most about 64 cells per axis per cube root of the count: enough to keep each query local.
        let cap = ((points.len() as f64).cbrt() * 4.0).max(1.0);
        let cell = cell.max(extent.max_element() / cap).max(1e-6);
        let dims = [extent.x, extent.y, extent.z].map(|e| (e / cell) as usize + 1);
        let key = |p: Vec3| -> usize {
            let c = [(p.x - lo.x) / cell, (p.y - lo.y) / cell, (p.z - lo.z) / cell];
            let i = [0, 1, 2].map(|k| (c[k].max(0.0) as usize).min(dims[k] - 1));
            (i[2] * dims[1] + i[1]) * dims[0] + i[0]
        };
        let cells = dims[0] * dims[1] * dims[2];
        let mut start = vec![0u32; cells + 1];
        for p in points {
            start[key(*p) + 1] += 1;
        }
        for i in 0..cells {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; points.len()];
        for (i, p) in points.iter().enumerate() {
            let k = key(*p);
            items[fill[k] as usize] = i as u32;
            fill[k] += 1;
        }
        Self { origin: lo, cell, dims, start, items }
    }

    /// The index of the point nearest `p`: rings of cells outwards until the best found is closer than the
    /// next ring can be.
    fn nearest(&self, points: &[Vec3], p: Vec3) -> u32 {
        let c = (p - self.origin) / self.cell;
        let at = [c.x, c.y, c.z];
        let centre = [0, 1, 2].map(|k| (at[k].max(0.0) as usize).min(self.dims[k] - 1) as i64);
        let mut best = (f64::INFINITY, 0u32);
        let widest = *self.dims.iter().max().unwrap_or(&1) as i64;
        for ring in 0..=widest {
            for dz in -ring..=ring {
                for dy in -ring..=ring {
                    for dx in -ring..=ring {
                        if dx.abs().max(dy.abs()).max(dz.abs()) != ring {
                            continue;
                        }
                        let i = [centre[0] + dx, centre[1] + dy, centre[2] + dz];
                        if (0..3).any(|k| i[k] < 0 || i[k] >= self.dims[k] as i64) {
                            continue;
                        }
                        let key = (i[2] as usize * self.dims[1] + i[1] as usize) * self.dims[0] + i[0] as usize;
                        for &v in &self.items[self.start[key] as usize..self.start[key + 1] as usize] {
                            let d = points[v as usize].distance_squared(p);
                            if d < best.0 {
                                best = (d, v);
                            }
                        }
                    }
                }
            }
            // Every point not yet seen is at least `ring` cells from p's cell.
            let reach = ring as f64 * self.cell;
            if best.0.is_finite() && best.0 <= reach * reach {
                break;
            }
        }
        best.1
    }
}

/// Why [`optimize_shell`] failed.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    #[error(transparent)]
    Shell(#[from] ShellError),
    #[error(transparent)]
    Fem(#[from] StageError),
}

impl OptimizeError {
    /// Whether the input (surface, tiling, load case, material) is at fault rather than the program.
    pub fn is_user_error(&self) -> bool {
        match self {
            Self::Shell(e) => !matches!(e, ShellError::Internal(_)),
            Self::Fem(e) => e.is_user_error(),
        }
    }
}

/// The optimised shell and the FEM outcome that chose it.
#[derive(Debug)]
pub struct Optimized {
    pub shell: Shell,
    /// fem.json's content (iteration history, stop reason), the final analysis and parameters.
    pub outcome: StageOutcome,
}

impl Optimized {
    /// Writes the shell's files (shell.stl, shell.3mf, shell.json, shell.png, midsurface.json with the final
    /// thickness) and the FEM's (fem.json, fem.vtu, stress.png) into `dir`.
    pub fn write(
        &self,
        dir: &std::path::Path,
        render_px: u32,
        render: &dualtile_fem::output::RenderOptions,
    ) -> Result<Vec<std::path::PathBuf>, OptimizeError> {
        let mut files = self.shell.write(dir, render_px)?;
        files.extend(stage::write(dir, &self.outcome, None, render)?);
        Ok(files)
    }
}

/// `dualtile shell … --optimize`: the shell as [`crate::make_shell`] lays it out (holes from
/// `dualtile_pattern::fabricate`), then the FEM loop widens connectors and thickens the wall until the von Mises
/// stress is below yield / safety factor or a bound is hit (`fem.optimize` is implied).
pub fn optimize_shell(
    surface: &MappedSurface,
    tiling: &Tiling,
    options: &ShellOptions,
    case: &LoadCase,
    material: &Elastic,
    fem: &StageOptions,
) -> Result<Optimized, OptimizeError> {
    let design = ShellDesign::new(surface, tiling, options, fem.shell.clone())?;
    let mut fem = fem.clone();
    fem.optimize = true;
    let outcome = stage::run_design(&design, case, material, &fem)?;
    let shell = design.shell(&outcome.params)?;
    Ok(Optimized { shell, outcome })
}

/// `dualtile shell --model … --optimize`: [`optimize_shell`] on a mapped model, cut with the options
/// [`crate::make_model_shell`] uses ([`crate::from_model::model_shell_options`]). The model's flattening is the one
/// in `model` (computed once by [`crate::map_model`]); every re-cut of the loop reuses it, so only the 2D cut, the
/// seam zip and the thickening are redone per iteration. The shell's report carries the model's summary.
pub fn optimize_model_shell(
    model: &ModelSurface,
    tiling: &Tiling,
    options: &ShellOptions,
    case: &LoadCase,
    material: &Elastic,
    fem: &StageOptions,
) -> Result<Optimized, OptimizeError> {
    let options = crate::from_model::model_shell_options(options);
    let mut optimized = optimize_shell(&model.surface, tiling, &options, case, material, fem)?;
    optimized.shell.report.model = Some(model.summary.clone());
    Ok(optimized)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_finds_the_nearest_point() {
        let points: Vec<Vec3> = (0..500)
            .map(|i| {
                let t = f64::from(i);
                Vec3::new((t * 0.37).sin() * 20.0, (t * 0.91).cos() * 15.0, (t * 0.13).sin() * 5.0)
            })
            .collect();
        let grid = VertexGrid::new(&points, 2.0);
        for k in 0..200 {
            let t = f64::from(k) * 1.7;
            let q = Vec3::new(t.sin() * 25.0, (t * 1.3).cos() * 18.0, (t * 0.7).sin() * 8.0);
            let brute = (0..points.len()).min_by(|&a, &b| points[a].distance(q).total_cmp(&points[b].distance(q)));
            let got = grid.nearest(&points, q) as usize;
            assert!((points[got].distance(q) - points[brute.unwrap()].distance(q)).abs() < 1e-12, "query {q}");
        }
    }
}
