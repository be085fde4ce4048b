//! G-code: the writer (move plan to Marlin text), the reader (text to typed
//! commands, for checks and for the Marlin streamer) and a motion-time estimator.
pub mod estimate;
mod extent;
pub mod reader;
pub mod writer;

pub use estimate::{Estimate, estimate};
pub use extent::{Extent, gcode_extent};
pub use reader::{Command, Line, Param, ParseError, command_text, parse, parse_line, split_comment};
pub use writer::{Gcode, Thumbnail, WriteError, WriterOptions, write};
