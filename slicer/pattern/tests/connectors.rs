//! fabricate(): connectors at the tiling vertices, checked on the islands it
//! returns with geometry written here, not the crate's own checks.
mod common;

use common::{assert_simple_ccw, assert_solid_connected, copies, min_gap, ring_gap, tiling};
use dualtile_geom::{Point, Region};
use dualtile_pattern::tolerance::GAP_TOLERANCE_MM;
use dualtile_pattern::{PatternError, PatternOptions, fabricate};
use dualtile_profiles::ProfileSet;
use dualtile_tiling::{Rule, TileKind, Tiling};
use proptest::prelude::*;
use std::collections::BTreeMap;
use std::sync::Mutex;

#[test]
fn swan_and_lily_islands_are_simple_separated_and_inside_their_tiles() {
    let t = tiling("swan", "lily", Rule::Flip1);
    let width = 1.5;
    let pattern = fabricate(&t, &PatternOptions::with_width(width)).unwrap();
    let sources: Vec<_> = t.period_polygons().into_iter().filter(|(k, _)| *k == TileKind::Hollow).collect();
    assert!(pattern.hollows.islands.len() >= sources.len());
    for island in &pattern.hollows.islands {
        assert_simple_ccw(island);
        let inside = |tile: &&dualtile_geom::Polygon| {
            Region::from_polygon(island).difference(&Region::from_polygon(tile)).area() < 1e-3
        };
        let tile = sources.iter().map(|(_, p)| p).find(inside);
        let tile = tile.expect("every island lies inside one hollow tile");
        assert!(island.area() < tile.area() && island.area() > 0.5 * tile.area());
    }
    let gap = min_gap(pattern.lattice, &pattern.hollows.islands);
    assert!(gap >= width - GAP_TOLERANCE_MM, "hollows only {gap} mm apart");
    // Without connectors the hollow tiles touch: the check can fail.
    let raw: Vec<_> = sources.iter().map(|(_, p)| p.to_ccw()).collect();
    assert!(min_gap(t.lattice(), &raw) < 1e-6);
    assert_eq!(pattern.connectors.len(), t.tiling_vertices.len());
    assert!(pattern.connectors.iter().all(|c| c.width_mm == width));
    assert_solid_connected(&pattern);
}

#[test]
fn a_wider_connector_is_wide_where_it_is_and_changes_nothing_far_away() {
    let t = tiling("camel", "dog", Rule::Flip1);
    let (narrow, wide, k) = (1.2, 4.0, 1);
    let mut widths = vec![narrow; t.tiling_vertices.len()];
    widths[k] = wide;
    let uniform = fabricate(&t, &PatternOptions::with_width(narrow)).unwrap();
    let local = fabricate(&t, &PatternOptions::default().with_widths(widths)).unwrap();
    assert!(local.connectors[k].width_mm >= wide);
    assert!(min_gap(local.lattice, &local.hollows.islands) >= narrow - GAP_TOLERANCE_MM);

    // At every copy of the wide connector, the islands around it keep its width.
    let v = local.connectors[k].position;
    let all = copies(local.lattice, &local.hollows.islands, 2);
    let near: Vec<_> = all.iter().filter(|(_, p)| p.bbox().expanded(2.0 * wide).contains(v)).collect();
    assert!(near.len() >= 2, "at least two islands meet at a connector");
    for (i, (id_a, a)) in near.iter().enumerate() {
        for (id_b, b) in &near[i + 1..] {
            assert_ne!(id_a, id_b);
            let gap = ring_gap(a, b, Some((v, 2.0 * wide)));
            assert!(
                gap >= wide - GAP_TOLERANCE_MM,
                "islands {id_a:?} and {id_b:?} only {gap} mm apart at the wide connector"
            );
        }
    }

    // Only near the copies of that connector did anything change.
    let area = |p: &dualtile_pattern::Pattern| Region::union_of(&p.hollows.islands);
    let changed = area(&uniform).xor(&area(&local));
    assert!(changed.area() > 0.1, "the wider connector cut more");
    let lattice = local.lattice;
    let reach = 3.0 * wide + 0.5;
    for p in changed.rings().flat_map(|r| r.points().to_vec()) {
        let close = (-2..=2).any(|i| {
            (-2..=2).any(|j| {
                let at = v + lattice[0] * f64::from(i) + lattice[1] * f64::from(j);
                local.connectors.iter().filter(|c| c.width_mm > narrow).any(|c| {
                    let at = at - v + c.position;
                    at.distance(p) <= reach
                })
            })
        });
        assert!(close, "{p} changed but is far from every wide connector");
    }
}

#[test]
fn bad_widths_are_errors_that_name_the_field() {
    let t = tiling("swan", "lily", Rule::Translation);
    let n = t.tiling_vertices.len();
    let err = fabricate(&t, &PatternOptions::with_width(0.0)).unwrap_err();
    assert!(err.to_string().starts_with("connector_width_mm:"), "{err}");
    let mut widths = vec![1.0; n];
    widths[2] = f64::NAN;
    let err = fabricate(&t, &PatternOptions::default().with_widths(widths)).unwrap_err();
    assert!(err.to_string().starts_with("connector_widths_mm[2]:"), "{err}");
    let err = fabricate(&t, &PatternOptions::default().with_widths(vec![1.0; n + 1])).unwrap_err();
    assert_eq!(err, PatternError::WidthCount { expected: n, found: n + 1 });
    let err = fabricate(&t, &PatternOptions::with_width(400.0)).unwrap_err();
    assert!(err.to_string().starts_with("connector_width_mm: 400 mm is wider"), "{err}");
    // Below that limit but still more than the tiles can give.
    let limit = t.lattice()[0].length().min(t.lattice()[1].length()) / 3.0;
    let err = fabricate(&t, &PatternOptions::with_width(limit)).unwrap_err();
    assert!(matches!(err, PatternError::HollowVanished { .. }), "{err}");
}

#[test]
fn profile_widths_reach_the_pattern() {
    let set = ProfileSet::builtin().unwrap();
    let printer = &set.printer("prusa-mk3s-0.6").unwrap().profile;
    let options = PatternOptions::for_profile(printer, None);
    assert!(options.connector_width_mm >= 2.0 * 0.68 - 1e-9);
    let t = tiling("swan", "lily", Rule::Flip2);
    let pattern = fabricate(&t, &options).unwrap();
    assert!(min_gap(pattern.lattice, &pattern.hollows.islands) >= options.connector_width_mm - GAP_TOLERANCE_MM);
}

#[test]
fn previews_are_a_png_and_an_svg_in_millimetres() {
    let t = tiling("swan", "lily", Rule::Flip1);
    let pattern = fabricate(&t, &PatternOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    pattern.write_previews(dir.path()).unwrap();
    let png = std::fs::read(dir.path().join("pattern.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.path().join("pattern.svg")).unwrap();
    assert!(svg.contains("mm\" height=") && svg.contains("viewBox"), "{}", &svg[..200]);
}

/// Library pairs the property tests draw from; all four rules each.
const PAIRS: [(&str, &str); 3] = [("swan", "lily"), ("camel", "dog"), ("fish", "bird")];

/// Tilings are the slow part of a case; make each pair and rule once.
fn cached_tiling(pair: usize, rule: Rule) -> Tiling {
    static CACHE: Mutex<BTreeMap<(usize, Rule), Tiling>> = Mutex::new(BTreeMap::new());
    let mut cache = CACHE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    cache.entry((pair, rule)).or_insert_with(|| tiling(PAIRS[pair].0, PAIRS[pair].1, rule)).clone()
}

fn check_pattern(pair: usize, rule: Rule, width: f64) -> Result<(), TestCaseError> {
    let (s1, s2) = PAIRS[pair];
    let t = cached_tiling(pair, rule);
    let pattern = match fabricate(&t, &PatternOptions::with_width(width)) {
        Ok(p) => p,
        Err(e) => return Err(TestCaseError::fail(format!("{s1}/{s2} {rule:?} at {width} mm: {e}"))),
    };
    for island in &pattern.hollows.islands {
        assert_simple_ccw(island);
    }
    let gap = min_gap(pattern.lattice, &pattern.hollows.islands);
    prop_assert!(gap >= width - GAP_TOLERANCE_MM, "{s1}/{s2} {rule:?}: gap {gap} < {width}");
    assert_solid_connected(&pattern);
    let cut_point = pattern.connectors[0].position;
    prop_assert!(!pattern.hollows_within(common::window_around(cut_point, 1.0)).iter().any(|h| h.contains(cut_point)));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]
    #[test]
    fn every_rule_and_pair_gives_separated_islands_in_one_solid(
        pair in 0..PAIRS.len(), rule in 0..4usize, width in 0.6..3.0f64,
    ) {
        check_pattern(pair, Rule::ALL[rule], width)?;
    }
}

#[test]
#[ignore = "every pair under every rule at three widths: about 15 s in release"]
fn heavy_every_pair_rule_and_width() {
    for pair in 0..PAIRS.len() {
        for rule in Rule::ALL {
            for width in [0.4, 1.5, 3.5] {
                check_pattern(pair, rule, width).unwrap();
            }
        }
    }
}

#[test]
fn connectors_follow_the_tiling_vertices() {
    let t = tiling("camel", "dog", Rule::Rotation);
    let pattern = fabricate(&t, &PatternOptions::default()).unwrap();
    for (c, v) in pattern.connectors.iter().zip(&t.tiling_vertices) {
        assert_eq!(c.position, Point::new(v[0], v[1]));
    }
    // Half the size, the same connector width.
    let mut options = PatternOptions::with_width(1.0);
    options.scale = 0.5;
    let half = fabricate(&t, &options).unwrap();
    for (c, v) in half.connectors.iter().zip(&t.tiling_vertices) {
        assert!(c.position.distance(Point::new(v[0], v[1]) * 0.5) < 1e-9);
        assert_eq!(c.width_mm, 1.0);
    }
    assert!((half.hollows.cell_area() - 0.25 * pattern.hollows.cell_area()).abs() < 1e-6 * pattern.hollows.cell_area());
    assert!(min_gap(half.lattice, &half.hollows.islands) >= 1.0 - GAP_TOLERANCE_MM);
    options.scale = -1.0;
    assert_eq!(fabricate(&t, &options).unwrap_err().to_string(), "scale: must be a positive finite factor, got -1");
}
