//! Over several library pairs, sheets, scales and kerfs: always exactly two
//! pieces, the right kinds in each, every bridge at least the minimum width.
mod common;

use dualtile_geom::Point;
use dualtile_laser::{LaserError, LaserOptions};
use dualtile_tiling::TileKind;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]
    #[test]
    fn always_two_pieces(
        pair in 0..common::PAIRS.len(),
        scale in 0.4..0.7f64,
        kerf in 0.0..0.5f64,
        w in 150.0..300.0f64,
        h in 120.0..200.0f64,
        acrylic in any::<bool>(),
    ) {
        let tiling = common::tiling(common::PAIRS[pair]);
        let material = if acrylic { "acrylic-3mm" } else { "plywood-3mm" };
        let options = LaserOptions::default().with_scale(scale).with_sheet(w, h).with_kerf(Some(kerf));
        let job = match common::plan(&tiling, material, &options) {
            Err(LaserError::SheetTooSmall { .. }) => return Ok(()),
            other => other.unwrap(),
        };
        prop_assert_eq!(job.solid_piece.parts.len(), 1);
        prop_assert_eq!(job.hollow_piece.parts.len(), 1);
        prop_assert!(job.bridges.iter().all(|b| b.width_mm >= job.bridge_width_mm - 1e-6),
            "narrowest {:?}", job.min_bridge_width_mm());
        // Every tile well inside the frames sits in the piece of its kind,
        // unless a bridge cut a sliver off a tile of the other kind: that
        // sliver then joins the neighbouring piece, and the report says so.
        if job.merged_scraps > 0 {
            return Ok(());
        }
        let margin = options.frame_mm + 3.0 * job.bridge_width_mm + 1.0;
        let [a, b] = tiling.lattice();
        let mut seen = [0, 0];
        for i in -30..=30 {
            for j in -30..=30 {
                for (kind, poly) in tiling.period_polygons() {
                    let placed = poly.translated(a * f64::from(i) + b * f64::from(j)).transformed(job.placement);
                    let bb = placed.bbox();
                    if bb.min.x < margin || bb.min.y < margin || bb.max.x > w - margin || bb.max.y > h - margin {
                        continue;
                    }
                    // A point inside the tile, away from its corners: its vertex-free centre of mass if inside.
                    let c = placed.centroid();
                    if !placed.contains(c) { continue; }
                    let p = Point::new(c.x, c.y);
                    let in_solid = job.solid_piece.contains(p);
                    let in_hollow = job.hollow_piece.contains(p);
                    match kind {
                        TileKind::Solid => prop_assert!(in_solid && !in_hollow),
                        TileKind::Hollow => prop_assert!(in_hollow && !in_solid),
                    }
                    seen[usize::from(kind == TileKind::Hollow)] += 1;
                }
            }
        }
        prop_assert!(seen[0] + seen[1] > 0);
    }
}
