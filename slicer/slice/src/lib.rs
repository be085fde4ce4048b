//! From a mesh to an FDM move plan.
//!
//! Stages, each a function of the one before: [`layers::slice_mesh`] cuts the
//! mesh into a [`LayerStack`]; [`regions::classify`] splits every layer into
//! perimeters, gap fill, solid/top/bridge/sparse infill areas and support
//! areas ([`LayerRegions`]); [`toolpath::plan`] orders it all into a
//! [`MovePlan`] of typed moves, which the G-code writer turns into text.
//! [`slice`] runs them in order.
//!
//! Extrusion model (PrusaSlicer's): a line of width `w` and height `h` has a
//! cross-section of a rectangle with semicircular ends, `h (w - h (1 - π/4))`,
//! and neighbouring lines sit one *spacing* `w - h (1 - π/4)` apart, so that
//! lines at that spacing fill an area exactly.
pub mod infill;
pub mod layers;
pub mod outline;
pub mod perimeters;
pub mod place;
pub mod plan;
pub mod preview;
pub mod regions;
pub mod section;
pub mod support;
pub mod toolpath;
pub mod travel;

use dualtile_mesh::Mesh;
use dualtile_profiles::{FdmPrinter, Filament, InfillPattern};

pub use layers::{Layer, LayerStack};
pub use plan::{LayerPlan, MovePlan, Role, Step};
pub use regions::LayerRegions;
pub use section::SectionReport;

/// Where supports may stand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SupportMode {
    /// Wherever an overhang needs one: on the bed or on the model.
    #[default]
    Auto,
    Off,
    /// Only columns that reach the bed; overhangs above the model stay unsupported.
    BuildplateOnly,
}

/// How to slice, beyond what the printer and material profiles say.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SliceOptions {
    /// Default [`SupportMode::Auto`].
    pub supports: SupportMode,
    /// Overrides the profile's infill density (percent). Default: none.
    pub infill_density_percent: Option<f64>,
    /// Overrides the profile's infill pattern. Default: none.
    pub infill_pattern: Option<InfillPattern>,
    /// Open section chains whose ends are closer than this are joined. Default 0.5 mm,
    /// about a line width: a gap that size prints as if it were closed anyway.
    pub close_gaps_mm: f64,
    /// Vertices closer than this are merged before slicing. Default 1 µm.
    pub weld_tolerance_mm: f64,
    /// Route travels inside the island instead of over holes and edges
    /// (PrusaSlicer's "avoid crossing perimeters"; see [`travel`]). Default on.
    pub avoid_crossing_perimeters: bool,
    /// A routed travel may be at most this many times the straight line;
    /// longer detours travel straight, retracted and lifted. Default 2: a
    /// retraction with z-hop costs about as much time as 30 mm of extra travel
    /// at the profiles' travel speeds, and going round a round hole costs
    /// π/2 its width, which stays allowed.
    pub max_detour_ratio: f64,
    /// Polled between the slicer's passes and per layer inside them; once
    /// set, [`slice`] returns [`SliceError::Cancelled`]. Default: never.
    pub cancel: dualtile_cancel::Cancel,
}

impl Default for SliceOptions {
    fn default() -> Self {
        Self {
            supports: SupportMode::Auto,
            infill_density_percent: None,
            infill_pattern: None,
            close_gaps_mm: 0.5,
            weld_tolerance_mm: 1.0e-3,
            avoid_crossing_perimeters: true,
            max_detour_ratio: 2.0,
            cancel: dualtile_cancel::Cancel::never(),
        }
    }
}

/// Why slicing failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SliceError {
    #[error("the mesh has no triangles")]
    EmptyMesh,
    #[error("the mesh encloses no printable area at any layer")]
    NothingToPrint,
    #[error(
        "the model ({x:.1} × {y:.1} × {z:.1} mm) does not fit the printer's build volume ({bed_x:.1} × {bed_y:.1} × {bed_z:.1} mm){detail}"
    )]
    DoesNotFit { x: f64, y: f64, z: f64, bed_x: f64, bed_y: f64, bed_z: f64, detail: String },
    #[error("invalid option {field}: {message}")]
    Option { field: &'static str, message: String },
    #[error("slicing was cancelled")]
    Cancelled,
}

/// The slicer's result: the stack, its classified regions and the move plan.
#[derive(Debug, Clone)]
pub struct SlicedPrint {
    pub stack: LayerStack,
    pub regions: Vec<LayerRegions>,
    pub plan: MovePlan,
}

/// Everything a stage needs to know, resolved once from the profiles and options.
#[derive(Debug, Clone, Copy)]
pub struct Config<'a> {
    pub printer: &'a FdmPrinter,
    pub filament: &'a Filament,
    pub options: &'a SliceOptions,
}

impl Config<'_> {
    pub fn density(&self) -> f64 {
        self.options.infill_density_percent.unwrap_or(self.printer.print.infill_density_percent) / 100.0
    }

    pub fn pattern(&self) -> InfillPattern {
        self.options.infill_pattern.unwrap_or(self.printer.print.infill_pattern)
    }

    pub fn width(&self) -> f64 {
        self.printer.extruder.extrusion_width_mm
    }

    /// Centre-to-centre distance of neighbouring lines at layer height `h`.
    pub fn spacing(&self, h: f64) -> f64 {
        spacing_for_width(self.width(), h)
    }
}

/// Line spacing for width `w` at height `h` (see the crate docs).
pub fn spacing_for_width(w: f64, h: f64) -> f64 {
    w - h * (1.0 - std::f64::consts::FRAC_PI_4)
}

/// Line width whose spacing is `s` at height `h`.
pub fn width_for_spacing(s: f64, h: f64) -> f64 {
    s + h * (1.0 - std::f64::consts::FRAC_PI_4)
}

/// Slices a mesh already placed on the bed (lowest point at z = 0).
pub fn slice(
    mesh: &Mesh,
    printer: &FdmPrinter,
    filament: &Filament,
    options: &SliceOptions,
) -> Result<SlicedPrint, SliceError> {
    if let Some(d) = options.infill_density_percent {
        if !(0.0..=100.0).contains(&d) {
            return Err(SliceError::Option {
                field: "infill_density_percent",
                message: format!("must be 0–100, got {d}"),
            });
        }
    }
    let non_negative = |v: f64| v >= 0.0;
    if !non_negative(options.close_gaps_mm) || !non_negative(options.weld_tolerance_mm) {
        return Err(SliceError::Option { field: "close_gaps_mm", message: "tolerances must be ≥ 0".into() });
    }
    if options.max_detour_ratio.is_nan() || options.max_detour_ratio < 1.0 {
        return Err(SliceError::Option {
            field: "max_detour_ratio",
            message: format!(
                "must be ≥ 1 (a route is never shorter than the straight line), got {}",
                options.max_detour_ratio
            ),
        });
    }
    if mesh.triangles.is_empty() {
        return Err(SliceError::EmptyMesh);
    }
    let config = Config { printer, filament, options };
    let mut mesh = mesh.clone();
    let cleanup = mesh.clean(options.weld_tolerance_mm);
    let topology = mesh.topology();
    if !topology.is_closed_manifold() {
        tracing::warn!(?topology, "the mesh is not a closed manifold; open sections are closed where the gap is small");
    }
    tracing::debug!(?cleanup, "mesh cleaned");
    let stack = {
        let _span = tracing::info_span!("slice layers").entered();
        layers::slice_mesh(
            &mesh,
            printer.layers.first_layer_height_mm,
            printer.layers.layer_height_mm,
            options.close_gaps_mm,
        )
    };
    if stack.report.open_chains > 0 {
        tracing::warn!(
            open = stack.report.open_chains,
            length_mm = stack.report.open_length_mm,
            "section chains left open (mesh holes wider than close_gaps_mm); those outlines are dropped"
        );
    }
    let cancelled = |_| SliceError::Cancelled;
    options.cancel.check().map_err(cancelled)?;
    if stack.layers.iter().all(|l| l.region.is_empty()) {
        return Err(SliceError::NothingToPrint);
    }
    let regions = {
        let _span = tracing::info_span!("classify regions").entered();
        regions::classify(&stack, &config)
    };
    options.cancel.check().map_err(cancelled)?;
    let plan = {
        let _span = tracing::info_span!("plan moves").entered();
        toolpath::plan(&stack, &regions, &config)
    };
    options.cancel.check().map_err(cancelled)?;
    Ok(SlicedPrint { stack, regions, plan })
}
