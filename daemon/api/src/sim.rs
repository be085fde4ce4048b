//! An in-memory stand-in for a Marlin printer behind [`PrinterLink`]: it
//! acknowledges each command after a fixed delay, follows heater commands
//! and keeps a log of everything it received, so tests can check what a
//! printer would have been sent (the cancel G-code, for one).
//!
//! It is not the protocol-level simulator (that one speaks Marlin over a pty
//! in `dualtile-marlin`); it is the fake behind the link seam.
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::printer::{LinkError, PrinterLink, Temperatures};

/// What the fake printer received, shared with whoever wants to inspect it.
#[derive(Debug, Clone, Default)]
pub struct SimLog(Arc<Mutex<Vec<String>>>);

impl SimLog {
    pub fn lines(&self) -> Vec<String> {
        self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
    }

    fn push(&self, line: &str) {
        self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(line.to_owned());
    }
}

#[derive(Debug)]
pub struct SimLink {
    delay: Duration,
    temperatures: Temperatures,
    log: SimLog,
}

/// Room temperature the heaters cool to.
const AMBIENT_C: f64 = 21.0;

impl SimLink {
    /// A printer that takes `delay` per command.
    pub fn new(delay: Duration) -> Self {
        let temperatures =
            Temperatures { nozzle_c: AMBIENT_C, nozzle_target_c: 0.0, bed_c: AMBIENT_C, bed_target_c: 0.0 };
        Self { delay, temperatures, log: SimLog::default() }
    }

    pub fn log(&self) -> SimLog {
        self.log.clone()
    }

    fn follow_heaters(&mut self, line: &str) {
        let mut words = line.split_whitespace();
        let Some(code) = words.next() else { return };
        let target = words.find_map(|w| w.strip_prefix(['S', 's'])).and_then(|v| v.parse::<f64>().ok());
        let Some(target) = target else { return };
        // The simulator's heaters reach their target at once.
        let reached = if target > 0.0 { target } else { AMBIENT_C };
        match code.to_ascii_uppercase().as_str() {
            "M104" | "M109" => (self.temperatures.nozzle_target_c, self.temperatures.nozzle_c) = (target, reached),
            "M140" | "M190" => (self.temperatures.bed_target_c, self.temperatures.bed_c) = (target, reached),
            _ => {}
        }
    }
}

impl PrinterLink for SimLink {
    async fn send(&mut self, line: &str) -> Result<(), LinkError> {
        if !self.delay.is_zero() {
            tokio::time::sleep(self.delay).await;
        }
        // Dwell as Marlin does (`G4 P<ms>` or `G4 S<s>`): a print can be made to last, to stop it midway.
        if let Some(dwell) = dwell(line) {
            tokio::time::sleep(dwell).await;
        }
        self.follow_heaters(line);
        self.log.push(line);
        Ok(())
    }

    fn temperatures(&self) -> Temperatures {
        self.temperatures
    }
}

/// How long a `G4` line dwells; capped at a minute so a typo cannot hang a test.
fn dwell(line: &str) -> Option<Duration> {
    let mut words = line.split_whitespace();
    if !words.next()?.eq_ignore_ascii_case("G4") {
        return None;
    }
    let seconds = words.find_map(|w| {
        let (letter, value) = w.split_at_checked(1)?;
        let value = value.parse::<f64>().ok().filter(|v| v.is_finite() && *v >= 0.0)?;
        match letter {
            "P" | "p" => Some(value / 1000.0),
            "S" | "s" => Some(value),
            _ => None,
        }
    })?;
    Some(Duration::from_secs_f64(seconds.min(60.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g4_dwells_for_its_p_milliseconds_or_s_seconds() {
        assert_eq!(dwell("G4 P250"), Some(Duration::from_millis(250)));
        assert_eq!(dwell("g4 S2"), Some(Duration::from_secs(2)));
        assert_eq!(dwell("G4 S1e9"), Some(Duration::from_secs(60)));
        assert_eq!(dwell("G4"), None);
        assert_eq!(dwell("G40 P5"), None);
        assert_eq!(dwell("G1 X4 P5"), None);
    }
}
