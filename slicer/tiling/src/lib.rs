//! Dihedral Escher tilings (Liu et al. 2020): the first shape becomes the
//! solid tiles, the second the hollow tiles between them.
//!
//! Stages, each a function of its input and options:
//! [`import`] (files to a normalised [`Shape`]) → [`candidates`] (tiling
//! vertex candidates on S1) → [`rules`] (the four tiling rules: placed copies
//! and the hollow M) → [`tar`] (TAR descriptors and DSW matching of S2 to M) →
//! [`morph`] (coupled arcs with the tiling vertices fixed, Liu's energy) →
//! [`search`] (the best schemes, and library suggestions) → [`output`]
//! (tiling.json, SVG and PNG previews).
pub mod import;
pub mod library;
pub mod shape;

pub use import::{ImportError, load_shape, parse_shape};
pub use shape::{Shape, ShapeError, ShapeOptions};
pub mod candidates;
pub mod flow;
pub mod morph;
pub mod rules;
pub mod search;
pub mod tar;

pub use rules::{Layout, Rule, TileKind};
pub use search::{Candidate, Lambda, SearchError, SearchOptions, Suggestion, suggest, tile};
pub mod output;
pub mod tones;

pub use output::{Fidelity, Tiling, TilingFileError};
