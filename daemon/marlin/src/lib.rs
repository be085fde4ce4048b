//! Talking to Marlin printers over serial.
//!
//! - [`frame`], [`reply`], [`job`]: line framing, the firmware's replies, a
//!   G-code file as commands. Pure functions.
//! - [`host`]: the host protocol as a sans-I/O state machine (fed lines and
//!   the clock, answers with what to send), including flow control, resends,
//!   timeouts and print control.
//! - [`sim`]: a simulated Marlin 2 printer, itself a state machine, plus a pty
//!   adapter so real serial code can be tested against it.
//! - [`transport`] and [`driver`]: the only parts that do I/O. One tokio task
//!   owns a port and runs a [`host::Host`] over any [`transport::Transport`].
pub mod driver;
pub mod frame;
pub mod host;
pub mod job;
pub mod reply;
pub mod sim;
pub mod transport;

pub use host::{Event, Failure, FlowControl, Host, HostConfig, JobState, Progress, ResendOk};
pub use job::{JobError, PrintJob};
pub use reply::{Reply, Temperatures};
