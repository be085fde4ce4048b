//! Property tests: every emitted period tiles the plane, for every rule.
mod common;

use common::{check_tiling, cross, try_blob};
use dualtile_tiling::Shape;
use dualtile_tiling::morph::MorphOptions;
use dualtile_tiling::{Rule, SearchError, SearchOptions, Tiling, tile};
use proptest::prelude::*;

fn fast_options(rule: Rule) -> SearchOptions {
    let mut o = SearchOptions::default();
    o.rules = vec![rule];
    o.candidates = 10;
    o.shortlist_per_rule = 2;
    o.parallelogram_tolerance = 0.12;
    let mut m = MorphOptions::default();
    m.weights = vec![0.5, 1.0];
    // The nearest-shape coupling is off by default; its tiles must be valid too.
    m.nearest_rounds = 1;
    o.morph = m;
    // The automatic λ deforms the tiles most: its trades must tile too, the
    // weighted walk, the smooth max and the states bisected inside a step,
    // with a second candidate set beside the first.
    o.auto_lambdas = vec![0.3];
    o.auto_sharpness = dualtile_tiling::search::AUTO_SHARPNESS;
    o.flow.balance = Some((dualtile_tiling::search::TARGET_PHI_SOLID, dualtile_tiling::search::TARGET_PHI_HOLLOW));
    o.extra_candidates = vec![8];
    // Sliding vertices rebuild the layout: the lattice must still tile.
    o.flow.slide = 0.005;
    o
}

fn run(rule: Rule, s1: &Shape, s2: &Shape) -> Result<Option<Tiling>, String> {
    match tile(s1, s2, 1, &fast_options(rule)) {
        Ok(found) => {
            let t = Tiling::from_candidate(&found[0], "s1", "s2", found[0].coupled.lambda);
            check_tiling(&t).map_err(|e| format!("{}: {e}", rule.name()))?;
            Ok(Some(t))
        }
        Err(SearchError::NoValidScheme { .. }) => Ok(None),
        Err(e) => Err(e.to_string()),
    }
}

#[test]
fn every_rule_tiles_a_fixed_pair() {
    let s1 = cross("s1", (9.0, 10.0), [37.0, 25.0, 28.0, 20.0], 0.0);
    let s2 = try_blob("s2", &[(0.3, 4.0, 0.0)], 30.0).unwrap();
    for rule in Rule::ALL {
        let t = run(rule, &s1, &s2).unwrap();
        assert!(t.is_some(), "{} found no scheme", rule.name());
        let t = t.unwrap();
        assert_eq!(t.rule, rule);
        let expected_tiles = if rule == Rule::Translation { 2 } else { 4 };
        assert_eq!(t.tiles.len(), expected_tiles);
        assert!(t.fidelity.solid >= 0.0 && t.fidelity.hollow >= 0.0);
    }
}

fn harmonics() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    prop::collection::vec((0.08..0.3f64, 3u32..7, 0.0..std::f64::consts::TAU), 1..3)
        .prop_map(|v| v.into_iter().map(|(a, k, p)| (a, f64::from(k), p)).collect::<Vec<_>>())
        .prop_filter("strong enough for concavities, r > 0", |v| {
            let s: f64 = v.iter().map(|h| h.0).sum();
            (0.2..0.8).contains(&s)
        })
}

/// The shared property: a random cross as S1 and a random blob as S2 give,
/// under every rule, either no scheme or one that passes every tiling check
/// inside `run`, and at least one rule finds a scheme.
fn every_rule_tiles(half: (f64, f64), arms: [f64; 4], angle: f64, h2: &[(f64, f64, f64)]) -> Result<(), TestCaseError> {
    // Harmonics too weak for a concavity give a convex blob, which import refuses.
    let s2 = try_blob("s2", h2, 30.0);
    prop_assume!(s2.is_ok());
    let (s1, s2) = (cross("s1", half, arms, angle), s2.unwrap());
    let mut any = false;
    for rule in Rule::ALL {
        let result = run(rule, &s1, &s2);
        prop_assert!(result.is_ok(), "{:?}", result.err());
        any |= result.unwrap().is_some();
    }
    prop_assert!(any, "no rule found a scheme");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, .. ProptestConfig::default() })]
    #[test]
    fn random_shapes_tile_the_plane_under_every_rule(
        half in (4.0..14.0f64, 4.0..14.0f64),
        arms in prop::array::uniform4(8.0..40.0f64),
        angle in 0.0..6.3f64,
        h2 in harmonics(),
    ) {
        every_rule_tiles(half, arms, angle, &h2)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]
    /// The same property on many more shapes: run in release by CI
    /// (`cargo test --release -p dualtile-tiling -- --ignored`).
    #[test]
    #[ignore = "heavy: run in release"]
    fn many_random_shapes_tile_the_plane_under_every_rule(
        half in (4.0..14.0f64, 4.0..14.0f64),
        arms in prop::array::uniform4(8.0..40.0f64),
        angle in 0.0..6.3f64,
        h2 in harmonics(),
    ) {
        every_rule_tiles(half, arms, angle, &h2)?;
    }
}

#[test]
fn the_checker_catches_gaps_overlaps_and_loose_tiles() {
    let s1 = cross("s1", (9.0, 10.0), [37.0, 25.0, 28.0, 20.0], 0.0);
    let s2 = try_blob("s2", &[(0.3, 4.0, 0.0)], 30.0).unwrap();
    let good = run(Rule::Translation, &s1, &s2).unwrap().unwrap();
    let mut doubled = good.clone();
    doubled.tiles.push(good.tiles[0].clone());
    assert!(check_tiling(&doubled).unwrap_err().contains("overlap"));
    let mut holed = good.clone();
    holed.tiles.retain(|t| t.kind == dualtile_tiling::TileKind::Solid);
    assert!(check_tiling(&holed).unwrap_err().contains("gap"));
    let mut shifted = good.clone();
    for p in &mut shifted.tiles[1].points {
        p[0] += 0.5;
    }
    assert!(check_tiling(&shifted).is_err());
}
