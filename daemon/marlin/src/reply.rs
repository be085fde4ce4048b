//! What Marlin says, parsed. Every line parses to something: unknown text is
//! [`Reply::Other`], never an error, because firmware chatter varies by build.

/// One heater's reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heater {
    pub actual_c: f64,
    /// `None` when the report gives no target (`T:21.3` alone).
    pub target_c: Option<f64>,
}

/// A temperature report: `T:210.0 /210.0 B:60.0 /60.0 @:127 B@:0`, with
/// `T0:`/`T1:` for several hotends.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Temperatures {
    /// Hotends in tool order; a lone `T:` is tool 0.
    pub hotends: Vec<Heater>,
    pub bed: Option<Heater>,
    pub chamber: Option<Heater>,
}

/// ADVANCED_OK's extra fields: `ok N<line> P<planner free> B<buffer free>`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AdvancedOk {
    pub line: Option<i64>,
    pub planner_free: Option<u32>,
    pub buffer_free: Option<u32>,
}

/// Why a firmware `Error:` line was printed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FirmwareError {
    /// A rejected line (checksum, line number, no checksum); a `Resend` follows.
    LineRejected { message: String, last_line: Option<i64> },
    /// The firmware stopped (kill, halted, thermal runaway, MINTEMP…): fatal.
    Halted(String),
    /// Anything else, reported and otherwise ignored.
    Other(String),
}

/// A host action command, `//action:<name> <args>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HostAction {
    Pause,
    Resume,
    Cancel,
    /// Any other action (`notification …`, `prompt_begin …`, `paused`, …).
    Other(String),
}

#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    /// `ok`, possibly with ADVANCED_OK fields and/or a temperature report.
    Ok {
        advanced: Option<AdvancedOk>,
        temperatures: Option<Temperatures>,
    },
    /// `Resend: N` or `rs N`.
    Resend(i64),
    Error(FirmwareError),
    /// `echo:busy: processing` and friends: the firmware is working on a long command.
    Busy(String),
    /// `wait`: the firmware's command queue is empty and it waits for input.
    Wait,
    /// `start`: the firmware (re)booted.
    Start,
    /// `echo:Unknown command: "X"`.
    UnknownCommand(String),
    Action(HostAction),
    /// An unsolicited temperature report (auto-report, or while heating).
    Temperatures(Temperatures),
    /// Any other `echo:` line or chatter.
    Other(String),
}

impl Reply {
    pub fn parse(raw: &str) -> Self {
        let line = raw.trim_matches(|c: char| c.is_whitespace() || c == '\0');
        if line == "ok" || line.starts_with("ok ") {
            return parse_ok(line[2..].trim());
        }
        if let Some(n) = resend_number(line) {
            return Self::Resend(n);
        }
        if let Some(rest) = strip_prefix_ci(line, "error:").or_else(|| line.strip_prefix("!!")) {
            return Self::Error(classify_error(rest.trim()));
        }
        if line == "start" {
            return Self::Start;
        }
        if line == "wait" {
            return Self::Wait;
        }
        if let Some(rest) = line.strip_prefix("//action:") {
            return Self::Action(parse_action(rest.trim()));
        }
        let echo = line.strip_prefix("echo:").map(str::trim);
        if let Some(rest) = echo.unwrap_or(line).strip_prefix("busy:") {
            return Self::Busy(rest.trim().to_owned());
        }
        if let Some(rest) = echo.and_then(|e| e.strip_prefix("Unknown command:")) {
            return Self::UnknownCommand(rest.trim().trim_matches('"').to_owned());
        }
        if let Some(t) = parse_temperatures(line) {
            return Self::Temperatures(t);
        }
        Self::Other(line.to_owned())
    }
}

fn strip_prefix_ci<'a>(line: &'a str, prefix: &str) -> Option<&'a str> {
    let head = line.get(..prefix.len())?;
    head.eq_ignore_ascii_case(prefix).then(|| &line[prefix.len()..])
}

fn resend_number(line: &str) -> Option<i64> {
    let rest = strip_prefix_ci(line, "resend:").or_else(|| line.strip_prefix("rs "))?;
    // Some firmware writes `rs N5` or `Resend:5`.
    let rest = rest.trim().trim_start_matches('N');
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    digits.parse().ok()
}

fn parse_ok(rest: &str) -> Reply {
    let mut advanced = AdvancedOk::default();
    let mut seen_advanced = false;
    for word in rest.split_whitespace() {
        let (key, value) = word.split_at(word.chars().next().map_or(0, char::len_utf8));
        match key {
            "N" => {
                if let Ok(v) = value.parse() {
                    advanced.line = Some(v);
                    seen_advanced = true;
                }
            }
            "P" => {
                if let Ok(v) = value.parse() {
                    advanced.planner_free = Some(v);
                    seen_advanced = true;
                }
            }
            "B" if !value.starts_with(':') && !value.starts_with('@') => {
                if let Ok(v) = value.parse() {
                    advanced.buffer_free = Some(v);
                    seen_advanced = true;
                }
            }
            _ => {}
        }
    }
    Reply::Ok { advanced: seen_advanced.then_some(advanced), temperatures: parse_temperatures(rest) }
}

/// Words in an `Error:` line that mean the firmware stopped.
const FATAL: [&str; 8] = ["halted", "kill", "stopped", "runaway", "mintemp", "maxtemp", "heating failed", "emergency"];

fn classify_error(text: &str) -> FirmwareError {
    let lower = text.to_ascii_lowercase();
    if lower.contains("checksum") || lower.contains("line number") {
        let last_line = lower
            .rsplit_once("last line:")
            .and_then(|(_, n)| n.trim().split(|c: char| !c.is_ascii_digit() && c != '-').next()?.parse().ok());
        return FirmwareError::LineRejected { message: text.to_owned(), last_line };
    }
    if FATAL.iter().any(|f| lower.contains(f)) {
        FirmwareError::Halted(text.to_owned())
    } else {
        FirmwareError::Other(text.to_owned())
    }
}

fn parse_action(rest: &str) -> HostAction {
    match rest.split_whitespace().next().unwrap_or("") {
        "pause" => HostAction::Pause,
        "resume" => HostAction::Resume,
        "cancel" => HostAction::Cancel,
        _ => HostAction::Other(rest.to_owned()),
    }
}

/// Parses `T:…/… B:…/… C:…/…` words anywhere in a line; `None` without any.
pub fn parse_temperatures(text: &str) -> Option<Temperatures> {
    let mut temps = Temperatures::default();
    let mut numbered: Vec<(usize, Heater)> = Vec::new();
    let mut lone_t = None;
    let words: Vec<&str> = text.split_whitespace().collect();
    let mut i = 0;
    while i < words.len() {
        let word = words[i];
        i += 1;
        let Some((key, value)) = word.split_once(':') else { continue };
        let Ok(actual_c) = value.parse::<f64>() else { continue };
        if !actual_c.is_finite() {
            continue;
        }
        // The target is the next word when it reads `/210.0`.
        let target_c = words.get(i).and_then(|w| w.strip_prefix('/')).and_then(|t| t.parse::<f64>().ok());
        if target_c.is_some() {
            i += 1;
        }
        let heater = Heater { actual_c, target_c: target_c.filter(|t| t.is_finite()) };
        match key {
            "T" => lone_t = Some(heater),
            "B" => temps.bed = Some(heater),
            "C" => temps.chamber = Some(heater),
            _ => {
                if let Some(Ok(n)) = key.strip_prefix('T').map(str::parse::<usize>) {
                    if n < 16 {
                        numbered.push((n, heater));
                    }
                }
            }
        }
    }
    numbered.sort_by_key(|(n, _)| *n);
    if numbered.is_empty() {
        temps.hotends.extend(lone_t);
    } else {
        temps.hotends = numbered.into_iter().map(|(_, h)| h).collect();
    }
    (!temps.hotends.is_empty() || temps.bed.is_some() || temps.chamber.is_some()).then_some(temps)
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    fn heater(actual_c: f64, target_c: f64) -> Heater {
        Heater { actual_c, target_c: Some(target_c) }
    }

    #[test]
    fn ok_plain_advanced_and_with_temperatures() {
        assert_eq!(Reply::parse("ok\r"), Reply::Ok { advanced: None, temperatures: None });
        assert_eq!(
            Reply::parse("ok N12 P15 B3"),
            Reply::Ok {
                advanced: Some(AdvancedOk { line: Some(12), planner_free: Some(15), buffer_free: Some(3) }),
                temperatures: None
            }
        );
        let Reply::Ok { advanced: None, temperatures: Some(t) } =
            Reply::parse("ok T:210.3 /210.0 B:60.1 /60.0 @:127 B@:0")
        else {
            panic!("expected an ok with temperatures")
        };
        assert_eq!(t.hotends, vec![heater(210.3, 210.0)]);
        assert_eq!(t.bed, Some(heater(60.1, 60.0)));
    }

    #[test]
    fn resend_in_both_spellings() {
        assert_eq!(Reply::parse("Resend: 42"), Reply::Resend(42));
        assert_eq!(Reply::parse("Resend:42"), Reply::Resend(42));
        assert_eq!(Reply::parse("rs 42"), Reply::Resend(42));
        assert_eq!(Reply::parse("rs N42"), Reply::Resend(42));
    }

    #[test]
    fn errors_are_classified() {
        assert_eq!(
            Reply::parse("Error:checksum mismatch, Last Line: 41"),
            Reply::Error(FirmwareError::LineRejected {
                message: "checksum mismatch, Last Line: 41".into(),
                last_line: Some(41)
            })
        );
        assert!(matches!(
            Reply::parse("Error:Line Number is not Last Line Number+1, Last Line: 7"),
            Reply::Error(FirmwareError::LineRejected { last_line: Some(7), .. })
        ));
        assert!(matches!(
            Reply::parse("Error:No Checksum with line number, Last Line: 7"),
            Reply::Error(FirmwareError::LineRejected { .. })
        ));
        assert!(matches!(Reply::parse("Error:Printer halted. kill() called!"), Reply::Error(FirmwareError::Halted(_))));
        assert!(matches!(
            Reply::parse("Error:Thermal Runaway, system stopped! Heater_ID: 0"),
            Reply::Error(FirmwareError::Halted(_))
        ));
        assert!(matches!(Reply::parse("Error:Something odd"), Reply::Error(FirmwareError::Other(_))));
    }

    #[test]
    fn chatter() {
        assert_eq!(Reply::parse("echo:busy: processing"), Reply::Busy("processing".into()));
        assert_eq!(Reply::parse("busy: paused for user"), Reply::Busy("paused for user".into()));
        assert_eq!(Reply::parse("wait"), Reply::Wait);
        assert_eq!(Reply::parse("start"), Reply::Start);
        assert_eq!(Reply::parse("echo:Unknown command: \"G999\""), Reply::UnknownCommand("G999".into()));
        assert_eq!(Reply::parse("//action:pause"), Reply::Action(HostAction::Pause));
        assert_eq!(Reply::parse("//action:resume"), Reply::Action(HostAction::Resume));
        assert_eq!(Reply::parse("//action:cancel"), Reply::Action(HostAction::Cancel));
        assert_eq!(
            Reply::parse("//action:notification Heating"),
            Reply::Action(HostAction::Other("notification Heating".into()))
        );
        assert_eq!(Reply::parse("echo:SD card ok"), Reply::Other("echo:SD card ok".into()));
    }

    #[test]
    fn temperature_reports() {
        let Reply::Temperatures(t) = Reply::parse(" T:150.3 /210.0 B:60.0 /60.0 @:127 B@:0 W:?") else {
            panic!("expected a report")
        };
        assert_eq!(t.hotends, vec![heater(150.3, 210.0)]);
        let Reply::Temperatures(t) = Reply::parse("T:200.0 /200.0 T0:200.0 /200.0 T1:25.0 /0.0 B:60.0 /60.0") else {
            panic!("expected a report")
        };
        assert_eq!(t.hotends, vec![heater(200.0, 200.0), heater(25.0, 0.0)]);
        let Reply::Temperatures(t) = Reply::parse("T:21.5 C:30.0 /40.0") else { panic!("expected a report") };
        assert_eq!(t.hotends, vec![Heater { actual_c: 21.5, target_c: None }]);
        assert_eq!(t.chamber, Some(heater(30.0, 40.0)));
    }

    proptest! {
        #[test]
        fn parse_never_panics(raw in any::<String>()) {
            let _ = Reply::parse(&raw);
        }

        #[test]
        fn parse_never_panics_on_protocol_like_text(raw in "(ok|Resend:|rs|Error:|echo:|//action:|T:|B:)?[ -~]{0,40}") {
            let _ = Reply::parse(&raw);
        }
    }
}
