//! The simulator behind a pseudo-terminal, so real serial code talks to it.
//!
//! A thread owns the pty's master side and runs the [`SimPrinter`]; the slave
//! side is a serial device like any other (`/dev/pts/N`), optionally reached
//! through a symlink (like socat's `link=`). The simulator keeps its own
//! handle on the slave so hosts may close and reopen it.
use std::fs::File;
use std::io::{self, BufWriter, Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serialport::{SerialPort as _, TTYPort};

use super::{Executed, SimConfig, SimPrinter};

/// Where executed commands go besides memory.
#[derive(Debug, Clone, Default)]
#[non_exhaustive]
pub struct PtyOptions {
    /// Symlink to create at this path, pointing to the slave device.
    pub link: Option<PathBuf>,
    /// Append `<line>\t<command>` per executed command to this file.
    pub log_file: Option<PathBuf>,
    /// Also keep executed commands in memory (for tests). Default off.
    pub keep_log: bool,
}

/// Why the simulator thread stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    Stopped,
    /// Fault injection: `disconnect_at_line` arrived.
    Disconnected,
}

/// A running pty simulator. Dropping it stops the thread and removes the link.
#[derive(Debug)]
pub struct PtySimulator {
    device: PathBuf,
    link: Option<PathBuf>,
    stop: Arc<AtomicBool>,
    log: Arc<Mutex<Vec<Executed>>>,
    thread: Option<JoinHandle<io::Result<Ended>>>,
}

impl PtySimulator {
    pub fn spawn(config: SimConfig, options: PtyOptions) -> io::Result<Self> {
        let sim =
            SimPrinter::new(config, Instant::now()).map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
        let (mut master, slave) = TTYPort::pair().map_err(io::Error::from)?;
        let device =
            PathBuf::from(slave.name().ok_or_else(|| io::Error::other("the pseudo-terminal has no device name"))?);
        master.set_timeout(Duration::from_millis(5)).map_err(io::Error::from)?;
        if let Some(link) = &options.link {
            make_link(&device, link)?;
        }
        let log_file =
            match &options.log_file {
                Some(path) => Some(BufWriter::new(File::create(path).map_err(|e| {
                    io::Error::new(e.kind(), format!("creating the command log {}: {e}", path.display()))
                })?)),
                None => None,
            };
        let stop = Arc::new(AtomicBool::new(false));
        let log = Arc::new(Mutex::new(Vec::new()));
        let thread = {
            let stop = Arc::clone(&stop);
            let log = Arc::clone(&log);
            let keep = options.keep_log;
            std::thread::Builder::new().name("sim-printer".into()).spawn(move || {
                let ended = serve(sim, &mut master, log_file, &stop, keep.then_some(&*log));
                // Close both sides so the host sees the port vanish.
                drop(slave);
                drop(master);
                ended
            })?
        };
        Ok(Self { device, link: options.link, stop, log, thread: Some(thread) })
    }

    /// The serial device to open: the link if one was made, else the slave device.
    pub fn path(&self) -> &Path {
        self.link.as_deref().unwrap_or(&self.device)
    }

    /// Executed commands so far (with [`PtyOptions::keep_log`]).
    pub fn executed(&self) -> Vec<Executed> {
        self.log.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Waits until the simulator ends by itself (a `disconnect_at_line`, or
    /// `stop_flag` raised elsewhere).
    pub fn wait(mut self) -> io::Result<Ended> {
        self.join()
    }

    /// A flag that stops the simulator when set (for signal handlers).
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    pub fn stop(mut self) -> io::Result<Ended> {
        self.stop.store(true, Ordering::Relaxed);
        self.join()
    }

    fn join(&mut self) -> io::Result<Ended> {
        let result = match self.thread.take() {
            Some(thread) => thread.join().unwrap_or_else(|_| Err(io::Error::other("the simulator thread panicked"))),
            None => Ok(Ended::Stopped),
        };
        if let Some(link) = &self.link {
            let _ = std::fs::remove_file(link);
        }
        result
    }
}

impl Drop for PtySimulator {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        let _ = self.join();
    }
}

fn make_link(device: &Path, link: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(link) {
        // A stale link from an earlier run is replaced; anything else is not ours to remove.
        Ok(meta) if meta.file_type().is_symlink() => std::fs::remove_file(link)?,
        Ok(_) => {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!("{} exists and is not a symlink; refusing to replace it", link.display()),
            ));
        }
        Err(_) => {}
    }
    std::os::unix::fs::symlink(device, link)
        .map_err(|e| io::Error::new(e.kind(), format!("creating the link {}: {e}", link.display())))
}

fn serve(
    mut sim: SimPrinter,
    master: &mut TTYPort,
    mut log_file: Option<BufWriter<File>>,
    stop: &AtomicBool,
    keep: Option<&Mutex<Vec<Executed>>>,
) -> io::Result<Ended> {
    let mut buf = [0u8; 4096];
    let mut unwritten: Vec<u8> = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        let timeout = sim.idle_for().min(Duration::from_millis(20));
        master.set_timeout(timeout).map_err(io::Error::from)?;
        match master.read(&mut buf) {
            Ok(n) => sim.receive(&buf[..n], Instant::now()),
            Err(e) if e.kind() == io::ErrorKind::TimedOut || e.kind() == io::ErrorKind::WouldBlock => {
                sim.tick(Instant::now());
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
        while let Some(line) = sim.poll_output() {
            unwritten.extend_from_slice(line.as_bytes());
            unwritten.push(b'\n');
        }
        write_some(master, &mut unwritten)?;
        let executed = sim.take_executed();
        if !executed.is_empty() {
            if let Some(file) = log_file.as_mut() {
                for e in &executed {
                    writeln!(file, "{}", e.log_line())?;
                }
                file.flush()?;
            }
            if let Some(keep) = keep {
                keep.lock().unwrap_or_else(PoisonError::into_inner).extend(executed);
            }
        }
        if sim.is_disconnected() {
            return Ok(Ended::Disconnected);
        }
    }
    Ok(Ended::Stopped)
}

/// Writes what the pty takes now. Nobody may be reading the slave (the host
/// closed it), so this never waits long, and drops output beyond 64 KiB
/// rather than block the simulation.
fn write_some(master: &mut TTYPort, unwritten: &mut Vec<u8>) -> io::Result<()> {
    while !unwritten.is_empty() {
        match master.write(unwritten) {
            Ok(n) => {
                unwritten.drain(..n);
            }
            Err(e) if e.kind() == io::ErrorKind::TimedOut || e.kind() == io::ErrorKind::WouldBlock => break,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    if unwritten.len() > 64 * 1024 {
        unwritten.clear();
    }
    Ok(())
}
