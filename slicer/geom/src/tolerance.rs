//! Every tolerance the geometry uses, with why it has the value it has.

/// Pitch of the integer grid booleans and offsets run on: 0.1 µm. Far below
/// anything a printer, cutter or display resolves (a 0.4 mm nozzle, a 51 µm
/// SLA pixel, a 0.1 mm kerf), far above f64 noise, and it keeps coordinates of
/// objects up to tens of metres inside i_overlay's 32-bit safe range.
pub const GRID_MM: f64 = 1.0e-4;

/// Points closer than this are the same point (ten grid steps).
pub const POINT_EPS_MM: f64 = 1.0e-3;

/// A vertex whose distance from the line through its neighbours is below this
/// is collinear and may be removed.
pub const COLLINEAR_EPS_MM: f64 = 1.0e-4;

/// Areas below this are zero (a 10 µm square).
pub const AREA_EPS_MM2: f64 = 1.0e-4;

/// Largest coordinate magnitude accepted, so every input fits the integer grid.
pub const MAX_COORDINATE_MM: f64 = 50_000.0;
