//! preview.png shows each tile of the two pieces in its kind's two tones.
use std::fmt::Write as _;

mod common;

use dualtile_laser::LaserOptions;
use dualtile_tiling::TileKind;
use dualtile_tiling::tones::png_palette_census;

#[test]
fn the_preview_draws_every_tile_on_its_piece_in_two_tones() {
    let tiling = common::tiling("camel-dog");
    let options = LaserOptions::default().with_scale(0.4).with_sheet(240.0, 180.0);
    let job = common::plan(&tiling, "plywood-3mm", &options).expect("plans");
    // The tiles the preview draws are the tiling as laser.json places it, found here independently.
    let report: serde_json::Value = serde_json::from_str(&job.report().to_json()).unwrap();
    let (placed, _) = common::placed_tiles(&tiling, common::placement(&report), 240.0, 180.0);
    assert_eq!(job.tiles.len(), placed.len());
    for (kind, tile) in &placed {
        let c = tile.centroid();
        let same = job.tiles.iter().any(|(k, t)| k == kind && t.centroid().distance(c) < 1e-6);
        assert!(same, "{kind:?} tile at {c} is not drawn");
    }
    let png = job.preview_png().unwrap();
    let (width, height, census) = png_palette_census(&png).expect("the preview is a PNG");
    let share = |name: &str| census.iter().find(|(n, _)| *n == name).unwrap().1;
    for tone in ["solid tone 0", "solid tone 1", "hollow tone 0", "hollow tone 1"] {
        assert!(share(tone) > 0.03, "{tone} covers only {:.3}: {census:?}", share(tone));
    }
    assert!(share("outline") > 0.005, "the cuts are outlined: {census:?}");
    let mut text = format!("preview.png: {width}×{height}\n");
    for (colour, s) in &census {
        writeln!(text, "  {colour}: {:.1}%", 100.0 * s).unwrap();
    }
    insta::assert_snapshot!("camel_dog_preview_colours", text);
    assert!(job.tiles.iter().any(|(k, _)| *k == TileKind::Hollow));
}
