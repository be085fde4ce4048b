//! The one-piece dual variant for laser cutting (Liu et al. 2020 §5, Fig. 14
//! lower row): one sheet that comes apart into exactly two interlocking pieces,
//! every solid tile with its frame and every hollow tile with its own.
//!
//! [`LaserJob::plan`] turns a [`Tiling`] into the two pieces, the
//! kerf-compensated cut paths in cutting order and the estimates;
//! [`LaserJob::write`] writes `cut.svg`, `cut.dxf`, `laser.json` and
//! `preview.png`.
//!
//! Design (why exactly two pieces): see [`topology`] for the bridges, which
//! make parallel solid chains and hollow chains between them; the tiling is
//! turned so the chains run up the sheet, the solid chains end on a U-shaped
//! solid frame (bottom, left and right edges) and the hollow chains hang from a
//! hollow frame along the top edge, like two interlocking combs.
//!
//! Kerf: the solid piece keeps its nominal size. Every interior cut runs half
//! a kerf outside it, so the beam takes its kerf from the hollow side (hollow
//! bridges are designed a kerf wider on each side to come out at their nominal
//! width), and the sheet outline runs half a kerf outside the sheet.
pub mod design;
pub mod dxf;
pub mod paths;
mod preview;
pub mod report;
pub mod svg;
pub mod topology;

use std::path::Path;

use dualtile_geom::raster::Rgba;
use dualtile_geom::{BoundingBox, DAffine2, Point, Region};
use dualtile_profiles::{LaserCutter, OperationColors, Sheet};
use dualtile_tiling::{TileKind, Tiling};
use serde::Serialize;

pub use design::{Bridge, scale_for_tiles};
pub use dualtile_pattern::BorderIslands;
pub use paths::{CutPath, Operation};

/// Solid piece in the preview: the tiling previews' teal.
pub const SOLID_RGBA: Rgba = dualtile_tiling::output::SOLID_RGBA;
/// Hollow piece in the preview: the tiling previews' sand.
pub const HOLLOW_RGBA: Rgba = dualtile_tiling::output::HOLLOW_RGBA;

/// What a laser job is made from, beyond the tiling and the profiles.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct LaserOptions {
    /// Sheet width and height (mm). No default size fits every bed: 300 × 200 mm.
    pub sheet_mm: [f64; 2],
    /// Kerf (mm); `None` takes the cutter profile's kerf for the material.
    pub kerf_mm: Option<f64>,
    /// Narrowest bridge (mm); `None` takes the material's `min_bridge_width_mm`.
    /// A smaller value than the material's is refused.
    pub bridge_width_mm: Option<f64>,
    /// Width of each frame strip along the sheet edges (mm). Default 8 mm.
    pub frame_mm: f64,
    /// Scale applied to the tiling before it is laid on the sheet. Default 1
    /// ([`scale_for_tiles`] finds one for a tile count).
    pub scale: f64,
    /// Tiles the frames cut: clipped by the frames (default; a clipped tile
    /// stays joined to its piece through its own bridges, or changes sides),
    /// or joined whole to the frame they reach.
    pub border_islands: BorderIslands,
    /// Operation colours in cut.svg; `None` takes the cutter profile's.
    pub colors: Option<OperationColors>,
    /// Stroke width of the paths in cut.svg (mm): a hairline. Default 0.025 mm
    /// (0.001 in, what Epilog/Trotec drivers and LightBurn take as a vector cut).
    pub hairline_mm: f64,
    /// Polled between the planning steps; once set, [`LaserJob::plan`] returns
    /// [`LaserError::Cancelled`]. Default: never.
    pub cancel: dualtile_cancel::Cancel,
}

impl Default for LaserOptions {
    fn default() -> Self {
        Self {
            sheet_mm: [300.0, 200.0],
            kerf_mm: None,
            bridge_width_mm: None,
            frame_mm: 8.0,
            scale: 1.0,
            border_islands: BorderIslands::Clip,
            colors: None,
            hairline_mm: 0.025,
            cancel: dualtile_cancel::Cancel::never(),
        }
    }
}

impl LaserOptions {
    #[must_use]
    pub fn with_sheet(mut self, width_mm: f64, height_mm: f64) -> Self {
        self.sheet_mm = [width_mm, height_mm];
        self
    }
    #[must_use]
    pub fn with_kerf(mut self, kerf_mm: Option<f64>) -> Self {
        self.kerf_mm = kerf_mm;
        self
    }
    #[must_use]
    pub fn with_bridge_width(mut self, width_mm: Option<f64>) -> Self {
        self.bridge_width_mm = width_mm;
        self
    }
    #[must_use]
    pub fn with_frame(mut self, frame_mm: f64) -> Self {
        self.frame_mm = frame_mm;
        self
    }
    #[must_use]
    pub fn with_scale(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }
    #[must_use]
    pub fn with_border_islands(mut self, border_islands: BorderIslands) -> Self {
        self.border_islands = border_islands;
        self
    }
}

/// Why a laser job could not be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LaserError {
    #[error("{field} must be {expected}, got {got}")]
    BadOption { field: &'static str, expected: String, got: f64 },
    #[error("the cutter has no settings for material `{material}`; it has: {}", available.join(", "))]
    UnknownMaterial { material: String, available: Vec<String> },
    #[error("sheet {sheet_w}×{sheet_h} mm is larger than the cutter's bed {bed_w}×{bed_h} mm")]
    SheetLargerThanBed { sheet_w: f64, sheet_h: f64, bed_w: f64, bed_h: f64 },
    #[error(
        "sheet {sheet_w}×{sheet_h} mm is too small for one period of the tiling: inside the {frame} mm frames it \
         needs at least {need_w:.1}×{need_h:.1} mm (use a bigger sheet or a smaller --scale)"
    )]
    SheetTooSmall { sheet_w: f64, sheet_h: f64, frame: f64, need_w: f64, need_h: f64 },
    #[error(
        "kerf {kerf} mm must be smaller than the bridge width {bridge} mm, or the beam would burn the bridges away"
    )]
    KerfTooWide { kerf: f64, bridge: f64 },
    #[error("bridge width {bridge} mm is below the material's minimum bridge width {min} mm")]
    BridgeBelowMaterialMinimum { bridge: f64, min: f64 },
    #[error("the sheet would hold {count} tiles (more than {max}); use a larger --scale")]
    TooManyTiles { count: usize, max: usize },
    #[error("the tiling is not a checkerboard of four-cornered tiles near ({x:.3}, {y:.3}) mm: {why}")]
    NotCheckerboard { x: f64, y: f64, why: &'static str },
    #[error("laser planning was cancelled")]
    Cancelled,
}

/// Everything the files are made from.
#[derive(Debug, Clone)]
pub struct LaserJob {
    pub sheet_mm: [f64; 2],
    pub kerf_mm: f64,
    pub bridge_width_mm: f64,
    pub material: String,
    pub cutter: String,
    /// Tiling coordinates (mm, after `scale`) to sheet coordinates (mm, origin at the sheet's lower left).
    pub placement: DAffine2,
    /// The two pieces as they come off the cutter (kerf removed).
    pub solid_piece: Region,
    pub hollow_piece: Region,
    pub bridges: Vec<Bridge>,
    /// Cut and score paths, in cutting order.
    pub paths: Vec<CutPath>,
    pub colors: OperationColors,
    pub hairline_mm: f64,
    /// Hollow crumbs too thin to survive the kerf, merged into the solid piece.
    pub merged_scraps: usize,
    /// Clipped tiles (or parts) at the frames that were cut loose or too thin, given to the other piece.
    pub dropped_at_frames: usize,
    pub cut_length_mm: f64,
    pub travel_length_mm: f64,
    pub estimated_time_s: f64,
    /// The tiling's tiles that overlap the sheet, in sheet coordinates (for preview.png).
    pub tiles: Vec<(TileKind, dualtile_geom::Polygon)>,
}

/// Tiles a sheet may hold before planning refuses (a guard against a tiny scale).
pub const MAX_TILES: usize = 20_000;

impl LaserJob {
    /// Plans the one-piece sheet for `tiling` on `cutter` in `material`.
    pub fn plan(
        tiling: &Tiling,
        cutter: &LaserCutter,
        material_name: &str,
        sheet: &Sheet,
        options: &LaserOptions,
    ) -> Result<Self, LaserError> {
        let settings = cutter.materials.get(material_name).ok_or_else(|| LaserError::UnknownMaterial {
            material: material_name.to_owned(),
            available: cutter.materials.keys().cloned().collect(),
        })?;
        let [w, h] = options.sheet_mm;
        positive("sheet width", w)?;
        positive("sheet height", h)?;
        positive("frame width", options.frame_mm)?;
        positive("scale", options.scale)?;
        positive("hairline", options.hairline_mm)?;
        if w > cutter.bed.size_x_mm || h > cutter.bed.size_y_mm {
            return Err(LaserError::SheetLargerThanBed {
                sheet_w: w,
                sheet_h: h,
                bed_w: cutter.bed.size_x_mm,
                bed_h: cutter.bed.size_y_mm,
            });
        }
        let kerf = options.kerf_mm.unwrap_or(settings.kerf_mm);
        if !(kerf.is_finite() && kerf >= 0.0) {
            return Err(LaserError::BadOption { field: "kerf", expected: "≥ 0 mm".into(), got: kerf });
        }
        let bridge = options.bridge_width_mm.unwrap_or(sheet.min_bridge_width_mm);
        positive("bridge width", bridge)?;
        if bridge < sheet.min_bridge_width_mm {
            return Err(LaserError::BridgeBelowMaterialMinimum { bridge, min: sheet.min_bridge_width_mm });
        }
        if kerf >= bridge {
            return Err(LaserError::KerfTooWide { kerf, bridge });
        }
        let frame = options.frame_mm.max(bridge);
        let cancelled = |_| LaserError::Cancelled;
        options.cancel.check().map_err(cancelled)?;
        let layout = design::Design::new(tiling, options.scale, [w, h], frame, kerf, bridge, options.border_islands)?;
        options.cancel.check().map_err(cancelled)?;
        let paths = paths::cut_paths(&layout.solid_nominal, [w, h], kerf);
        options.cancel.check().map_err(cancelled)?;
        let ordered = paths::order(paths);
        options.cancel.check().map_err(cancelled)?;
        let cut_length_mm: f64 = ordered.iter().map(CutPath::length).sum();
        let travel_length_mm = paths::travel_length(&ordered);
        let passes = f64::from(settings.cut.passes);
        let estimated_time_s =
            cut_length_mm * passes / settings.cut.speed_mm_s + travel_length_mm / cutter.travel_speed_mm_s;
        let bridges = paths::measure_bridges(&layout.bridges, &ordered, kerf);
        Ok(Self {
            sheet_mm: [w, h],
            kerf_mm: kerf,
            bridge_width_mm: bridge,
            material: material_name.to_owned(),
            cutter: cutter.display_name.clone(),
            placement: layout.placement,
            solid_piece: layout.solid_actual,
            hollow_piece: layout.hollow_actual,
            bridges,
            paths: ordered,
            colors: options.colors.clone().unwrap_or_else(|| cutter.colors.clone()),
            hairline_mm: options.hairline_mm,
            merged_scraps: layout.merged_scraps,
            dropped_at_frames: layout.dropped_at_frames,
            cut_length_mm,
            travel_length_mm,
            estimated_time_s,
            tiles: preview::sheet_tiles(tiling, layout.placement, [w, h]),
        })
    }

    /// The narrowest bridge as measured on the cut paths.
    pub fn min_bridge_width_mm(&self) -> Option<f64> {
        self.bridges.iter().map(|b| b.width_mm).reduce(f64::min)
    }

    /// What cut.svg's and cut.dxf's geometry covers: the sheet and the outline cut around it.
    pub fn extent(&self) -> BoundingBox {
        let half = self.kerf_mm / 2.0;
        BoundingBox { min: Point::splat(-half), max: Point::new(self.sheet_mm[0] + half, self.sheet_mm[1] + half) }
    }

    pub fn svg(&self) -> String {
        svg::write(&self.paths, self.extent(), &self.colors, self.hairline_mm)
    }

    pub fn dxf(&self) -> String {
        dxf::write(&self.paths)
    }

    pub fn report(&self) -> report::LaserReport {
        report::LaserReport::of(self)
    }

    /// The two pieces on white (the kerf channels stay white), each tile in its kind's two tones, outlined.
    pub fn preview_png(&self) -> Result<Vec<u8>, dualtile_geom::raster::RasterError> {
        preview::png(self)
    }

    /// Writes cut.svg, cut.dxf, laser.json and preview.png into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("cut.svg"), self.svg())?;
        std::fs::write(dir.join("cut.dxf"), self.dxf())?;
        std::fs::write(dir.join("laser.json"), self.report().to_json())?;
        std::fs::write(dir.join("preview.png"), self.preview_png().map_err(std::io::Error::other)?)
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), LaserError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(LaserError::BadOption { field, expected: "a positive number of mm".into(), got: value })
    }
}

/// Which kind of tile a piece is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PieceKind {
    Solid,
    Hollow,
}

impl From<TileKind> for PieceKind {
    fn from(kind: TileKind) -> Self {
        match kind {
            TileKind::Solid => Self::Solid,
            TileKind::Hollow => Self::Hollow,
        }
    }
}
