//! The thickening loop on a deliberately weak design: a strip whose tiles meet at a thin connector.
use dualtile_fem::enhance::Phase;
use dualtile_fem::generate::NeckedStrip;
use dualtile_fem::{Design, Elastic, EnhanceOptions, LoadCase, Stop, enhance};

fn weak_strip() -> NeckedStrip {
    NeckedStrip { nx: 32, ny: 6, ..NeckedStrip::default() }
}

#[test]
fn loop_brings_a_weak_connector_below_yield_and_stays_watertight() {
    let design = weak_strip();
    let case = LoadCase::parse(&["x<=0"], &["force=0,0,-0.6@x>=92"]).unwrap();
    let m = Elastic::pla();
    let out = enhance(&design, &case, &m, &EnhanceOptions::default()).unwrap();
    for it in &out.iterations {
        eprintln!(
            "{:>2} {:?} changed {:>3} volume {:8.1} mm³ max vM {:7.2} MPa at {:?}",
            it.index, it.phase, it.changed, it.volume_mm3, it.max_von_mises_mpa, it.max_von_mises_at
        );
    }
    let first = &out.iterations[0];
    let last = out.iterations.last().unwrap();
    assert!(
        first.max_von_mises_mpa > 2.0 * m.yield_strength_mpa,
        "the design must start weak: {}",
        first.max_von_mises_mpa
    );
    assert_eq!(out.stop, Stop::BelowLimit, "{}", out.stop);
    assert!(last.max_von_mises_mpa <= m.yield_strength_mpa);
    assert!(out.analysis.report.passes);
    // Connectors first, up to 1 % of the diagonal, then the wall.
    // The bound is 1 % of the model's diagonal as first built.
    let bound = 0.01 * design.build(&design.initial()).unwrap().mesh.bbox_diagonal();
    assert!(out.params.connector_width_mm[0] <= bound + 1e-12);
    assert!((out.params.connector_width_mm[0] - bound).abs() < 1e-9, "connector widened to the bound first");
    let phases: Vec<_> = out.iterations.iter().map(|i| i.phase).collect();
    let first_thick = phases.iter().position(|p| *p == Phase::Thickness).unwrap();
    assert!(phases[1..first_thick].iter().all(|p| *p == Phase::Connectors));
    // Local: far from the connector the wall keeps its thickness, and the volume grows far less than a uniform
    // thickening to the same peak would.
    let t = &out.params.thickness_mm;
    let verts = design.vertex_positions();
    let peak = t.iter().copied().fold(0.0, f64::max);
    for (v, p) in verts.iter().enumerate() {
        if (p[0] - 50.0).abs() > 30.0 {
            assert_eq!(t[v], design.thickness, "vertex at {p:?} should keep its wall");
        }
    }
    let uniform = first.volume_mm3 * peak / design.thickness;
    assert!(last.volume_mm3 < 0.5 * uniform, "volume {} vs uniform {}", last.volume_mm3, uniform);
    out.built.mesh.check_watertight().unwrap();
}

#[test]
fn loop_says_when_it_cannot_reach_the_limit() {
    let design = weak_strip();
    let case = LoadCase::parse(&["x<=0"], &["force=0,0,-500@x>=92"]).unwrap();
    let mut o = EnhanceOptions::default();
    o.max_iterations = 4;
    let out = enhance(&design, &case, &Elastic::pla(), &o).unwrap();
    assert_eq!(out.stop, Stop::IterationLimit);
    assert_eq!(out.iterations.len(), 4);
    assert!(out.stop.to_string().contains("iteration limit"));
    o.max_iterations = 60;
    o.max_thickness_factor = 1.5;
    o.thickness_growth = 1.5;
    let out = enhance(&design, &case, &Elastic::pla(), &o).unwrap();
    assert_eq!(out.stop, Stop::BoundReached, "{}", out.stop);
    assert!(out.params.thickness_mm.iter().all(|&t| t <= 1.5 * design.thickness + 1e-12));
}
