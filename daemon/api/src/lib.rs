//! dualtile's daemon: printers, the scheduler and the HTTP API.
//!
//! [`server::start`] opens the persistent queue, starts one task per printer
//! and the scheduler, and serves the JSON API (plus the OctoPrint upload
//! subset that slicers use) and the dashboard ([`web`]) until
//! [`server::Running::shutdown`].
pub mod auth;
pub mod config;
pub mod error;
pub mod events;
pub mod marlin;
pub mod octoprint;
pub mod pipeline;
pub mod printer;
pub mod routes;
pub mod scheduler;
pub mod server;
pub mod upload;
pub mod web;

pub use config::{Config, PrinterConfig};
pub use pipeline::{Fabrication, Pipeline};
pub use server::{Options, Running, ServeError, start};
