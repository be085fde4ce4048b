//! From a tiling to something a machine can make (Liu et al. 2020 §4.3).
//!
//! A dihedral tiling's hollow tiles touch each other at the tiling vertices, and
//! a print or a cut cannot hold a point contact. [`fabricate`] grows the solid
//! locally there into connectors at least a given width wide, so the hollow
//! tiles become separate islands in one connected solid: the [`Pattern`].
//! [`panel`] clips a pattern to an outline with a solid border and extrudes it
//! into a closed triangle mesh, the [`Panel`].
mod connectors;
mod extrude;
mod gap;
mod midsurface;
mod panel;
mod preview;
mod width;

pub use connectors::{Connector, LOCAL_REACH_WIDTHS, Pattern, PatternError, PatternOptions, fabricate};
pub use extrude::{ExtrudeError, extrude};
pub use panel::{
    BorderIslands, DEFAULT_SOLID_TILES, MAX_TILES, Outline, Panel, PanelError, PanelOptions, PanelSummary, panel,
    scale_for_tiles,
};
pub use width::connector_width_for;

/// Every tolerance this crate states, in one place.
pub mod tolerance {
    /// How far below the requested width a measured gap may fall: the round
    /// joins of the offsets are polygons whose chords sit at most 5 µm inside
    /// the true arcs (geom's default join), plus grid snapping on both sides.
    pub const GAP_TOLERANCE_MM: f64 = 0.02;
}
