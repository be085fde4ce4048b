//! How the host talks: flow control, timeouts, and the G-code it sends around
//! pauses and cancels.
use std::time::Duration;

/// How many lines may be unacknowledged at once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlowControl {
    /// One line, then wait for its `ok`: what every host does by default,
    /// and all a slow link needs.
    PingPong,
    /// Up to `window` lines in flight. It must not exceed the firmware's
    /// command buffer (Marlin's BUFSIZE, the profile's
    /// `firmware.command_buffer_lines`); with ADVANCED_OK the firmware's own
    /// free-slot count tightens it further.
    SendAhead { window: usize },
}

/// Whether the firmware follows `Resend: N` with an `ok`. Marlin 1.x and 2.1
/// do; some 2.0.x builds do not, and a host that waits for it stalls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResendOk {
    /// Learn it from the first resend: the very next line is either that
    /// `ok` or something else (firmware prints the `ok` right after the
    /// `Resend`, so nothing can come between them).
    Detect,
    Expected,
    Never,
}

#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct HostConfig {
    /// Default: ping-pong.
    pub flow: FlowControl,
    /// Silence after which the host pokes the printer with `M105`. Default
    /// 10 s: five missed busy keepalives (Marlin's default interval is 2 s).
    pub response_timeout: Duration,
    /// The same while the oldest unanswered line is a blocking command (G28,
    /// G29, M109, M190, M400, G4, …), which firmware without the busy
    /// protocol may run silently for minutes. Default 10 min.
    pub blocking_timeout: Duration,
    /// After the firmware says `start` while connecting, how long to wait
    /// for the M110's `ok` before sending it again. Default 2 s.
    pub boot_wait: Duration,
    /// Pokes without any answer before the print fails with
    /// "printer not responding". Default 3.
    pub max_pokes: u32,
    /// Default: [`ResendOk::Detect`].
    pub resend_ok: ResendOk,
    /// How long to wait, while detecting, for the `ok` after the first
    /// resend. Default 500 ms.
    pub resend_ok_window: Duration,
    /// After a resend request with several lines in flight, how long the
    /// link must be quiet before resending, if not every line in flight was
    /// answered (Marlin flushes its receive buffer on an error, so some never
    /// are). Default 100 ms.
    pub resend_settle: Duration,
    /// Line numbers run 1..=this, then `M110 N0` starts them again. Default
    /// (and ceiling) [`crate::job::MAX_LINE_NUMBER`].
    pub line_number_wrap: u32,
    /// Marlin's MAX_CMD_SIZE: framed lines must be shorter. Default 96.
    pub max_line_bytes: usize,
    /// Sent lines kept for resends beyond the last acknowledged one. Default 1024.
    pub history: usize,
    /// `M155 S<n>` after connecting, so the firmware reports temperatures by
    /// itself; `None` sends nothing. Default `Some(2)`.
    pub temperature_report_s: Option<u32>,
    /// Commands sent after the print stops feeding for a pause (park the head).
    pub pause_gcode: Vec<String>,
    /// Commands sent before the print resumes feeding.
    pub resume_gcode: Vec<String>,
    /// Commands sent when a print is cancelled: they must leave the machine
    /// safe (heaters and motors off). Default: `M104 S0`, `M140 S0`, `M107`, `M84`.
    pub cancel_gcode: Vec<String>,
}

impl Default for HostConfig {
    fn default() -> Self {
        Self {
            flow: FlowControl::PingPong,
            response_timeout: Duration::from_secs(10),
            blocking_timeout: Duration::from_secs(600),
            boot_wait: Duration::from_secs(2),
            max_pokes: 3,
            resend_ok: ResendOk::Detect,
            resend_ok_window: Duration::from_millis(500),
            resend_settle: Duration::from_millis(100),
            line_number_wrap: crate::job::MAX_LINE_NUMBER,
            max_line_bytes: 96,
            history: 1024,
            temperature_report_s: Some(2),
            pause_gcode: Vec::new(),
            resume_gcode: Vec::new(),
            cancel_gcode: ["M104 S0", "M140 S0", "M107", "M84"].map(str::to_owned).to_vec(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    #[error("send-ahead window must be at least 1 line, got {0}")]
    Window(usize),
    #[error("line_number_wrap must be between 10 and {max}, got {got}")]
    Wrap { got: u32, max: u32 },
    #[error("{0} must be longer than zero")]
    ZeroDuration(&'static str),
    #[error("max_line_bytes must be between 32 and 1024, got {0}")]
    MaxLineBytes(usize),
    #[error("history must keep at least 16 lines, got {0}")]
    History(usize),
    #[error("{field}: `{line}` contains `*`, which would break the line framing")]
    Unframeable { field: &'static str, line: String },
}

impl HostConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let FlowControl::SendAhead { window: 0 } = self.flow {
            return Err(ConfigError::Window(0));
        }
        let max = crate::job::MAX_LINE_NUMBER;
        if !(10..=max).contains(&self.line_number_wrap) {
            return Err(ConfigError::Wrap { got: self.line_number_wrap, max });
        }
        for (name, d) in [
            ("response_timeout", self.response_timeout),
            ("blocking_timeout", self.blocking_timeout),
            ("resend_ok_window", self.resend_ok_window),
            ("boot_wait", self.boot_wait),
            ("resend_settle", self.resend_settle),
        ] {
            if d.is_zero() {
                return Err(ConfigError::ZeroDuration(name));
            }
        }
        if !(32..=1024).contains(&self.max_line_bytes) {
            return Err(ConfigError::MaxLineBytes(self.max_line_bytes));
        }
        if self.history < 16 {
            return Err(ConfigError::History(self.history));
        }
        for (field, lines) in [
            ("pause_gcode", &self.pause_gcode),
            ("resume_gcode", &self.resume_gcode),
            ("cancel_gcode", &self.cancel_gcode),
        ] {
            if let Some(line) = lines.iter().find(|l| l.contains('*')) {
                return Err(ConfigError::Unframeable { field, line: line.clone() });
            }
        }
        Ok(())
    }

    /// Largest number of lines in flight.
    pub(crate) fn window(&self) -> usize {
        match self.flow {
            FlowControl::PingPong => 1,
            FlowControl::SendAhead { window } => window.max(1),
        }
    }
}

/// A G-code template as commands: comments and blank lines dropped.
pub fn gcode_lines(template: &str) -> Vec<String> {
    template.lines().filter_map(crate::frame::strip).map(str::to_owned).collect()
}
