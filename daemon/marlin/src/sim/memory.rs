//! The simulator on a thread behind in-memory pipes: a printer for the
//! daemon's `sim` ports, `dualtile run` and tests, with no device at all.
//! The host talks to it through the same protocol and driver as to a USB
//! printer; only the transport differs.
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::{Executed, SimConfig, SimConfigError, SimPrinter};
use crate::transport::{MemoryTransport, TransportWriter as _, memory_pair};

/// What the simulated firmware executed so far, in order, shared with
/// whoever wants to look while it runs.
#[derive(Debug, Clone, Default)]
pub struct SimLog(Arc<Mutex<Vec<Executed>>>);

impl SimLog {
    pub fn executed(&self) -> Vec<Executed> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// The executed commands without their line numbers.
    pub fn commands(&self) -> Vec<String> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).iter().map(|e| e.command.clone()).collect()
    }

    fn extend(&self, executed: Vec<Executed>) {
        if !executed.is_empty() {
            self.0.lock().unwrap_or_else(PoisonError::into_inner).extend(executed);
        }
    }
}

/// A simulator thread. It ends when the host's side of the link is dropped
/// (so dropping this handle leaves it running for the host), or at
/// [`MemorySimulator::stop`].
#[derive(Debug)]
pub struct MemorySimulator {
    stop: Arc<AtomicBool>,
    log: SimLog,
    thread: Option<JoinHandle<()>>,
}

/// Starts a simulated printer and returns the host's transport to it.
pub fn spawn(config: SimConfig) -> Result<(MemoryTransport, MemorySimulator), SimConfigError> {
    let mut sim = SimPrinter::new(config, Instant::now())?;
    let (transport, mut input, mut output) = memory_pair();
    let stop = Arc::new(AtomicBool::new(false));
    let log = SimLog::default();
    let (flag, shared) = (Arc::clone(&stop), log.clone());
    let thread = std::thread::Builder::new()
        .name("sim-printer".into())
        .spawn(move || {
            let mut buf = [0u8; 4096];
            while !flag.load(Ordering::Relaxed) && !sim.is_disconnected() {
                match input.read_timeout(&mut buf, sim.idle_for().min(Duration::from_millis(20))) {
                    Ok(0) => break,
                    Ok(n) => sim.receive(&buf[..n], Instant::now()),
                    Err(_) => sim.tick(Instant::now()),
                }
                let mut out = Vec::new();
                while let Some(line) = sim.poll_output() {
                    out.extend_from_slice(line.as_bytes());
                    out.push(b'\n');
                }
                shared.extend(sim.take_executed());
                if !out.is_empty() && output.write_all(&out).is_err() {
                    break;
                }
            }
            // Dropping `output` here ends the host's stream: the port is gone.
        })
        .expect("spawning the simulator thread");
    Ok((transport, MemorySimulator { stop, log, thread: Some(thread) }))
}

impl MemorySimulator {
    pub fn log(&self) -> SimLog {
        self.log.clone()
    }

    /// Stops the simulator (the host sees its stream end) and returns every executed command.
    pub fn stop(mut self) -> Vec<Executed> {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
        self.log.executed()
    }
}
