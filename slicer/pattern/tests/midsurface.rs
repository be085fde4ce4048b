//! Panel::mid_surface(): the FEM stage's view of a flat panel, checked
//! against the panel itself and by the FEM stage's own reader.
mod common;

use common::tiling;
use dualtile_pattern::{Outline, PanelOptions, PatternOptions, fabricate, panel};
use dualtile_tiling::Rule;

#[test]
fn a_panels_mid_surface_covers_its_solid_at_half_thickness_with_its_connectors() {
    let pattern = fabricate(&tiling("swan", "lily", Rule::Flip1), &PatternOptions::with_width(1.5)).unwrap();
    let p = panel(&pattern, &PanelOptions::sized(Outline::Rect, 260.0, 200.0)).unwrap();
    let mid = p.mid_surface();
    let s = &mid.surface;
    let half = p.thickness_mm / 2.0;
    assert!(s.positions.iter().all(|v| (v[2] - half).abs() < 1e-12));
    // Counter-clockwise from +z and covering exactly the solid (holes left open).
    let mut area = 0.0;
    for t in &s.triangles {
        let [a, b, c] = t.map(|i| s.positions[i as usize]);
        let signed = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
        assert!(signed > 0.0, "triangle {t:?} is not counter-clockwise from +z");
        area += signed;
    }
    let solid = p.solid.area();
    assert!((area - solid).abs() < 1e-6 * solid, "mid-surface {area} mm² vs solid {solid} mm²");
    assert_eq!(mid.thickness_mm, vec![p.thickness_mm; s.positions.len()]);
    assert!(!mid.connectors.is_empty(), "a 260 × 200 mm swan/lily panel has connectors");
    for c in &mid.connectors {
        assert!(p.solid.contains(dualtile_geom::Point::new(c[0], c[1])), "{c:?} is not on the solid");
        assert_eq!(c[2], half);
    }
    // The FEM stage's reader accepts it as written.
    let back = dualtile_mesh::MidSurface::from_json(&mid.to_json()).unwrap();
    assert_eq!(back.surface.triangles.len(), s.triangles.len());
}
