//! `dualtile tile` and `dualtile suggest`: shapes in, tilings out.
use std::path::{Path, PathBuf};

use clap::Args;
use dualtile_tiling::library;
use dualtile_tiling::{Lambda, Rule, SearchOptions, Shape, ShapeOptions, Tiling, suggest, tile};
use serde::Serialize;

use crate::failure::Failure;

/// Which rules the search may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RuleArg {
    Auto,
    Translation,
    Flip1,
    Flip2,
    Rotation,
}

impl RuleArg {
    fn rules(self) -> Vec<Rule> {
        match self {
            Self::Auto => Rule::ALL.to_vec(),
            Self::Translation => vec![Rule::Translation],
            Self::Flip1 => vec![Rule::Flip1],
            Self::Flip2 => vec![Rule::Flip2],
            Self::Rotation => vec![Rule::Rotation],
        }
    }
}

#[derive(Debug, Args)]
pub struct TileArgs {
    /// The solid shape: a .svg, .json or .png file, or a library name such as `camel`.
    #[arg(long)]
    pub primary: String,
    /// The hollow shape: a file or a library name.
    #[arg(long)]
    pub secondary: String,
    /// Folder for tiling.json, tiling.svg, tiling.png and fidelity.png (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Tiling rule; `auto` searches all four.
    #[arg(long, value_enum, default_value_t = RuleArg::Auto)]
    pub rule: RuleArg,
    /// Also write the 2nd..K-th best schemes, to OUT/top-<rank>/.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=50))]
    pub top: u32,
    /// `auto` (default) balances both shapes, aiming at φ solid ≤ 0.15 and
    /// φ hollow ≤ 0.30; a number in [0, 1] is λ of Liu's energy, the weight
    /// of the solid shape's fidelity (faster; 0.5 keeps the solid almost
    /// exact and deforms the hollow).
    #[arg(long, default_value = "auto")]
    pub lambda: String,
}

/// `--lambda`, parsed by the tiling crate's own rule.
pub fn lambda(text: &str) -> Result<Lambda, Failure> {
    text.parse().map_err(|e| Failure::user(format!("--lambda {e}")))
}

#[derive(Debug, Args)]
pub struct SuggestArgs {
    /// The solid shape: a file or a library name.
    #[arg(long)]
    pub primary: String,
    /// A folder of .json/.svg/.png shapes to choose from instead of the shipped library.
    #[arg(long)]
    pub library: Option<PathBuf>,
    /// How many ranked shapes get a tiling written, to OUT/<rank>-<name>/.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub top: u32,
    /// Folder for suggestions.json and the tilings.
    #[arg(long)]
    pub out: PathBuf,
}

fn shape(spec: &str) -> Result<Shape, Failure> {
    library::resolve(spec, &ShapeOptions::default()).map_err(Failure::user)
}

fn options(rule: RuleArg, lambda: Lambda) -> SearchOptions {
    let mut options = SearchOptions::for_lambda(lambda);
    options.rules = rule.rules();
    options
}

fn write(tiling: &Tiling, dir: &Path) -> Result<(), Failure> {
    tiling.write(dir).map_err(|e| Failure::user(format!("{}: cannot write: {e}", dir.display())))
}

pub fn run_tile(args: &TileArgs) -> Result<(), Failure> {
    let (s1, s2) = (shape(&args.primary)?, shape(&args.secondary)?);
    let options = options(args.rule, lambda(&args.lambda)?);
    let found = tile(&s1, &s2, args.top as usize, &options).map_err(Failure::user)?;
    for (rank, candidate) in found.iter().enumerate() {
        // A balanced search reports each scheme at the λ it was chosen at.
        let tiling = Tiling::from_candidate(candidate, &s1.name, &s2.name, candidate.coupled.lambda);
        let dir = if rank == 0 { args.out.clone() } else { args.out.join(format!("top-{}", rank + 1)) };
        write(&tiling, &dir)?;
        println!(
            "{}/{}: rule {}, lambda {}, E {:.4}, fidelity solid {:.3} hollow {:.3} -> {}",
            s1.name,
            s2.name,
            tiling.rule.name(),
            tiling.lambda,
            tiling.energy,
            tiling.fidelity.solid,
            tiling.fidelity.hollow,
            dir.join("tiling.json").display()
        );
    }
    Ok(())
}

#[derive(Debug, Serialize)]
struct Suggestions {
    primary: String,
    ranked: Vec<Ranked>,
    /// Library shapes that passed no fast-reject test or gave no valid tiling.
    rejected: Vec<String>,
}

#[derive(Debug, Serialize)]
struct Ranked {
    rank: usize,
    name: String,
    energy: f64,
    match_cost: f64,
    rule: Rule,
    fidelity: dualtile_tiling::Fidelity,
    /// Folder of its tiling, relative to suggestions.json (top K only).
    tiling: Option<String>,
}

pub fn run_suggest(args: &SuggestArgs) -> Result<(), Failure> {
    let s1 = shape(&args.primary)?;
    let shapes = match &args.library {
        Some(dir) => library::load_dir(dir, &ShapeOptions::default()).map_err(Failure::user)?,
        None => library::builtin(),
    };
    if shapes.is_empty() {
        let place = args.library.as_ref().map_or_else(|| "the shipped library".to_owned(), |d| d.display().to_string());
        return Err(Failure::user(format!("{place}: no shapes to suggest from")));
    }
    let options = options(RuleArg::Auto, Lambda::Auto);
    let ranked = suggest(&s1, &shapes, args.top as usize, &options).map_err(Failure::user)?;
    let rejected = shapes
        .iter()
        .filter(|s| s.name != s1.name && !ranked.iter().any(|r| r.shape.name == s.name))
        .map(|s| s.name.clone())
        .collect();
    let mut out = Suggestions { primary: s1.name.clone(), ranked: Vec::new(), rejected };
    for (i, s) in ranked.iter().enumerate() {
        let rank = i + 1;
        let tiling = Tiling::from_candidate(&s.best, &s1.name, &s.shape.name, s.best.coupled.lambda);
        let folder = (rank <= args.top as usize).then(|| format!("{rank}-{}", s.shape.name));
        if let Some(folder) = &folder {
            write(&tiling, &args.out.join(folder))?;
        }
        out.ranked.push(Ranked {
            rank,
            name: s.shape.name.clone(),
            energy: s.energy,
            match_cost: s.best.match_cost,
            rule: tiling.rule,
            fidelity: tiling.fidelity,
            tiling: folder,
        });
    }
    let path = args.out.join("suggestions.json");
    let text = serde_json::to_string_pretty(&out).map_err(|e| Failure::Internal(e.into()))? + "\n";
    std::fs::create_dir_all(&args.out)
        .and_then(|()| std::fs::write(&path, text))
        .map_err(|e| Failure::user(format!("{}: cannot write: {e}", path.display())))?;
    for r in out.ranked.iter().take(args.top as usize) {
        println!("{}. {} (E {:.4}, rule {})", r.rank, r.name, r.energy, r.rule.name());
    }
    Ok(())
}
