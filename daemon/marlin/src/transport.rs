//! Byte links to a printer, all behind [`Transport`]: serial ports (real
//! ones and ptys, through the `serialport` crate) and in-memory pipes.
//!
//! A transport splits into a blocking reader and writer; the driver runs
//! each on its own thread, so the tokio runtime never blocks on a port.
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serialport::{ClearBuffer, SerialPort as _, TTYPort};

/// How long a read waits before it reports [`io::ErrorKind::TimedOut`], so
/// reader threads notice shutdown and vanished ports promptly.
pub const READ_POLL: Duration = Duration::from_millis(50);

/// The reading half: `read` returns data, `Ok(0)` at end of stream (the
/// port is gone), or `TimedOut`/`WouldBlock` after [`READ_POLL`] with nothing.
pub trait TransportReader: Send {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize>;
    /// Checked between reads: an error means the link is gone even though
    /// reads do not say so (a USB adapter unplugged without a hangup).
    fn check_alive(&mut self) -> io::Result<()> {
        Ok(())
    }
}

pub trait TransportWriter: Send {
    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()>;
}

/// Something that carries bytes to and from a printer.
pub trait Transport: Send {
    /// Human-readable name for messages (`/dev/ttyUSB0 at 115200 baud`).
    fn describe(&self) -> String;
    fn split(self: Box<Self>) -> io::Result<(Box<dyn TransportReader>, Box<dyn TransportWriter>)>;
}

/// A serial port by path: `/dev/ttyACM0`, `/dev/serial/by-id/…`, a pty.
#[derive(Debug)]
pub struct SerialTransport {
    path: PathBuf,
    baud: u32,
    port: TTYPort,
}

impl SerialTransport {
    /// Opens the port raw, 8N1, at `baud`, and discards anything stale in its input.
    pub fn open(path: &Path, baud: u32) -> io::Result<Self> {
        let name =
            path.to_str().ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "port path is not UTF-8"))?;
        let port = serialport::new(name, baud).timeout(READ_POLL).open_native().map_err(|e| {
            let kind = match e.kind() {
                serialport::ErrorKind::NoDevice => io::ErrorKind::NotFound,
                serialport::ErrorKind::InvalidInput => io::ErrorKind::InvalidInput,
                serialport::ErrorKind::Io(kind) => kind,
                serialport::ErrorKind::Unknown => io::ErrorKind::Other,
            };
            io::Error::new(kind, format!("opening {name}: {e}"))
        })?;
        port.clear(ClearBuffer::Input).map_err(io::Error::from)?;
        Ok(Self { path: path.to_owned(), baud, port })
    }
}

impl Transport for SerialTransport {
    fn describe(&self) -> String {
        format!("{} at {} baud", self.path.display(), self.baud)
    }

    fn split(self: Box<Self>) -> io::Result<(Box<dyn TransportReader>, Box<dyn TransportWriter>)> {
        let writer = self.port.try_clone_native().map_err(io::Error::from)?;
        let reader = SerialReader { port: self.port, path: self.path, last_check: Instant::now() };
        Ok((Box::new(reader), Box::new(SerialWriter(writer))))
    }
}

struct SerialReader {
    port: TTYPort,
    path: PathBuf,
    last_check: Instant,
}

impl TransportReader for SerialReader {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.port.read(buf)
    }

    fn check_alive(&mut self) -> io::Result<()> {
        if self.last_check.elapsed() < Duration::from_secs(1) {
            return Ok(());
        }
        self.last_check = Instant::now();
        // An unplugged USB adapter takes its device node and by-id link with it.
        if std::fs::metadata(&self.path).is_err() {
            return Err(io::Error::new(io::ErrorKind::NotFound, format!("{} disappeared", self.path.display())));
        }
        Ok(())
    }
}

struct SerialWriter(TTYPort);

impl TransportWriter for SerialWriter {
    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        let deadline = Instant::now() + Duration::from_secs(5);
        let mut rest = bytes;
        while !rest.is_empty() {
            match self.0.write(rest) {
                Ok(0) => return Err(io::Error::new(io::ErrorKind::WriteZero, "the port accepts no more data")),
                Ok(n) => rest = &rest[n..],
                Err(e) if matches!(e.kind(), io::ErrorKind::TimedOut | io::ErrorKind::Interrupted) => {
                    if Instant::now() > deadline {
                        return Err(io::Error::new(io::ErrorKind::TimedOut, "the port took no data for 5 s"));
                    }
                }
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }
}

/// One direction of an in-memory link.
#[derive(Debug)]
pub struct PipeReader {
    rx: mpsc::Receiver<Vec<u8>>,
    pending: Vec<u8>,
}

#[derive(Debug, Clone)]
pub struct PipeWriter {
    tx: mpsc::Sender<Vec<u8>>,
}

/// A one-way in-memory byte pipe; dropping the writer ends the reader's stream.
pub fn pipe() -> (PipeWriter, PipeReader) {
    let (tx, rx) = mpsc::channel();
    (PipeWriter { tx }, PipeReader { rx, pending: Vec::new() })
}

impl PipeReader {
    /// Waits up to `timeout` for bytes; `Ok(0)` once the writer is gone.
    pub fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        if self.pending.is_empty() {
            match self.rx.recv_timeout(timeout) {
                Ok(bytes) => self.pending = bytes,
                Err(mpsc::RecvTimeoutError::Timeout) => return Err(io::ErrorKind::TimedOut.into()),
                Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(0),
            }
        }
        let n = buf.len().min(self.pending.len());
        buf[..n].copy_from_slice(&self.pending[..n]);
        self.pending.drain(..n);
        Ok(n)
    }
}

impl TransportReader for PipeReader {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.read_timeout(buf, READ_POLL)
    }
}

impl Read for PipeReader {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.read_timeout(buf, READ_POLL)
    }
}

impl TransportWriter for PipeWriter {
    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.tx.send(bytes.to_vec()).map_err(|_| io::Error::new(io::ErrorKind::BrokenPipe, "the other end is gone"))
    }
}

impl Write for PipeWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        TransportWriter::write_all(self, buf)?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// An in-memory transport: what the host writes goes to `to_printer`, what
/// it reads comes from `from_printer`.
#[derive(Debug)]
pub struct MemoryTransport {
    pub to_printer: PipeWriter,
    pub from_printer: PipeReader,
}

/// A host-side transport and the printer's ends of the two pipes.
pub fn memory_pair() -> (MemoryTransport, PipeReader, PipeWriter) {
    let (to_printer, printer_in) = pipe();
    let (printer_out, from_printer) = pipe();
    (MemoryTransport { to_printer, from_printer }, printer_in, printer_out)
}

impl Transport for MemoryTransport {
    fn describe(&self) -> String {
        "in-memory link".into()
    }

    fn split(self: Box<Self>) -> io::Result<(Box<dyn TransportReader>, Box<dyn TransportWriter>)> {
        Ok((Box::new(self.from_printer), Box::new(self.to_printer)))
    }
}
