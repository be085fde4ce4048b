//! The previews show each tile: tiles of one kind that meet get different
//! tones, and fidelity.png shows each source over the tile it became, aligned
//! as its φ was measured.
use std::fmt::Write as _;

mod common;

use common::{blob, cross};
use dualtile_geom::{Point, Polygon};
use dualtile_tiling::morph::{MorphOptions, phi};
use dualtile_tiling::tones::png_palette_census;
use dualtile_tiling::{Rule, SearchOptions, TileKind, Tiling, tile};

/// The fixed pair of the property tests under `rule`, with the cheap search options.
fn searched(rule: Rule) -> Option<Tiling> {
    let s1 = cross("s1", (9.0, 10.0), [37.0, 25.0, 28.0, 20.0], 0.0);
    let s2 = blob("s2", &[(0.3, 4.0, 0.0)], 30.0);
    let mut options = SearchOptions::default();
    options.rules = vec![rule];
    options.candidates = 10;
    options.shortlist_per_rule = 2;
    let mut morph = MorphOptions::default();
    morph.weights = vec![0.5, 1.0];
    options.morph = morph;
    let found = tile(&s1, &s2, 1, &options).ok()?;
    Some(Tiling::from_candidate(&found[0], "cross", "blob", 0.5))
}

/// Pairs of tiles of one kind that meet, found from the tiling vertices alone (a vertex of the tiling on the
/// boundary of both), not from the previews' own contact test.
fn meeting_pairs(tiling: &Tiling, tiles: &[(TileKind, Polygon)]) -> Vec<(usize, usize)> {
    let [a, b] = tiling.lattice();
    let size = tiles.iter().map(|(_, p)| p.bbox().diagonal()).fold(0.0, f64::max);
    let tol = 1e-6 * size;
    let mut vertices = Vec::new();
    for i in -4..=6 {
        for j in -4..=6 {
            for &[x, y] in &tiling.tiling_vertices {
                vertices.push(Point::new(x, y) + a * f64::from(i) + b * f64::from(j));
            }
        }
    }
    let mut pairs = Vec::new();
    for v in vertices {
        let on: Vec<usize> = (0..tiles.len())
            .filter(|&k| tiles[k].1.bbox().expanded(tol).contains(v) && tiles[k].1.boundary_distance(v) <= tol)
            .collect();
        for (x, &p) in on.iter().enumerate() {
            for &q in &on[x + 1..] {
                if tiles[p].0 == tiles[q].0 && !pairs.contains(&(p, q)) {
                    pairs.push((p, q));
                }
            }
        }
    }
    pairs
}

#[test]
fn tiles_of_one_kind_that_meet_get_different_tones_under_every_rule() {
    let mut rules_checked = Vec::new();
    for rule in Rule::ALL {
        let Some(tiling) = searched(rule) else { continue };
        let (tiles, tones) = tiling.preview_tiles();
        let pairs = meeting_pairs(&tiling, &tiles);
        for kind in [TileKind::Solid, TileKind::Hollow] {
            let of_kind = pairs.iter().filter(|&&(p, _)| tiles[p].0 == kind).count();
            assert!(of_kind >= 4, "{rule:?}: only {of_kind} {kind:?} pairs meet in the preview");
        }
        for &(p, q) in &pairs {
            assert_ne!(tones[p], tones[q], "{rule:?}: {:?} tiles {p} and {q} meet and share a tone", tiles[p].0);
        }
        // Both tones are used for both kinds.
        for kind in [TileKind::Solid, TileKind::Hollow] {
            for tone in [0, 1] {
                assert!((0..tiles.len()).any(|k| tiles[k].0 == kind && tones[k] == tone), "{rule:?}: {kind:?} {tone}");
            }
        }
        rules_checked.push(rule);
    }
    assert!(rules_checked.len() >= 3, "the cheap search tiles under {rules_checked:?} only");
}

fn census(png: &[u8]) -> (u32, u32, dualtile_tiling::tones::PaletteCensus) {
    png_palette_census(png).expect("the preview is a PNG")
}

fn share(census: &[(&str, f64)], name: &str) -> f64 {
    census.iter().find(|(n, _)| *n == name).map_or(0.0, |(_, s)| *s)
}

#[test]
fn fidelity_png_shows_each_source_aligned_as_its_phi_was_measured() {
    let tiling = searched(Rule::Translation).expect("the cheap pair tiles by translation");
    let sources = tiling.aligned_sources.clone().expect("a searched tiling records its aligned sources");
    let ring = |p: &[[f64; 2]]| Polygon::from_points_unchecked(p.iter().map(|&[x, y]| Point::new(x, y)).collect());
    let first = |kind| tiling.tiles.iter().find(|t| t.kind == kind).unwrap().polygon();
    // The recorded alignment is the one φ was measured with.
    let solid = phi(&first(TileKind::Solid), &ring(&sources.solid));
    let hollow = phi(&first(TileKind::Hollow), &ring(&sources.hollow));
    assert!((solid - tiling.fidelity.solid).abs() < 1e-6, "solid {solid} vs {}", tiling.fidelity.solid);
    assert!((hollow - tiling.fidelity.hollow).abs() < 1e-6, "hollow {hollow} vs {}", tiling.fidelity.hollow);
    // Written beside tiling.png, and it survives the round trip through tiling.json.
    let dir = tempfile::tempdir().unwrap();
    tiling.write(dir.path()).unwrap();
    let back = Tiling::read(&dir.path().join("tiling.json")).unwrap();
    let read = back.aligned_sources.expect("tiling.json keeps the aligned sources");
    for (a, b) in [(&read.solid, &sources.solid), (&read.hollow, &sources.hollow)] {
        assert_eq!(a.len(), b.len());
        let worst = a.iter().zip(b).map(|(p, q)| (p[0] - q[0]).abs().max((p[1] - q[1]).abs())).fold(0.0, f64::max);
        assert!(worst < 1e-9, "read back {worst} mm off");
    }
    let png = std::fs::read(dir.path().join("fidelity.png")).unwrap();
    let (w, h, c) = census(&png);
    assert!(w > h && w >= 800, "two panels side by side: {w}×{h}");
    assert!(share(&c, "solid tone 0") > 0.05, "the solid tile is filled: {c:?}");
    assert!(share(&c, "hollow tone 0") > 0.05, "the hollow tile is filled: {c:?}");
    assert!(share(&c, "vermilion") > 0.005, "the source outlines are drawn: {c:?}");
    // The labels: dark text in the band under the tiles.
    let pixmap = tiny_skia::Pixmap::decode_png(&png).unwrap();
    let band = (h - 90..h).flat_map(|y| (0..w).map(move |x| (x, y)));
    let dark = band.filter(|&(x, y)| pixmap.pixel(x, y).is_some_and(|p| p.demultiply().red() < 80)).count();
    assert!(dark > 300, "φ and the names are written: {dark} dark pixels");
}

#[test]
fn a_tiling_json_without_aligned_sources_still_gets_a_fidelity_png() {
    let mut tiling = searched(Rule::Translation).unwrap();
    tiling.aligned_sources = None;
    let back = Tiling::from_json(&tiling.to_json()).unwrap();
    assert!(back.aligned_sources.is_none());
    let (_, _, c) = census(&back.fidelity_png().unwrap());
    assert!(share(&c, "solid tone 0") > 0.05 && share(&c, "hollow tone 0") > 0.05, "{c:?}");
    assert!(share(&c, "vermilion") < 1e-4, "no source to draw: {c:?}");
}

/// camel/dog as `dualtile tile --lambda auto` found it on 2026-12-18: a fixed input, so that the golden
/// pictures below change only when the drawing does.
pub const CAMEL_DOG: &str = include_str!("fixtures/camel-dog-auto.json");

fn summary(name: &str, png: &[u8]) -> String {
    let (w, h, c) = census(png);
    let mut out = format!("{name}: {w}×{h}\n");
    for (colour, s) in c {
        writeln!(out, "  {colour}: {:.1}%", 100.0 * s).unwrap();
    }
    out
}

#[test]
fn camel_dog_previews_keep_their_recorded_colours() {
    let tiling = Tiling::from_json(CAMEL_DOG).unwrap();
    let (tiles, tones) = tiling.preview_tiles();
    let pairs = meeting_pairs(&tiling, &tiles);
    assert!(pairs.len() > 20 && pairs.iter().all(|&(p, q)| tones[p] != tones[q]));
    // Per-colour shares (each pixel under its nearest palette colour), not a hash: a changed outline width or
    // tone shows as a few tenths of a percent, and the snapshot says which colour moved.
    let text =
        summary("tiling.png", &tiling.png().unwrap()) + &summary("fidelity.png", &tiling.fidelity_png().unwrap());
    insta::assert_snapshot!("camel_dog_png_colours", text);
}
