//! Line framing: `N<n> <command>*<checksum>`, as Marlin checks it.
//!
//! The checksum is the XOR of every byte before the `*`, the `N` word
//! included. Marlin keeps at most `MAX_CMD_SIZE - 1` bytes of a line (95 with
//! the usual 96) and silently drops the rest, so a longer framed line fails
//! its checksum on every retry: such lines must be refused before sending.

/// XOR of all bytes, Marlin's line checksum.
pub fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |acc, b| acc ^ b)
}

/// `N<n> <command>*<checksum>` without the newline.
pub fn frame(line: u32, command: &str) -> String {
    let mut framed = format!("N{line} {command}");
    let sum = checksum(framed.as_bytes());
    framed.push('*');
    framed.push_str(&sum.to_string());
    framed
}

/// Bytes a framed line takes in the firmware's line buffer (without the newline).
pub fn framed_len(line: u32, command: &str) -> usize {
    let digits = |n: u32| n.checked_ilog10().unwrap_or(0) as usize + 1;
    let sum = checksum(format!("N{line} {command}").as_bytes());
    1 + digits(line) + 1 + command.len() + 1 + digits(u32::from(sum))
}

/// The longest `command` can get once framed under any line number up to
/// `max_line` (checksums take up to three digits).
pub fn worst_case_len(max_line: u32, command: &str) -> usize {
    1 + max_line.checked_ilog10().unwrap_or(0) as usize + 1 + 1 + command.len() + 1 + 3
}

/// A G-code line reduced to what the firmware needs: `;` comments, `(…)`
/// comments and surrounding whitespace removed. `None` for a line with
/// nothing left. A `*` or a newline inside a command would break framing, so
/// such text is refused by [`crate::job::PrintJob`] rather than sent.
pub fn strip(raw: &str) -> Option<&str> {
    // The G-code reader's rule, so what is sent is what was read and checked.
    dualtile_gcode::command_text(raw)
}

/// Why the firmware rejects a framed line; the text Marlin prints for each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineError {
    /// `N` was not one more than the last accepted line.
    LineNumber,
    /// The `*` checksum does not match.
    Checksum,
    /// A line number without a checksum.
    NoChecksum,
}

impl LineError {
    /// Marlin's message, printed as `Error:<message>, Last Line: <n>`.
    pub fn message(self) -> &'static str {
        match self {
            Self::LineNumber => "Line Number is not Last Line Number+1",
            Self::Checksum => "checksum mismatch",
            Self::NoChecksum => "No Checksum with line number",
        }
    }
}

/// A received line as the firmware sees it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Received<'a> {
    /// No `N` word: executed without checks.
    Plain(&'a str),
    /// A numbered line whose checksum matched.
    Numbered { line: i64, command: &'a str },
}

/// Checks a line the way Marlin's queue does: line number first (skipped for
/// M110, which sets it), then the checksum. `last` is the last accepted line.
pub fn check(raw: &str, last: i64) -> Result<Received<'_>, LineError> {
    let text = raw.trim_start_matches(' ').trim_end_matches(['\r', ' ']);
    let Some(rest) = text.strip_prefix('N') else {
        return Ok(Received::Plain(text));
    };
    let digits = rest.find(|c: char| !(c.is_ascii_digit() || c == '-')).unwrap_or(rest.len());
    let line: i64 = rest[..digits].parse().unwrap_or(0);
    let (body, sum) = match text.rfind('*') {
        Some(star) => (&text[..star], Some(&text[star + 1..])),
        None => (text, None),
    };
    let command = body[1 + digits..].trim();
    let is_m110 = command.split_whitespace().next() == Some("M110");
    if !is_m110 && last.checked_add(1) != Some(line) {
        return Err(LineError::LineNumber);
    }
    let Some(sum) = sum else {
        return Err(LineError::NoChecksum);
    };
    if sum.trim().parse::<u32>().ok() != Some(u32::from(checksum(body.as_bytes()))) {
        return Err(LineError::Checksum);
    }
    Ok(Received::Numbered { line, command })
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    #[test]
    fn frames_like_marlin_expects() {
        // N1 M110 N0: 'N'^'1'^' '^'M'^'1'^'1'^'0'^' '^'N'^'0'.
        let framed = frame(1, "M110 N0");
        let sum = b"N1 M110 N0".iter().fold(0u8, |a, b| a ^ b);
        assert_eq!(framed, format!("N1 M110 N0*{sum}"));
        assert_eq!(framed_len(1, "M110 N0"), framed.len());
        assert_eq!(framed_len(123_456, "G1 X1"), frame(123_456, "G1 X1").len());
    }

    #[test]
    fn strips_comments_and_blanks() {
        assert_eq!(strip("  G1 X10 ; move\r"), Some("G1 X10"));
        assert_eq!(strip("; only a comment"), None);
        assert_eq!(strip("   "), None);
        assert_eq!(strip("G28 (home) X"), Some("G28"));
        assert_eq!(strip("M117 hello"), Some("M117 hello"));
    }

    #[test]
    fn checks_in_marlins_order() {
        assert_eq!(check(&frame(5, "G1 X1"), 4), Ok(Received::Numbered { line: 5, command: "G1 X1" }));
        assert_eq!(check(&frame(6, "G1 X1"), 4), Err(LineError::LineNumber));
        assert_eq!(check("N5 G1 X1", 4), Err(LineError::NoChecksum));
        let mut bad = frame(5, "G1 X1").into_bytes();
        bad[4] = b'2';
        assert_eq!(check(std::str::from_utf8(&bad).unwrap(), 4), Err(LineError::Checksum));
        // M110 may carry any line number: it is what sets it.
        assert!(check(&frame(0, "M110 N0"), 77).is_ok());
        assert_eq!(check("G28", 4), Ok(Received::Plain("G28")));
    }

    proptest! {
        #[test]
        fn framed_lines_pass_and_any_single_byte_change_fails(
            line in 1u32..10_000_000,
            command in "[A-Z][0-9]{1,3}( [A-Z]-?[0-9]{1,4}(\\.[0-9]{1,3})?){0,5}",
            at in any::<prop::sample::Index>(),
            with in 0x21u8..0x7f,
        ) {
            let framed = frame(line, &command);
            prop_assert_eq!(check(&framed, i64::from(line) - 1), Ok(Received::Numbered { line: i64::from(line), command: command.as_str() }));
            let mut bytes = framed.clone().into_bytes();
            let i = at.index(bytes.len());
            prop_assume!(bytes[i] != with);
            bytes[i] = with;
            let corrupted = String::from_utf8(bytes).unwrap();
            // A single changed byte always changes the XOR, the line number or the framing.
            let original = Ok(Received::Numbered { line: i64::from(line), command: command.as_str() });
            prop_assert_ne!(check(&corrupted, i64::from(line) - 1), original);
        }

        #[test]
        fn check_and_strip_never_panic(raw in any::<String>(), last in any::<i64>()) {
            let _ = check(&raw, last);
            let _ = strip(&raw);
        }
    }
}
