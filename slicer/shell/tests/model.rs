//! A user's model end to end: a model file written here (OBJ or STL), read back, repaired, flattened, cut and
//! thickened; the written shell.stl read back and checked.
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

mod support;

use dualtile_mesh::{Mesh, Vec3, shapes};
use dualtile_shell::{
    Scale, ShellOptions, load_model, make_model_shell, map_model, model_param_options, parse_seam_direction,
};
use support::{check_written_stl, coarse, tiling};

fn icosphere(levels: usize) -> Mesh {
    let s = dualtile_fem::generate::icosphere(1.0, levels);
    Mesh::new(s.positions.into_iter().map(Vec3::from_array).collect(), s.triangles).unwrap()
}

/// A pebble: a three-axis ellipsoid (90 × 64 × 52 mm) with a broad bump on its upper +x side. No axis of
/// revolution, so no exact cylindrical map: it has to go through the seam and the flattening.
fn pebble(levels: usize) -> Mesh {
    let mut m = icosphere(levels);
    let bump = Vec3::new(1.0, 0.3, 0.8).normalize();
    for p in &mut m.vertices {
        let n = p.normalize();
        let r = 1.0 + 0.18 * (-(n - bump).length_squared() / 0.3).exp();
        *p = Vec3::new(45.0 * n.x, 32.0 * n.y, 26.0 * n.z) * r;
    }
    m
}

/// A saddle patch from a height field, 80 × 80 mm: an open disk.
fn saddle(n: usize) -> Mesh {
    shapes::grid(n, n, 80.0, 80.0, |x, y| {
        let (x, y) = (x - 40.0, y - 40.0);
        Vec3::new(x, y, (x * x - y * y) / 200.0)
    })
}

/// OBJ text written by hand, so the reader is tested on a file it did not write.
fn write_obj(mesh: &Mesh, path: &Path) {
    let mut text = String::from("# written by dualtile's model test\n");
    for v in &mesh.vertices {
        writeln!(text, "v {} {} {}", v.x, v.y, v.z).unwrap();
    }
    for t in &mesh.triangles {
        writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
    }
    std::fs::write(path, text).unwrap();
}

fn json(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("shell.json")).unwrap()).unwrap()
}

/// Whether the vertex furthest along `depth` is on the seam (a boundary vertex of the cut mesh).
fn on_seam(model: &dualtile_shell::ModelSurface, depth: impl Fn(Vec3) -> f64) -> bool {
    let m = &model.surface.mesh;
    let far = (0..m.vertices.len()).max_by(|&a, &b| depth(m.vertices[a]).total_cmp(&depth(m.vertices[b]))).unwrap();
    dualtile_shell::thicken::open_edges(m).iter().any(|&(a, _)| m.vertices[a as usize] == m.vertices[far])
}

#[test]
fn a_closed_pebble_read_from_obj_is_cut_along_its_bottom_seam_and_closed_again() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pebble.obj");
    write_obj(&pebble(3), &path);
    let (mesh, repair) = load_model(&path).unwrap();
    let model = map_model(&mesh, Some(repair), &model_param_options(), 1.2).unwrap();
    let s = &model.summary;
    assert!(s.closed && s.seam_edges > 0, "{s:?}");
    // The seam is the map's outline (its copies are the cut mesh's boundary) and starts at the bottom.
    let rim = dualtile_shell::thicken::open_edges(&model.surface.mesh);
    assert!(on_seam(&model, |p| -p.z), "the default seam starts at the bottom");
    let out = dir.path().join("out");
    let shell = make_model_shell(&model, &tiling(), &coarse(20)).unwrap();
    let r = &shell.report;
    assert!(r.tiles_cut >= 8, "{r:?}");
    shell.write(&out, 120).unwrap();
    check_written_stl(&out, 1.2, r.tiles_cut, 0);
    // No hole comes within a connector width of the seam (in the plane, where the seam is the map's outline).
    let options = coarse(20);
    let widths = vec![options.connector_width_mm; tiling().tiling_vertices.len()];
    let pattern = dualtile_shell::pattern::placed_pattern(&tiling(), &r.placement.unwrap(), &widths).unwrap();
    let mut cut_options = options.cut.clone();
    cut_options.margin_mm = options.connector_width_mm;
    cut_options.bridge_mm = options.connector_width_mm;
    cut_options.max_anisotropy = dualtile_shell::from_model::MODEL_MAX_ANISOTROPY;
    let cut = dualtile_shell::cut(&model.surface, &pattern.hollows, &cut_options).unwrap();
    assert!(
        cut.holes_cut > 0 && cut.holes_clipped + cut.holes_dropped_at_boundary > 0,
        "some holes meet the seam and are clipped there or dropped"
    );
    let uv = |v: u32| dualtile_geom::Point::from_array(model.surface.uv[v as usize]);
    for hole in &cut.holes_uv {
        for &(a, b) in &rim {
            for p in hole.points() {
                let (pa, pb) = (uv(a), uv(b));
                let d = pb - pa;
                let t = ((*p - pa).dot(d) / d.length_squared()).clamp(0.0, 1.0);
                let gap = p.distance(pa + d * t);
                assert!(gap >= 0.999 * options.connector_width_mm, "a hole point {gap} mm from the seam");
            }
        }
    }
    let report = json(&out);
    assert_eq!(report["model"]["closed"], true);
    assert!(report["model"]["parametrisation"]["angle_p95_deg"].as_f64().unwrap() >= 0.0);
    for key in ["area_ratio_min", "area_ratio_max", "angle_distortion_mean_deg"] {
        assert!(report["distortion_all_faces"][key].as_f64().unwrap().is_finite(), "{key}");
    }
    assert_eq!(report["tiles_cut"].as_u64().unwrap() as usize, r.tiles_cut);
    let uncut = report["uncut_area_fraction"].as_f64().unwrap();
    assert!(uncut <= 0.10, "{uncut} of the pebble is left uncut: {r:?}");
    assert!(report["tiles_left_solid_at_boundary"].as_u64().unwrap() <= report["tiles_left_solid"].as_u64().unwrap());
}

#[test]
fn the_seam_goes_on_the_side_asked_for() {
    let mut param = model_param_options();
    param.seam_direction = parse_seam_direction("+x").unwrap();
    let model = map_model(&pebble(2), None, &param, 1.2).unwrap();
    assert!(on_seam(&model, |p| p.x), "a +x seam starts at the +x end");
    assert!(!on_seam(&model, |p| -p.z), "and does not pass the bottom");
    assert!(model.surface.seams[0].contains("+x"), "{:?}", model.surface.seams);
}

#[test]
fn an_open_saddle_read_from_stl_keeps_its_rim_with_side_walls() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("saddle.stl");
    // Binary STL is a triangle soup: the reader and the repair have to weld it back into one surface.
    std::fs::write(&path, saddle(20).to_binary_stl()).unwrap();
    let (mesh, repair) = load_model(&path).unwrap();
    assert_eq!(repair.open_boundaries, 1, "{repair:?}");
    let model = map_model(&mesh, Some(repair), &model_param_options(), 1.2).unwrap();
    assert!(!model.summary.closed && model.summary.seam_edges == 0);
    assert!(model.surface.seams[0].starts_with("none"));
    let shell = make_model_shell(&model, &tiling(), &coarse(15)).unwrap();
    let r = &shell.report;
    assert!(r.tiles_cut >= 6, "{r:?}");
    let out = dir.path().join("out");
    shell.write(&out, 120).unwrap();
    check_written_stl(&out, 1.2, r.tiles_cut, 1);
    let report = json(&out);
    assert_eq!(report["model"]["closed"], false);
    assert!(mesh.vertices.len() < mesh.triangles.len(), "the soup was welded: {} vertices", mesh.vertices.len());
    // The saddle's flattening is nearly isometric (Gaussian curvature is small): little area distortion.
    let mean = report["distortion_all_faces"]["area_ratio_mean"].as_f64().unwrap();
    assert!((mean - 1.0).abs() < 0.1, "{mean}");
}

#[test]
fn a_torus_a_fin_and_a_speck_are_refused_with_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let err = map_model(&shapes::torus(30.0, 12.0, 24, 12), None, &model_param_options(), 1.2).unwrap_err().to_string();
    assert!(err.contains("genus 1") && err.contains("cannot flatten"), "{err}");

    let mut fin = pebble(1);
    fin.vertices.push(Vec3::new(0.0, 0.0, 90.0));
    let tip = (fin.vertices.len() - 1) as u32;
    let [a, b, _] = fin.triangles[0];
    fin.triangles.push([a, b, tip]);
    let path = dir.path().join("fin.obj");
    write_obj(&fin, &path);
    let err = load_model(&path).unwrap_err().to_string();
    assert!(err.contains("fin.obj") && err.contains("non-manifold"), "{err}");

    // 90 mm written in metres is repaired (scaled by 1000) and then maps; 90 nm stays too small even then.
    let metres = pebble(2).scaled(Vec3::splat(1e-3));
    let path = dir.path().join("metres.obj");
    write_obj(&metres, &path);
    let (mesh, repair) = load_model(&path).unwrap();
    assert_eq!(repair.unit_scale, 1000.0);
    assert!(map_model(&mesh, Some(repair), &model_param_options(), 1.2).is_ok());
    let speck = pebble(2).scaled(Vec3::splat(1e-6));
    let path = dir.path().join("speck.obj");
    write_obj(&speck, &path);
    let (mesh, repair) = load_model(&path).unwrap();
    let err = map_model(&mesh, Some(repair), &model_param_options(), 1.2).unwrap_err().to_string();
    assert!(err.contains("mm across after scaling it by 1000") && err.contains("at least 12 mm"), "{err}");
}

/// The full-size case: a 20k-face pebble, 150 tiles at the default 2 mm re-mesh. Prints the figures.
#[test]
#[ignore = "heavy: run in release by .ci/run"]
fn a_20k_face_pebble_with_150_tiles() {
    let mesh = pebble(5);
    assert!(mesh.triangles.len() >= 20_000);
    let started = Instant::now();
    let model = map_model(&mesh, None, &model_param_options(), 1.2).unwrap();
    let mapped = started.elapsed().as_secs_f64();
    let mut options = ShellOptions::default();
    options.scale = Scale::Tiles(150);
    options.connector_width_mm = 1.5;
    let started = Instant::now();
    let shell = make_model_shell(&model, &tiling(), &options).unwrap();
    let cut = started.elapsed().as_secs_f64();
    let dir = tempfile::tempdir().unwrap();
    shell.write(dir.path(), 200).unwrap();
    // PEBBLE_OUT=docs/pebble keeps the files (the README's render comes from here).
    if let Some(keep) = std::env::var_os("PEBBLE_OUT") {
        shell.write(Path::new(&keep), 400).unwrap();
    }
    let r = &shell.report;
    let thinnest = check_written_stl(dir.path(), 1.2, r.tiles_cut, 0);
    println!(
        "pebble {} faces: parametrise {mapped:.2} s, cut + thicken {cut:.2} s; {} tiles cut, {} left solid ({} at the \
         seam), {} clipped, uncut {:.3} of the area, {:.1} cm³, thinnest wall {thinnest:.3} mm",
        mesh.triangles.len(),
        r.tiles_cut,
        r.tiles_left_solid,
        r.tiles_left_solid_at_boundary,
        r.tiles_clipped,
        r.uncut_area_fraction,
        r.volume_cm3
    );
    assert!(r.tiles_cut >= 100, "{r:?}");
    assert!(r.uncut_area_fraction <= 0.10, "{r:?}");
}
