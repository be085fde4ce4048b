//! 3MF packages written by another program, read back.
use dualtile_mesh::Mesh;

/// `fixtures/prusaslicer-box.3mf`: a 20 × 10 × 5 mm box exported by
/// PrusaSlicer 2.5.0 with `prusa-slicer --export-3mf --rotate 90 --scale 2
/// --center 100,50`. PrusaSlicer bakes rotation and scale into the vertices,
/// centred on the object, and puts the placement in the build item's transform
/// (`1 0 0 0 1 0 0 0 1 100 50 5`): ignoring it would leave the box at the origin.
#[test]
fn prusaslicer_export_lands_where_prusaslicer_put_it() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/prusaslicer-box.3mf");
    let mesh = Mesh::read(&path).unwrap();
    let b = mesh.bounds().unwrap();
    let expect = |got: f64, want: f64| assert!((got - want).abs() < 1e-4, "{got} vs {want}");
    expect(b.min.x, 90.0);
    expect(b.max.x, 110.0);
    expect(b.min.y, 30.0);
    expect(b.max.y, 70.0);
    expect(b.min.z, 0.0);
    expect(b.max.z, 10.0);
    expect(mesh.volume(), 40.0 * 20.0 * 10.0);
    assert!(mesh.topology().is_closed_manifold());
}
