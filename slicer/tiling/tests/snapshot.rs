//! Golden files (insta) for what the tiling stage writes: a reader of
//! tiling.svg or tiling.json sees any change of format or content here first.
mod common;

use std::fmt::Write as _;

use common::{blob, check_tiling, cross};
use dualtile_tiling::morph::MorphOptions;
use dualtile_tiling::{Rule, SearchOptions, Tiling, tile};

/// An L tromino and the unit square it leaves in a 2 × 2 cell: small enough
/// to read the snapshot by eye.
const L_AND_SQUARE: &str = r#"{
  "rule": "translation",
  "lattice": [[2.0, 0.0], [0.0, 2.0]],
  "tiles": [
    {"kind": "solid", "points": [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]},
    {"kind": "hollow", "points": [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]]}
  ],
  "tiling_vertices": [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 2.0]],
  "energy": 0.25,
  "fidelity": {"solid": 0.0, "hollow": 0.5},
  "primary": "l",
  "secondary": "square",
  "secondary_mirrored": false,
  "lambda": 0.5,
  "quad": [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 2.0]],
  "match_cost": 0.1,
  "tar": {"solid": 0.0, "hollow": 0.0},
  "arc_weights": [1.0, 1.0, 1.0, 1.0]
}"#;

#[test]
fn a_hand_made_tiling_writes_the_recorded_svg_and_json() {
    let tiling = Tiling::from_json(L_AND_SQUARE).unwrap();
    check_tiling(&tiling).unwrap();
    insta::assert_snapshot!("l_and_square_svg", tiling.svg());
    insta::assert_snapshot!("l_and_square_json", tiling.to_json());
}

#[test]
fn a_searched_tiling_keeps_its_recorded_summary() {
    // The fixed pair of the property tests under one rule, with the cheap
    // options: the whole pipeline (search, morph, alignment) is pinned by a
    // readable summary rounded to 1e-3 (the full SVG is 150 kB of floats).
    let s1 = cross("s1", (9.0, 10.0), [37.0, 25.0, 28.0, 20.0], 0.0);
    let s2 = blob("s2", &[(0.3, 4.0, 0.0)], 30.0);
    let mut options = SearchOptions::default();
    options.rules = vec![Rule::Translation];
    options.candidates = 10;
    options.shortlist_per_rule = 2;
    let mut morph = MorphOptions::default();
    morph.weights = vec![0.5, 1.0];
    options.morph = morph;
    let found = tile(&s1, &s2, 1, &options).unwrap();
    let tiling = Tiling::from_candidate(&found[0], "s1", "s2", found[0].coupled.lambda);
    check_tiling(&tiling).unwrap();
    let svg = tiling.svg();
    let mut summary = format!(
        "rule {}\nlattice {:.3?}\nenergy {:.3}\nphi solid {:.3} hollow {:.3}\narc weights {:?}\nsvg paths {}\n",
        tiling.rule.name(),
        tiling.lattice,
        tiling.energy,
        tiling.fidelity.solid,
        tiling.fidelity.hollow,
        tiling.arc_weights,
        svg.matches("<path").count(),
    );
    for t in &tiling.tiles {
        writeln!(summary, "{:?}: {} points, area {:.3}", t.kind, t.points.len(), t.polygon().area()).unwrap();
    }
    insta::assert_snapshot!("cross_blob_translation_summary", summary);
}
