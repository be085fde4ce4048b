//! Where a command that consumes a tiling gets it: a tiling.json, or two shapes tiled on the spot.
//! `panel`, `laser` and `shell` share these arguments so they take the same inputs and say the same things.
use std::path::{Path, PathBuf};

use clap::Args;
use dualtile_tiling::{SearchOptions, ShapeOptions, Tiling, library, tile};

use crate::failure::Failure;

#[derive(Debug, Args)]
pub struct TilingSource {
    /// A tiling.json written by `dualtile tile`.
    #[arg(long, conflicts_with_all = ["primary", "secondary"], required_unless_present = "primary")]
    pub tiling: Option<PathBuf>,
    /// Instead of --tiling: the solid shape (file or library name), tiled as `dualtile tile` does
    /// (balanced search, every rule).
    #[arg(long, requires = "secondary")]
    pub primary: Option<String>,
    /// Instead of --tiling: the hollow shape.
    #[arg(long, requires = "primary")]
    pub secondary: Option<String>,
}

impl TilingSource {
    /// Reads the tiling, or tiles the two shapes; a computed tiling is written (tiling.json and its previews) to
    /// `keep_in` when given, so the run can be repeated from it with --tiling.
    pub fn load(&self, keep_in: Option<&Path>) -> Result<Tiling, Failure> {
        if let Some(path) = &self.tiling {
            return Tiling::read(path).map_err(|e| Failure::user(format!("--tiling {}: {e}", path.display())));
        }
        let (Some(primary), Some(secondary)) = (&self.primary, &self.secondary) else {
            return Err(Failure::user("give --tiling, or --primary and --secondary"));
        };
        let shape = |spec: &str| library::resolve(spec, &ShapeOptions::default()).map_err(Failure::user);
        let (s1, s2) = (shape(primary)?, shape(secondary)?);
        let found = tile(&s1, &s2, 1, &SearchOptions::default()).map_err(Failure::user)?;
        let best = found.first().ok_or_else(|| Failure::user("no valid tiling for these shapes"))?;
        let tiling = Tiling::from_candidate(best, &s1.name, &s2.name, best.coupled.lambda);
        if let Some(dir) = keep_in {
            tiling.write(dir).map_err(|e| Failure::user(format!("{}: cannot write: {e}", dir.display())))?;
        }
        Ok(tiling)
    }
}
