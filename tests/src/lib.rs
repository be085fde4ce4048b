//! Shared helpers for the end-to-end tests.
pub mod gcode_check;
