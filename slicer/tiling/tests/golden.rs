//! The shipped pairs: each must tile, stay recognisable, and keep the
//! fidelity the README records (a regression shows up here first).
mod common;

use common::check_tiling;
use dualtile_tiling::output::{HOLLOW_TONES, SOLID_TONES};
use dualtile_tiling::{SearchOptions, Tiling, library, tile};

/// (solid, hollow, rule, highest phi solid, highest phi hollow): the README's
/// numbers plus a small margin.
const PAIRS: [(&str, &str, &str, f64, f64); 3] = [
    ("camel", "dog", "flip1", 0.04, 0.42),
    ("swan", "lily", "flip1", 0.04, 0.41),
    ("bird", "fish", "translation", 0.04, 0.29),
];

fn run(pair: (&str, &str, &str, f64, f64)) {
    let (a, b, rule, max_solid, max_hollow) = pair;
    let shapes = library::builtin();
    let find = |n: &str| shapes.iter().find(|s| s.name == n).unwrap_or_else(|| panic!("{n} is shipped")).clone();
    let (s1, s2) = (find(a), find(b));
    let found = tile(&s1, &s2, 1, &SearchOptions::default()).unwrap();
    let tiling = Tiling::from_candidate(&found[0], a, b, 0.5);
    check_tiling(&tiling).unwrap();
    assert_eq!(tiling.rule.name(), rule, "{a}/{b}");
    assert!(tiling.fidelity.solid <= max_solid, "{a}/{b} solid phi {}", tiling.fidelity.solid);
    assert!(tiling.fidelity.hollow <= max_hollow, "{a}/{b} hollow phi {}", tiling.fidelity.hollow);
    // The three files, read back by third-party readers.
    let dir = tempfile::tempdir().unwrap();
    tiling.write(dir.path()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("tiling.json")).unwrap()).unwrap();
    for key in ["rule", "lattice", "tiles", "tiling_vertices", "energy", "fidelity"] {
        assert!(json.get(key).is_some(), "tiling.json lacks {key}");
    }
    assert_eq!(json["rule"], rule);
    assert!(json["tiles"].as_array().unwrap().iter().any(|t| t["kind"] == "hollow"));
    // Downstream stages read the file back: it must round-trip to the same tiling.
    let back = Tiling::read(&dir.path().join("tiling.json")).unwrap();
    assert_eq!(back.rule, tiling.rule);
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
    assert!(tones.iter().flatten().all(|&n| n > 0), "{a}/{b}: a tone is missing: {tones:?}");
    let total = png.pixels().len();
    assert!(solid > total / 10 && hollow > total / 10, "solid {solid} hollow {hollow} of {total}");
}

#[test]
fn camel_and_dog() {
    run(PAIRS[0]);
}

#[test]
fn swan_and_lily() {
    run(PAIRS[1]);
}

#[test]
fn bird_and_fish() {
    run(PAIRS[2]);
}

#[test]
fn the_automatic_lambda_trades_solid_fidelity_for_hollow() {
    let shapes = library::builtin();
    let find = |n: &str| shapes.iter().find(|s| s.name == n).unwrap_or_else(|| panic!("{n} is shipped")).clone();
    let (s1, s2) = (find("swan"), find("lily"));
    let fixed = tile(&s1, &s2, 1, &SearchOptions::default()).unwrap();
    let auto = tile(&s1, &s2, 1, &SearchOptions::auto_trade()).unwrap();
    let (f, a) = (&fixed[0].coupled, &auto[0].coupled);
    let (sf, sa) = (dualtile_tiling::search::target_score(f), dualtile_tiling::search::target_score(a));
    assert!(sa < 0.85 * sf, "score {sf} -> {sa}");
    // The hollow gains, the solid pays, within the slack the targets leave.
    let (fs, fh, as_, ah) = (f.solid.phi, f.hollow.phi, a.solid.phi, a.hollow.phi);
    assert!(ah < fh - 0.05 && as_ <= 0.2, "solid {fs} -> {as_}, hollow {fh} -> {ah}");
    assert!(sa <= 1.0, "both targets met: solid {as_}, hollow {ah}");
    assert!((0.0..=1.0).contains(&a.lambda), "λ {}", a.lambda);
    let expected = a.lambda * a.solid.f() + (1.0 - a.lambda) * a.hollow.f();
    assert!((a.energy - expected).abs() < 1e-12, "E is measured at the chosen λ");
    let tiling = Tiling::from_candidate(&auto[0], "swan", "lily", a.lambda);
    check_tiling(&tiling).unwrap();
    assert_eq!(tiling.lambda, a.lambda);
}

/// (solid, hollow, highest phi solid, highest phi hollow) under
/// `--lambda auto`: the README's numbers plus a small margin, inside the
/// targets (0.15 / 0.30).
const AUTO_PAIRS: [(&str, &str, f64, f64); 2] = [("camel", "dog", 0.15, 0.30), ("bird", "fish", 0.115, 0.23)];

#[test]
fn the_automatic_lambda_meets_both_targets_on_camel_dog_and_bird_fish() {
    let shapes = library::builtin();
    let find = |n: &str| shapes.iter().find(|s| s.name == n).unwrap_or_else(|| panic!("{n} is shipped")).clone();
    for (a, b, max_solid, max_hollow) in AUTO_PAIRS {
        let found = tile(&find(a), &find(b), 1, &SearchOptions::auto_trade()).unwrap();
        let c = &found[0].coupled;
        assert!(c.solid.phi <= max_solid && c.hollow.phi <= max_hollow, "{a}/{b}: {} / {}", c.solid.phi, c.hollow.phi);
        let tiling = Tiling::from_candidate(&found[0], a, b, c.lambda);
        check_tiling(&tiling).unwrap();
    }
}
