//! pattern.png and panel.png show every tile: hollow islands that met at a
//! tiling vertex get different sands, and the pictures keep their recorded
//! colours (golden summaries, updated on purpose when the drawing changes).
use std::fmt::Write as _;

use dualtile_geom::{Point, Polygon};
use dualtile_pattern::{Outline, PanelOptions, PatternOptions, fabricate, panel};
use dualtile_tiling::tones::png_palette_census;
use dualtile_tiling::{TileKind, Tiling};

/// camel/dog as `dualtile tile --lambda auto` found it (the tiling crate's golden input).
const CAMEL_DOG: &str = include_str!("../../tiling/tests/fixtures/camel-dog-auto.json");

fn camel_dog() -> Tiling {
    Tiling::from_json(CAMEL_DOG).unwrap()
}

fn summary(name: &str, png: &[u8]) -> String {
    let (width, height, census) = png_palette_census(png).expect("the preview is a PNG");
    let mut out = format!("{name}: {width}×{height}\n");
    for (colour, s) in census {
        writeln!(out, "  {colour}: {:.1}%", 100.0 * s).unwrap();
    }
    out
}

/// The hollow tile (a lattice copy of one of the period's) that holds `island`, by a point inside it.
fn tile_of(island: &Polygon, hollows: &[Polygon]) -> Option<usize> {
    let inside = island.points().iter().map(|&p| (p + island.centroid()) * 0.5).find(|&p| island.contains(p))?;
    hollows.iter().position(|h| h.contains(inside))
}

#[test]
fn islands_whose_hollow_tiles_met_at_a_vertex_get_different_sands() {
    let tiling = camel_dog();
    let pattern = fabricate(&tiling, &PatternOptions::default()).unwrap();
    let view = pattern.preview_view();
    let islands = pattern.hollows_within(view);
    let tones = pattern.island_tones(&islands, view);
    // Which islands should differ, from the tiling alone: their hollow tiles share a tiling vertex.
    let hollows: Vec<Polygon> =
        tiling.patch(-4..=4).into_iter().filter(|(k, _)| *k == TileKind::Hollow).map(|(_, p)| p).collect();
    let [a, b] = tiling.lattice();
    let vertices: Vec<Point> = (-5..=5)
        .flat_map(|i| (-5..=5).map(move |j| a * f64::from(i) + b * f64::from(j)))
        .flat_map(|o| tiling.tiling_vertices.iter().map(move |&[x, y]| Point::new(x, y) + o))
        .collect();
    let owner: Vec<Option<usize>> = islands.iter().map(|i| tile_of(i, &hollows)).collect();
    assert!(owner.iter().all(Option::is_some), "every island lies in a hollow tile");
    let mut checked = 0;
    for p in 0..islands.len() {
        for q in p + 1..islands.len() {
            let (tp, tq) = (&hollows[owner[p].unwrap()], &hollows[owner[q].unwrap()]);
            let meet = vertices.iter().any(|&v| tp.boundary_distance(v) < 1e-6 && tq.boundary_distance(v) < 1e-6);
            if meet {
                assert_ne!(tones[p], tones[q], "islands {p} and {q} met at a vertex and share a sand");
                checked += 1;
            }
        }
    }
    assert!(checked >= 8, "only {checked} meeting islands in the preview");
}

#[test]
fn pattern_and_panel_previews_keep_their_recorded_colours() {
    let mut options = PatternOptions::default();
    options.scale = 0.5;
    let pattern = fabricate(&camel_dog(), &options).unwrap();
    let view = pattern.preview_view();
    let made = panel(&pattern, &PanelOptions::sized(Outline::Rect, 150.0, 100.0)).unwrap();
    assert!(!made.solid_tiles.is_empty(), "the panel keeps its solid tiles for the previews");
    let text = summary("pattern.png", &pattern.png(view).unwrap()) + &summary("panel.png", &made.png().unwrap());
    insta::assert_snapshot!("camel_dog_pattern_panel_colours", text);
    // Every hole is outlined and in a sand; the SVG says the same in text.
    let svg = made.svg();
    assert!(svg.matches("stroke=\"#141e24\"").count() >= made.holes.len());
    assert!(svg.contains("#f6e2b8") && svg.contains("#dcb06e"), "both sands in panel.svg");
}
