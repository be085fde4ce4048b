//! The golden pairs: each must tile under the default (balanced) search,
//! meet both fidelity targets (φ solid ≤ 0.15, φ hollow ≤ 0.30) and write
//! files that read back; Liu's E at a fixed λ keeps its own behaviour.
mod common;

use std::path::Path;

use common::check_tiling;
use dualtile_tiling::output::{HOLLOW_TONES, SOLID_TONES};
use dualtile_tiling::search::{TARGET_PHI_HOLLOW, TARGET_PHI_SOLID, target_score};
use dualtile_tiling::{Lambda, SearchOptions, Shape, ShapeOptions, Tiling, library, load_shape, tile};

/// A library shape, or one of the shapes drawn for these tests (`tests/fixtures/`).
fn shape(name: &str) -> Shape {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(format!("{name}.json"));
    if fixture.is_file() {
        return load_shape(&fixture, &ShapeOptions::default()).unwrap();
    }
    library::resolve(name, &ShapeOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The default search on one pair: both targets met, λ and E consistent,
/// the tiling valid; returns it.
fn balanced(a: &str, b: &str) -> Tiling {
    let found = tile(&shape(a), &shape(b), 1, &SearchOptions::default()).unwrap();
    let c = &found[0].coupled;
    assert!(
        c.solid.phi <= TARGET_PHI_SOLID && c.hollow.phi <= TARGET_PHI_HOLLOW,
        "{a}/{b}: φ solid {:.3}, φ hollow {:.3}",
        c.solid.phi,
        c.hollow.phi
    );
    assert!((0.0..=1.0).contains(&c.lambda), "{a}/{b}: λ {}", c.lambda);
    let expected = c.lambda * c.solid.f() + (1.0 - c.lambda) * c.hollow.f();
    assert!((c.energy - expected).abs() < 1e-12, "{a}/{b}: E is measured at the reported λ");
    let tiling = Tiling::from_candidate(&found[0], a, b, c.lambda);
    check_tiling(&tiling).unwrap();
    tiling
}

/// The files of a tiling, read back by third-party readers and by the
/// downstream stages.
fn files_read_back(tiling: &Tiling) {
    let dir = tempfile::tempdir().unwrap();
    tiling.write(dir.path()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("tiling.json")).unwrap()).unwrap();
    for key in ["rule", "lattice", "tiles", "tiling_vertices", "energy", "fidelity", "lambda"] {
        assert!(json.get(key).is_some(), "tiling.json lacks {key}");
    }
    assert_eq!(json["rule"], tiling.rule.name());
    assert_eq!(json["lambda"].as_f64(), Some(tiling.lambda));
    assert!(json["tiles"].as_array().unwrap().iter().any(|t| t["kind"] == "hollow"));
    let back = Tiling::read(&dir.path().join("tiling.json")).unwrap();
    assert_eq!((back.rule, back.lambda, back.fidelity), (tiling.rule, tiling.lambda, tiling.fidelity));
    assert_eq!(back.tiles.len(), tiling.tiles.len());
    assert_eq!(back.period_polygons().len(), tiling.period_polygons().len());
    let svg = std::fs::read_to_string(dir.path().join("tiling.svg")).unwrap();
    assert!(svg.starts_with("<?xml") && svg.matches("<path").count() > 8);
    let png = tiny_skia::Pixmap::decode_png(&std::fs::read(dir.path().join("tiling.png")).unwrap()).unwrap();
    // Both kinds are there in quantity, each in both its tones: a patch, not a single tile.
    let (mut solid, mut hollow) = (0usize, 0usize);
    let mut tones = [[0usize; 2]; 2];
    for p in png.pixels() {
        let c = p.demultiply();
        let rgba = [c.red(), c.green(), c.blue(), 0xff];
        for tone in 0..2 {
            tones[0][tone] += usize::from(rgba == SOLID_TONES[tone]);
            tones[1][tone] += usize::from(rgba == HOLLOW_TONES[tone]);
        }
        solid += usize::from(SOLID_TONES.contains(&rgba));
        hollow += usize::from(HOLLOW_TONES.contains(&rgba));
    }
    assert!(tones.iter().flatten().all(|&n| n > 0), "a tone is missing: {tones:?}");
    let total = png.pixels().len();
    assert!(solid > total / 10 && hollow > total / 10, "solid {solid} hollow {hollow} of {total}");
}

#[test]
fn camel_and_dog_balanced() {
    files_read_back(&balanced("camel", "dog"));
}

#[test]
fn swan_and_lily_balanced() {
    balanced("swan", "lily");
}

#[test]
fn bird_and_fish_balanced() {
    balanced("bird", "fish");
}

#[test]
fn a_fixed_lambda_is_liu_energy_and_keeps_the_solid_almost_exact() {
    let (s1, s2) = (shape("camel"), shape("dog"));
    let found = tile(&s1, &s2, 1, &SearchOptions::for_lambda(Lambda::Fixed(0.5))).unwrap();
    let c = &found[0].coupled;
    assert_eq!(c.lambda, 0.5);
    assert!(c.solid.phi <= 0.04, "solid {}", c.solid.phi);
    // The imbalance the balanced default exists for.
    assert!(c.hollow.phi > TARGET_PHI_HOLLOW && target_score(c) > 1.0, "hollow {}", c.hollow.phi);
    let tiling = Tiling::from_candidate(&found[0], "camel", "dog", c.lambda);
    check_tiling(&tiling).unwrap();
    assert_eq!(tiling.lambda, 0.5);
}

/// The benchmark's other pairs that meet both targets with some margin:
/// library pairs and pairs with the shapes drawn for these tests. The
/// benchmark (`cargo bench -p dualtile-tiling --bench fidelity`) prints
/// every pair, the misses (horse/dog, shark/dolphin, hammer/bird) included.
const MORE_PAIRS: [(&str, &str); 9] = [
    ("camel", "cat"),
    ("swan", "bell"),
    ("dove", "bird"),
    ("rabbit", "cat"),
    ("cat", "mouse"),
    ("fox", "rabbit"),
    ("elephant", "bear"),
    ("pawn", "fish"),
    ("dog", "tulip"),
];

#[test]
#[ignore = "several balanced searches: run in release"]
fn the_balanced_default_meets_both_targets_on_more_pairs() {
    for (a, b) in MORE_PAIRS {
        balanced(a, b);
    }
}
