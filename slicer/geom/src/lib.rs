//! 2D geometry for every dualtile stage, under one numerical policy.
//!
//! * Coordinates are `f64` millimetres ([`Point`] is `glam::DVec2`).
//! * Rings ([`Polygon`]) are stored open (the first point is not repeated).
//!   Outer boundaries are counter-clockwise, holes clockwise.
//! * Booleans and offsets run on i_overlay's integer grid at a fixed pitch of
//!   [`tolerance::GRID_MM`]; results are therefore exact on that grid and
//!   deterministic. All other tolerances live in [`tolerance`] too.
mod arc;
mod bbox;
mod clip;
mod fit;
mod hull;
pub mod periodic;
mod polygon;
pub mod raster;
mod region;
mod segment;
pub mod simplify;
pub mod svg;
pub mod tolerance;

pub use arc::{polyline_length, resample_polyline};
pub use bbox::BoundingBox;
pub use fit::similarity_fit;
pub use glam::{DAffine2, DVec2};
pub use periodic::{PeriodicPattern, count_within, lattice_translations, scale_for_count};
pub use polygon::{Polygon, PolygonError};
pub use region::{Join, PolygonWithHoles, Region};
pub use segment::{point_segment_distance, segment_distance, segments_cross};

/// A point in millimetres.
pub type Point = DVec2;
