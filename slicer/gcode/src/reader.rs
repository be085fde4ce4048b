//! G-code text to typed lines. Lenient where Marlin is (case, spacing,
//! comments in `;` or `( )`), strict where a mistake would move the machine
//! wrongly (a number that does not parse, a checksum that does not match).
//! Never panics on any input.

/// A parameter word: its letter (upper case) and its number, if it has one (`G28 X`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    pub letter: char,
    pub value: Option<f64>,
}

/// One command: `G1`, `M104`, `T0`, `G29.1`…
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    pub letter: char,
    pub code: u32,
    pub subcode: Option<u32>,
    pub params: Vec<Param>,
    /// The raw argument text of commands that take a string (M117, M118, M23…).
    pub text: Option<String>,
}

impl Command {
    pub fn is(&self, letter: char, code: u32) -> bool {
        self.letter == letter && self.code == code && self.subcode.is_none()
    }

    /// The number of parameter `letter`, if present with a number.
    pub fn get(&self, letter: char) -> Option<f64> {
        self.params.iter().find(|p| p.letter == letter).and_then(|p| p.value)
    }

    pub fn has(&self, letter: char) -> bool {
        self.params.iter().any(|p| p.letter == letter)
    }
}

/// One line of G-code.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Line {
    /// `N…` line number, as host protocols send it.
    pub number: Option<u64>,
    pub command: Option<Command>,
    /// The comment text after `;` (or inside `( )`), trimmed.
    pub comment: Option<String>,
}

/// Why a line could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    #[error("`{0}` is not a number")]
    BadNumber(String),
    #[error("`{0}` is not a command word (expected G, M or T and a number)")]
    BadCommand(String),
    #[error("checksum {found} does not match the line's {expected}")]
    Checksum { expected: u8, found: String },
    #[error("unexpected character `{0}`")]
    Unexpected(char),
}

/// Commands whose argument is free text, not parameter words.
const TEXT_COMMANDS: &[u32] = &[23, 28, 30, 32, 33, 117, 118, 928];

/// Parses one line (without its newline).
pub fn parse_line(raw: &str) -> Result<Line, ParseError> {
    let mut line = Line::default();
    let (code_part, comment) = split_comment(raw);
    line.comment = comment.map(|c| c.trim().to_owned());
    let mut code_part = code_part.trim();
    if let Some(star) = code_part.rfind('*') {
        let (body, sum) = code_part.split_at(star);
        let expected = body.bytes().fold(0u8, |a, b| a ^ b);
        let found = sum[1..].trim();
        if found.parse::<u8>().ok() != Some(expected) {
            return Err(ParseError::Checksum { expected, found: found.to_owned() });
        }
        code_part = body.trim();
    }
    let mut words = Words { rest: code_part };
    let mut first = words.next_word()?;
    if let Some((letter, value)) = first {
        if letter == 'N' {
            let n = value.ok_or_else(|| ParseError::BadNumber("N".into()))?;
            line.number = Some(n.parse().map_err(|_| ParseError::BadNumber(n.to_owned()))?);
            first = words.next_word()?;
        }
    }
    let Some((letter, value)) = first else { return Ok(line) };
    if !matches!(letter, 'G' | 'M' | 'T') {
        return Err(ParseError::BadCommand(format!("{letter}{}", value.unwrap_or(""))));
    }
    let number = value.ok_or_else(|| ParseError::BadCommand(letter.to_string()))?;
    let (code, subcode) = match number.split_once('.') {
        Some((c, s)) => (c, Some(s)),
        None => (number, None),
    };
    let bad = || ParseError::BadCommand(format!("{letter}{number}"));
    let code: u32 = code.parse().map_err(|_| bad())?;
    let subcode = subcode.map(|s| s.parse::<u32>().map_err(|_| bad())).transpose()?;
    let mut command = Command { letter, code, subcode, params: Vec::new(), text: None };
    if letter == 'M' && TEXT_COMMANDS.contains(&code) {
        command.text = Some(words.rest.trim().to_owned());
    } else {
        while let Some((letter, value)) = words.next_word()? {
            let value = value
                .map(|v| {
                    v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| ParseError::BadNumber(v.to_owned()))
                })
                .transpose()?;
            command.params.push(Param { letter, value });
        }
    }
    line.command = Some(command);
    Ok(line)
}

/// Every line of a program, each parsed or its error with its 1-based line number.
pub fn parse(text: &str) -> Vec<Result<Line, (usize, ParseError)>> {
    text.lines().enumerate().map(|(i, l)| parse_line(l).map_err(|e| (i + 1, e))).collect()
}

/// A line split into its command text and its comment: a `;` comment runs to the end of the line, a `(…)` comment
/// to its `)`; whichever opens first wins, and anything after a `(…)` comment is dropped (Marlin honours those only
/// when built with PAREN_COMMENTS, so nothing after one is sent or read). The one comment rule of every reader and
/// sender of G-code here.
pub fn split_comment(raw: &str) -> (&str, Option<&str>) {
    match raw.find([';', '(']) {
        Some(at) if raw[at..].starts_with(';') => (&raw[..at], Some(&raw[at + 1..])),
        Some(open) => {
            let inner = &raw[open + 1..];
            (&raw[..open], Some(inner.find(')').map_or(inner, |close| &inner[..close])))
        }
        None => (raw, None),
    }
}

/// What a printer is sent of a line: its command text without comments and surrounding white space, or `None`
/// when nothing is left.
pub fn command_text(raw: &str) -> Option<&str> {
    let code = split_comment(raw).0.trim();
    (!code.is_empty()).then_some(code)
}

struct Words<'a> {
    rest: &'a str,
}

impl<'a> Words<'a> {
    /// The next letter and the number text after it (`None` when a letter stands alone).
    fn next_word(&mut self) -> Result<Option<(char, Option<&'a str>)>, ParseError> {
        self.rest = self.rest.trim_start();
        let mut chars = self.rest.char_indices();
        let Some((_, c)) = chars.next() else { return Ok(None) };
        if !c.is_ascii_alphabetic() {
            return Err(ParseError::Unexpected(c));
        }
        let after = &self.rest[c.len_utf8()..];
        let after_trim = after.trim_start();
        let end = after_trim
            .char_indices()
            .find(|&(_, ch)| !(ch.is_ascii_digit() || ch == '.' || ch == '-' || ch == '+'))
            .map_or(after_trim.len(), |(i, _)| i);
        let number = &after_trim[..end];
        self.rest = &after_trim[end..];
        Ok(Some((c.to_ascii_uppercase(), (!number.is_empty()).then_some(number))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_comment_to_open_ends_the_command() {
        assert_eq!(split_comment("G1 X1 ; a (b)"), ("G1 X1 ", Some(" a (b)")));
        assert_eq!(split_comment("G1 X1 (a; b) Y2"), ("G1 X1 ", Some("a; b")));
        assert_eq!(split_comment("G1 X1 (open"), ("G1 X1 ", Some("open")));
        assert_eq!(split_comment("G28"), ("G28", None));
        assert_eq!(command_text("  G1 X10 ; move\r"), Some("G1 X10"));
        assert_eq!(command_text("(only) "), None);
        assert_eq!(command_text("; only"), None);
        // What is sent is what the reader parses.
        let line = parse_line("G1 X1 (c) ; d").unwrap();
        assert_eq!(line.command.unwrap().get('X'), Some(1.0));
    }

    #[test]
    fn moves_comments_and_checksums() {
        let line = parse_line("G1 X10.5 Y-3 E0.02 F1800 ; perimeter").unwrap();
        let c = line.command.unwrap();
        assert!(c.is('G', 1));
        assert_eq!(c.get('X'), Some(10.5));
        assert_eq!(c.get('Y'), Some(-3.0));
        assert_eq!(c.get('F'), Some(1800.0));
        assert_eq!(line.comment.as_deref(), Some("perimeter"));

        let body = "N3 G28";
        let sum = body.bytes().fold(0u8, |a, b| a ^ b);
        let framed = parse_line(&format!("{body}*{sum}")).unwrap();
        assert_eq!(framed.number, Some(3));
        assert!(framed.command.unwrap().is('G', 28));
        assert!(matches!(parse_line("N3 G28*1"), Err(ParseError::Checksum { .. })));
    }

    #[test]
    fn text_commands_keep_their_text_and_flags_have_no_value() {
        let c = parse_line("M117 Printing 50% done").unwrap().command.unwrap();
        assert_eq!(c.text.as_deref(), Some("Printing 50% done"));
        let c = parse_line("g28 x y").unwrap().command.unwrap();
        assert!(c.is('G', 28) && c.has('X') && c.get('X').is_none());
        let c = parse_line("G29.1").unwrap().command.unwrap();
        assert_eq!((c.code, c.subcode), (29, Some(1)));
    }

    #[test]
    fn errors_name_the_problem() {
        assert_eq!(parse_line("G1 X1.2.3"), Err(ParseError::BadNumber("1.2.3".into())));
        assert!(matches!(parse_line("X10"), Err(ParseError::BadCommand(_))));
        assert!(matches!(parse_line("G1 #"), Err(ParseError::Unexpected('#'))));
        assert_eq!(parse_line("  ; only a comment").unwrap().command, None);
    }
}
