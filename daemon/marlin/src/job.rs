//! A G-code file reduced to the commands the printer needs, with where each
//! one ends in the file so progress can be told by file position.
use crate::frame;

/// The longest line number a job may be sent under, so the length check can
/// assume the worst-case `N` word. Matches [`crate::HostConfig::line_number_wrap`]'s ceiling.
pub const MAX_LINE_NUMBER: u32 = 99_999_999;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum JobError {
    #[error(
        "line {line}: `{command}` is {framed} bytes once framed with a line number and checksum; the firmware keeps at most {limit} (Marlin truncates longer lines and asks for them again forever)"
    )]
    LineTooLong { line: usize, command: String, framed: usize, limit: usize },
    #[error("line {line}: `{command}` contains `{what}`, which would break the line framing")]
    Unframeable { line: usize, command: String, what: &'static str },
}

/// Stripped commands of one print, stored in one buffer.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PrintJob {
    text: String,
    /// Per command: end in `text`, and the byte offset in the original file
    /// just past the source line it came from.
    ends: Vec<(usize, u64)>,
    file_bytes: u64,
}

impl PrintJob {
    /// Strips comments and blank lines and checks that every command fits
    /// `max_line_bytes` (Marlin's MAX_CMD_SIZE, usually 96) once framed.
    pub fn from_gcode(source: &str, max_line_bytes: usize) -> Result<Self, JobError> {
        let limit = max_line_bytes.saturating_sub(1);
        let mut job = Self { file_bytes: source.len() as u64, ..Self::default() };
        let mut offset = 0u64;
        for (index, raw) in source.split_inclusive('\n').enumerate() {
            offset += raw.len() as u64;
            let Some(command) = frame::strip(raw) else { continue };
            let line = index + 1;
            for (needle, what) in [("*", "*"), ("\r", "a carriage return"), ("\0", "a NUL byte")] {
                if command.contains(needle) {
                    return Err(JobError::Unframeable { line, command: command.into(), what });
                }
            }
            let framed = frame::worst_case_len(MAX_LINE_NUMBER + 1, command);
            if framed > limit {
                return Err(JobError::LineTooLong { line, command: command.into(), framed, limit });
            }
            job.text.push_str(command);
            job.ends.push((job.text.len(), offset));
        }
        Ok(job)
    }

    pub fn len(&self) -> usize {
        self.ends.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// The `index`th command.
    pub fn command(&self, index: usize) -> &str {
        let start = if index == 0 { 0 } else { self.ends[index - 1].0 };
        &self.text[start..self.ends[index].0]
    }

    /// Bytes of the original file up to and including the `index`th command's line.
    pub fn file_position(&self, index: usize) -> u64 {
        self.ends[index].1
    }

    pub fn file_bytes(&self) -> u64 {
        self.file_bytes
    }

    /// Bytes of stripped commands in the first `count` commands.
    pub fn command_bytes(&self, count: usize) -> u64 {
        if count == 0 { 0 } else { self.ends[count - 1].0 as u64 }
    }

    pub fn commands(&self) -> impl Iterator<Item = &str> {
        (0..self.len()).map(|i| self.command(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_tracks_file_positions() {
        let source = "; header\nG28\n\nG1 X1 ; move\nM104 S200\n";
        let job = PrintJob::from_gcode(source, 96).unwrap();
        assert_eq!(job.commands().collect::<Vec<_>>(), ["G28", "G1 X1", "M104 S200"]);
        assert_eq!(job.file_position(0), "; header\nG28\n".len() as u64);
        assert_eq!(job.file_position(2), source.len() as u64);
        assert_eq!(job.command_bytes(2), 8);
        assert_eq!(job.file_bytes(), source.len() as u64);
    }

    #[test]
    fn refuses_lines_the_firmware_would_truncate() {
        let long = format!("M117 {}", "x".repeat(90));
        let err = PrintJob::from_gcode(&format!("G28\n{long}\n"), 96).unwrap_err();
        assert!(matches!(err, JobError::LineTooLong { line: 2, .. }), "{err}");
        assert!(err.to_string().contains("line 2"));
        // The worst-case framed length of the longest accepted command still fits.
        let fits = format!("M117 {}", "x".repeat(95 - 16 - 5));
        let job = PrintJob::from_gcode(&fits, 96).unwrap();
        assert!(frame::framed_len(MAX_LINE_NUMBER, job.command(0)) <= 95);
    }

    #[test]
    fn refuses_unframeable_text() {
        assert!(matches!(PrintJob::from_gcode("M117 a*b\n", 96), Err(JobError::Unframeable { line: 1, .. })));
    }
}
