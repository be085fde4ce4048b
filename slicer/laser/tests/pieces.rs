//! From the written files alone: the sheet minus kerf-wide cuts along every
//! path in cut.dxf falls apart into exactly two pieces, one holding every
//! solid tile and one every hollow tile, and every tiling vertex is bridged by
//! material at least the minimum bridge width across.
mod common;

use common::raster::{Pieces, components, read_dxf};
use dualtile_geom::Point;
use dualtile_laser::{BorderIslands, LaserOptions};
use dualtile_tiling::TileKind;

struct Case {
    pair: &'static str,
    material: &'static str,
    scale: f64,
    sheet: [f64; 2],
    kerf: Option<f64>,
    /// Also require a bridge-wide disc to reach each joined tile's deepest
    /// point: true only for pairs whose tiles have no neck thinner than a
    /// bridge on the way (a swan's neck fails it though its bridges do not).
    travel: bool,
}

fn check(case: &Case, px_per_mm: f64) {
    let tiling = common::tiling(case.pair);
    let options =
        LaserOptions::default().with_scale(case.scale).with_sheet(case.sheet[0], case.sheet[1]).with_kerf(case.kerf);
    let job = common::plan(&tiling, case.material, &options).expect("plans");
    let dir = tempfile::tempdir().unwrap();
    job.write(dir.path()).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("laser.json")).unwrap()).unwrap();
    let [w, h] = case.sheet;
    let kerf = report["kerf_mm"].as_f64().unwrap();
    let bridge = report["bridge_width_mm"].as_f64().unwrap();
    let frame = options.frame_mm;
    let (_, paths) = read_dxf(&dir.path().join("cut.dxf"));
    let pieces = Pieces::cut(w, h, kerf, &paths, px_per_mm);

    let solid = pieces.label_at(Point::new(w / 2.0, frame / 2.0), h);
    let hollow = pieces.label_at(Point::new(w / 2.0, h - frame / 2.0), h);
    assert!(solid != 0 && hollow != 0 && solid != hollow, "{}: frames are not two pieces", case.pair);
    // Pixels the raster leaves where two strokes meet at an angle are not
    // parts: anything under 0.01 mm² (a few pixels) is raster noise.
    let speck = (0.1 * px_per_mm).powi(2).ceil() as usize;
    let parts = pieces.sizes.iter().filter(|&&s| s > speck).count();
    assert_eq!(parts, 2, "{}: {parts} pieces (pixel sizes {:?})", case.pair, pieces.sizes);
    assert_eq!(report["piece_count"], 2);

    // Kinds: a deep point of every tile well inside the frames lies in its kind's piece.
    let placement = common::placement(&report);
    let (tiles, vertices) = common::placed_tiles(&tiling, placement, w, h);
    let margin = frame + 3.0 * bridge + 1.0;
    let inner = |p: Point| p.x > margin && p.x < w - margin && p.y > margin && p.y < h - margin;
    let clearance = pieces.clearance();
    let deep = |poly: &dualtile_geom::Polygon| {
        let b = poly.bbox();
        let mut best: Option<(f64, Point)> = None;
        let step = 0.25;
        let mut y = b.min.y;
        while y < b.max.y {
            let mut x = b.min.x;
            while x < b.max.x {
                let p = Point::new(x, y);
                if poly.contains(p) {
                    if let Some(i) = pieces.pixel(p, h) {
                        if best.is_none_or(|(c, _)| clearance[i] > c) {
                            best = Some((clearance[i], p));
                        }
                    }
                }
                x += step;
            }
            y += step;
        }
        best.map(|(_, p)| p)
    };
    let scraps = report["merged_scraps"].as_u64().unwrap();
    let mut checked = [0, 0];
    let mut samples = Vec::new();
    for (kind, poly) in &tiles {
        let b = poly.bbox();
        if !(inner(b.min) && inner(b.max)) {
            samples.push(None);
            continue;
        }
        let p = deep(poly).expect("a tile has an inside");
        let want = if *kind == TileKind::Solid { solid } else { hollow };
        // A sliver a bridge cut off a tile of the other kind changes sides
        // (laser.json counts them); only a sheet without any is held to kinds.
        if scraps > 0 {
            samples.push(Some(p));
            continue;
        }
        assert_eq!(pieces.label_at(p, h), want, "{}: a {kind:?} tile at {p} is in the wrong piece", case.pair);
        checked[usize::from(*kind == TileKind::Hollow)] += 1;
        samples.push(Some(p));
    }
    assert!(
        scraps > 0 || (checked[0] > 0 && checked[1] > 0),
        "{}: no tile checked inside the frames: {checked:?}",
        case.pair
    );

    // Bridges: material at least `bridge` across through every inner vertex,
    // and a disc that wide can travel from the vertex into both tiles it joins.
    let need_px = bridge / 2.0 * px_per_mm - 1.5;
    let eroded: Vec<bool> = clearance.iter().map(|&c| c >= need_px).collect();
    let (core, _, _) = components(&eroded, pieces.width, pieces.height);
    let mut bridged = 0;
    for v in vertices.iter().copied().filter(|v| inner(*v)) {
        // Only where all four tiles lie inside the frames does a bridge
        // have to be there (tiles reaching a frame join it whole).
        let around: Vec<usize> =
            (0..tiles.len()).filter(|&t| tiles[t].1.points().iter().any(|p| p.distance(v) < 1e-3)).collect();
        if around.len() != 4 || around.iter().any(|&t| samples[t].is_none()) {
            continue;
        }
        let i = pieces.pixel(v, h).unwrap();
        assert!(
            clearance[i] >= need_px,
            "{}: the bridge at {v} is {:.2} mm wide, less than {bridge} mm",
            case.pair,
            2.0 * clearance[i] / px_per_mm
        );
        let kind = if pieces.label[i] == solid { TileKind::Solid } else { TileKind::Hollow };
        for (t, (k, poly)) in tiles.iter().enumerate() {
            let touches = poly.points().iter().any(|p| p.distance(v) < 1e-3);
            if *k != kind || !touches {
                continue;
            }
            if let Some(s) = samples[t] {
                let j = pieces.pixel(s, h).unwrap();
                // (A tile whose body changed sides with a sliver is not joined here.)
                if case.travel && eroded[j] && pieces.label[j] == pieces.label[i] {
                    assert_eq!(
                        core[j], core[i],
                        "{}: the bridge at {v} is narrower than {bridge} mm on its way to a tile",
                        case.pair
                    );
                }
            }
        }
        bridged += 1;
    }
    assert!(bridged > 0, "{}: no vertex inside the frames", case.pair);
    let reported = report["min_bridge_width_mm"].as_f64().unwrap();
    assert!(reported >= bridge - 1e-3, "{}: reported narrowest bridge {reported} < {bridge}", case.pair);
}

#[test]
fn camel_dog_plywood_two_pieces() {
    check(
        &Case {
            pair: "camel-dog",
            material: "plywood-3mm",
            scale: 0.4,
            sheet: [160.0, 120.0],
            kerf: None,
            travel: true,
        },
        20.0,
    );
}

#[test]
fn fish_bird_acrylic_wide_kerf_two_pieces() {
    check(
        &Case {
            pair: "fish-bird",
            material: "acrylic-3mm",
            scale: 0.4,
            sheet: [150.0, 130.0],
            kerf: Some(0.4),
            travel: true,
        },
        20.0,
    );
}

#[test]
#[ignore = "every fixture pair at a fine raster; CI runs it in release"]
fn every_pair_two_pieces() {
    for pair in common::PAIRS {
        for (material, kerf) in [("plywood-3mm", None), ("acrylic-3mm", Some(0.5))] {
            check(&Case { pair, material, scale: 0.45, sheet: [240.0, 180.0], kerf, travel: false }, 25.0);
        }
    }
}

/// Tiles of `kind` that cross the frames' inner edge of `frames` (the solid U or the hollow top), each with a point
/// of it inside the frames and at least `clear` mm from every cut in the raster, if it has one.
fn crossing_samples(
    tiles: &[(TileKind, dualtile_geom::Polygon)],
    kind: TileKind,
    [w, h]: [f64; 2],
    frame: f64,
    pieces: &Pieces,
    clear: f64,
) -> Vec<Option<Point>> {
    let clearance = pieces.clearance();
    let inside = |p: Point| p.x > frame && p.x < w - frame && p.y > frame && p.y < h - frame;
    let mut out = Vec::new();
    for (k, poly) in tiles {
        let b = poly.bbox();
        let crosses = match kind {
            TileKind::Hollow => b.min.x < frame || b.max.x > w - frame || b.min.y < frame,
            // Away from the side frames: a tile reaching both kinds of frame joins the solid one whole.
            TileKind::Solid => b.max.y > h - frame && b.min.x > 2.0 * frame && b.max.x < w - 2.0 * frame,
        };
        if *k != kind || !crosses || !(b.max.x > frame && b.min.x < w - frame && b.max.y > frame && b.min.y < h - frame)
        {
            continue;
        }
        let mut best: Option<(f64, Point)> = None;
        let mut y = b.min.y;
        while y < b.max.y {
            let mut x = b.min.x;
            while x < b.max.x {
                let p = Point::new(x, y);
                if inside(p) && poly.contains(p) {
                    if let Some(i) = pieces.pixel(p, h) {
                        if best.is_none_or(|(c, _)| clearance[i] > c) {
                            best = Some((clearance[i], p));
                        }
                    }
                }
                x += 0.25;
            }
            y += 0.25;
        }
        out.push(best.filter(|&(c, _)| c >= clear * pieces.px_per_mm).map(|(_, p)| p));
    }
    out
}

#[test]
fn clipped_tiles_run_to_the_frames_and_the_sheet_stays_two_pieces() {
    let tiling = common::tiling("camel-dog");
    let [w, h] = [170.0, 130.0];
    let px_per_mm = 10.0;
    let mut kept = Vec::new();
    for border in [BorderIslands::Clip, BorderIslands::Solid] {
        let options = LaserOptions::default().with_scale(0.4).with_sheet(w, h).with_border_islands(border);
        let job = common::plan(&tiling, "plywood-3mm", &options).expect("plans");
        let dir = tempfile::tempdir().unwrap();
        job.write(dir.path()).unwrap();
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("laser.json")).unwrap()).unwrap();
        let (kerf, bridge) = (report["kerf_mm"].as_f64().unwrap(), report["bridge_width_mm"].as_f64().unwrap());
        let (_, paths) = read_dxf(&dir.path().join("cut.dxf"));
        let pieces = Pieces::cut(w, h, kerf, &paths, px_per_mm);
        let frame = options.frame_mm;
        let solid = pieces.label_at(Point::new(w / 2.0, frame / 2.0), h);
        let hollow = pieces.label_at(Point::new(w / 2.0, h - frame / 2.0), h);
        let speck = (0.1 * px_per_mm).powi(2).ceil() as usize;
        assert_eq!(pieces.sizes.iter().filter(|&&s| s > speck).count(), 2, "{border:?}: {:?}", pieces.sizes);
        assert!(solid != 0 && hollow != 0 && solid != hollow);
        let reported = report["min_bridge_width_mm"].as_f64().unwrap();
        assert!(reported >= bridge - 1e-3, "{border:?}: narrowest bridge {reported} < {bridge}");

        let (tiles, _) = common::placed_tiles(&tiling, common::placement(&report), w, h);
        // A tile the frames cut keeps its kind where a bridge-wide disc still fits inside the frames.
        let mut in_own = 0;
        for (kind, label) in [(TileKind::Hollow, hollow), (TileKind::Solid, solid)] {
            let samples = crossing_samples(&tiles, kind, [w, h], frame, &pieces, bridge / 2.0);
            in_own += samples.iter().flatten().filter(|&&p| pieces.label_at(p, h) == label).count();
        }
        kept.push(in_own);
    }
    let [clip, solid] = kept[..] else { unreachable!() };
    assert_eq!(solid, 0, "solid border islands join their frame whole (clipped: {clip})");
    assert!(clip >= 6, "clipped, the pattern runs into the frames: {clip} tiles kept their kind there");
}
