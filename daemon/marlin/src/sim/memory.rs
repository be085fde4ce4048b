//! The simulator on a thread behind in-memory pipes: the fastest way to test
//! the driver against a printer without any device.
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::{Executed, SimConfig, SimConfigError, SimPrinter};
use crate::transport::{MemoryTransport, TransportWriter as _, memory_pair};

/// A simulator thread; [`MemorySimulator::stop`] returns what it executed.
#[derive(Debug)]
pub struct MemorySimulator {
    stop: Arc<AtomicBool>,
    thread: JoinHandle<Vec<Executed>>,
}

/// Starts a simulated printer and returns the host's transport to it.
pub fn spawn(config: SimConfig) -> Result<(MemoryTransport, MemorySimulator), SimConfigError> {
    let mut sim = SimPrinter::new(config, Instant::now())?;
    let (transport, mut input, mut output) = memory_pair();
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let thread = std::thread::spawn(move || {
        let mut executed = Vec::new();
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
            if !out.is_empty() && output.write_all(&out).is_err() {
                break;
            }
            executed.extend(sim.take_executed());
        }
        executed
    });
    Ok((transport, MemorySimulator { stop, thread }))
}

impl MemorySimulator {
    /// Stops the simulator (the host sees its stream end) and returns every executed command.
    pub fn stop(self) -> Vec<Executed> {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap_or_default()
    }
}
