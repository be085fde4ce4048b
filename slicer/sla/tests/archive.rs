//! Opens written `.sl1` archives the way a third-party reader would (zip +
//! PNG decoders, the ini keys, PrusaSlicer's display rules re-derived here
//! from `prusaslicer.ini`) and checks them against the meshes.
use std::collections::BTreeMap;
use std::io::{Cursor, Read};

use dualtile_geom::Point;
use dualtile_mesh::{Mesh, Vec3, shapes};
use dualtile_profiles::{DisplayOrientation, ProfileSet, Resin, SlaPrinter};
use dualtile_sla::archive::{ArchiveMeta, write_sl1};
use dualtile_sla::{SlaError, SlaOptions, SlaPlan, plan, render};

/// The shipped SL1S with a 32 × 40 mm window of its display (same pixel
/// size, orientation and mirroring) and 0.1 mm layers, so tests stay fast.
fn small_printer() -> SlaPrinter {
    let set = ProfileSet::builtin().unwrap();
    let mut p = set.sla_printer("prusa-sl1s").unwrap().clone();
    let px = p.display.pixel_size_x_mm();
    p.display.pixels_x = 640;
    p.display.pixels_y = 800;
    p.display.width_mm = px * 640.0;
    p.display.height_mm = px * 800.0;
    p.layers.layer_height_mm = 0.1;
    p.supports.elevation_mm = 3.0;
    p
}

fn resin() -> Resin {
    let set = ProfileSet::builtin().unwrap();
    match &set.material("standard-resin").unwrap().profile {
        dualtile_profiles::Material::Resin(r) => r.clone(),
        other => panic!("standard-resin is a {}", other.kind()),
    }
}

struct Opened {
    config: BTreeMap<String, String>,
    slicer: BTreeMap<String, String>,
    layers: Vec<Layer>,
    names: Vec<String>,
}

struct Layer {
    width: u32,
    height: u32,
    pixels: Vec<u8>,
}

impl Layer {
    fn lit(&self) -> f64 {
        self.pixels.iter().map(|&g| f64::from(g)).sum::<f64>() / 255.0
    }
}

fn parse_ini(text: &str) -> BTreeMap<String, String> {
    text.lines().filter_map(|l| l.split_once(" = ")).map(|(k, v)| (k.trim().to_owned(), v.trim().to_owned())).collect()
}

fn open(bytes: &[u8]) -> Opened {
    let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).expect("a zip");
    let mut read = |name: &str| {
        let mut s = Vec::new();
        zip.by_name(name).unwrap_or_else(|_| panic!("{name} missing")).read_to_end(&mut s).unwrap();
        s
    };
    let config = parse_ini(&String::from_utf8(read("config.ini")).unwrap());
    let slicer = parse_ini(&String::from_utf8(read("prusaslicer.ini")).unwrap());
    for thumb in ["thumbnail/thumbnail400x400.png", "thumbnail/thumbnail800x480.png"] {
        let png = read(thumb);
        let info = png::Decoder::new(Cursor::new(png)).read_info().unwrap().info().clone();
        assert!(
            thumb.contains(&format!("{}x{}", info.width, info.height)),
            "{thumb} is {}x{}",
            info.width,
            info.height
        );
    }
    let job = config["jobDir"].clone();
    let mut names: Vec<String> = zip
        .file_names()
        .filter(|n| n.to_ascii_lowercase().ends_with(".png") && !n.starts_with("thumbnail/"))
        .map(str::to_owned)
        .collect();
    names.sort();
    let layers = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            assert_eq!(name, &format!("{job}{i:05}.png"), "layer images are numbered from 0 without gaps");
            let png = {
                let mut s = Vec::new();
                zip.by_name(name).unwrap().read_to_end(&mut s).unwrap();
                s
            };
            let mut reader = png::Decoder::new(Cursor::new(png)).read_info().unwrap();
            let mut buf = vec![0; reader.output_buffer_size().unwrap()];
            let info = reader.next_frame(&mut buf).unwrap();
            assert_eq!((info.color_type, info.bit_depth), (png::ColorType::Grayscale, png::BitDepth::Eight));
            buf.truncate(info.buffer_size());
            Layer { width: info.width, height: info.height, pixels: buf }
        })
        .collect();
    Opened { config, slicer, layers, names }
}

fn sl1(mesh: &Mesh, printer: &SlaPrinter, options: &SlaOptions) -> (SlaPlan, Vec<u8>) {
    let plan = plan(mesh, printer, options).expect("plans");
    let layers = render(&plan).unwrap();
    let mut out = Cursor::new(Vec::new());
    let meta = ArchiveMeta::new("part", "small-sl1s", "standard-resin").with_timestamp("2026-12-12 at 16:00:00 UTC");
    write_sl1(&mut out, &plan, &layers, printer, &resin(), &meta).unwrap();
    (plan, out.into_inner())
}

/// The exact area of a closed mesh cut at z: ½ Σ p × q over each crossing
/// triangle's segment, oriented by the triangle (no chaining, no booleans).
fn exact_section_area(mesh: &Mesh, z: f64) -> f64 {
    let mut twice = 0.0;
    for [a, b, c] in mesh.corners() {
        let v = [a, b, c];
        for k in 0..3 {
            let (p, q, r) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
            let up = |u: Vec3| u.z >= z;
            if up(p) != up(q) && up(p) != up(r) {
                let cut = |s: Vec3, e: Vec3| {
                    let t = (z - s.z) / (e.z - s.z);
                    Point::new(s.x + t * (e.x - s.x), s.y + t * (e.y - s.y))
                };
                let (from, to) = if up(p) { (cut(p, q), cut(r, p)) } else { (cut(r, p), cut(p, q)) };
                twice += from.perp_dot(to);
            }
        }
    }
    twice / 2.0
}

/// Pixel area from the archive's own keys.
fn pixel_area(o: &Opened) -> f64 {
    let f = |k: &str| o.slicer[k].parse::<f64>().unwrap();
    f("display_width") / f("display_pixels_x") * f("display_height") / f("display_pixels_y")
}

fn check_common(o: &Opened, printer: &SlaPrinter, plan: &SlaPlan) {
    for key in [
        "action",
        "jobDir",
        "expTime",
        "expTimeFirst",
        "numFade",
        "numSlow",
        "numFast",
        "layerHeight",
        "printerModel",
        "printProfile",
        "materialName",
        "printTime",
        "usedMaterial",
        "fileCreationTimestamp",
    ] {
        assert!(o.config.contains_key(key), "config.ini lacks {key}");
    }
    let n: usize = o.config["numSlow"].parse::<usize>().unwrap() + o.config["numFast"].parse::<usize>().unwrap();
    assert_eq!(n, o.layers.len(), "numSlow + numFast is the number of layer images");
    assert_eq!(n, plan.layers.len());
    assert_eq!(o.config["printerModel"], "SL1S");
    assert_eq!(o.config["layerHeight"].parse::<f64>().unwrap(), printer.layers.layer_height_mm);
    assert_eq!(o.config["expTime"].parse::<f64>().unwrap(), resin().exposure.exposure_s);
    assert_eq!(o.config["expTimeFirst"].parse::<f64>().unwrap(), resin().exposure.first_layer_exposure_s);
    assert!(o.config["printTime"].parse::<f64>().unwrap() > n as f64 * resin().exposure.exposure_s);
    // PrusaSlicer's rule: a portrait display's image is display_pixels_y wide.
    let portrait = o.slicer["display_orientation"] == "portrait";
    let (px, py): (u32, u32) =
        (o.slicer["display_pixels_x"].parse().unwrap(), o.slicer["display_pixels_y"].parse().unwrap());
    let (w, h) = if portrait { (py, px) } else { (px, py) };
    for layer in &o.layers {
        assert_eq!((layer.width, layer.height), (w, h));
    }
    // usedMaterial (ml) is the lit volume of the images.
    let layer_h = printer.layers.layer_height_mm;
    let volume: f64 = o.layers.iter().map(|l| l.lit() * pixel_area(o) * layer_h).sum::<f64>() / 1000.0;
    let used: f64 = o.config["usedMaterial"].parse().unwrap();
    assert!((used - volume).abs() <= 1e-3 * volume + 1e-6, "usedMaterial {used} vs images {volume}");
    assert_eq!(o.names.len(), n);
}

/// Every 4-connected lit component of layer i > 0 overlaps a lit pixel of layer i − 1.
fn assert_islands_connected(o: &Opened) {
    for i in 1..o.layers.len() {
        let (cur, below) = (&o.layers[i], &o.layers[i - 1]);
        let (w, h) = (cur.width as usize, cur.height as usize);
        let mut seen = vec![false; w * h];
        for start in 0..w * h {
            if seen[start] || cur.pixels[start] == 0 {
                continue;
            }
            let (mut stack, mut touches) = (vec![start], false);
            seen[start] = true;
            while let Some(k) = stack.pop() {
                touches |= below.pixels[k] > 0;
                let (x, y) = (k % w, k / w);
                let mut push = |nk: usize| {
                    if !seen[nk] && cur.pixels[nk] > 0 {
                        seen[nk] = true;
                        stack.push(nk);
                    }
                };
                if x > 0 {
                    push(k - 1);
                }
                if x + 1 < w {
                    push(k + 1);
                }
                if y > 0 {
                    push(k - w);
                }
                if y + 1 < h {
                    push(k + w);
                }
            }
            assert!(touches, "layer {i}: an island at pixel ({}, {}) rests on nothing", start % w, start / w);
        }
    }
}

fn lit_matches_regions(o: &Opened, plan: &SlaPlan) {
    let px = pixel_area(o);
    for (i, (img, layer)) in o.layers.iter().zip(&plan.layers).enumerate() {
        let lit = img.lit() * px;
        let want = layer.solid().area();
        assert!((lit - want).abs() <= 0.01 * want + 2.0 * px, "layer {i}: lit {lit:.4} mm² vs solid {want:.4} mm²");
    }
}

fn check_part_sections(mesh_placed: &Mesh, plan: &SlaPlan, exact: impl Fn(f64) -> Option<f64>) {
    for (i, layer) in plan.layers.iter().enumerate() {
        let reference = exact_section_area(mesh_placed, layer.z_mm);
        let got = layer.part.area();
        assert!((got - reference).abs() <= 0.01 * reference + 1e-6, "layer {i}: part {got} vs exact {reference}");
        if let Some(analytic) = exact(layer.z_mm) {
            assert!((reference - analytic).abs() <= 0.01 * analytic + 1e-6, "layer {i}: {reference} vs {analytic}");
        }
    }
}

#[test]
fn a_cube_without_supports_lights_exactly_its_squares() {
    let printer = small_printer();
    let cube = shapes::cuboid(Vec3::new(3.0, -2.0, 7.0), Vec3::new(13.0, 8.0, 15.0));
    let mut options = SlaOptions::default();
    options.supports = false;
    let (plan, bytes) = sl1(&cube, &printer, &options);
    let o = open(&bytes);
    assert_eq!(o.layers.len(), 80, "8 mm at 0.1 mm");
    check_common(&o, &printer, &plan);
    let px = pixel_area(&o);
    for (i, img) in o.layers.iter().enumerate() {
        let lit = img.lit() * px;
        assert!((lit - 100.0).abs() < 1.0, "layer {i}: {lit} mm² lit, the cube's section is 100 mm²");
    }
    check_part_sections(&plan.placed.mesh, &plan, |_| Some(100.0));
    assert_islands_connected(&o);
    assert_eq!((o.slicer["supports_enable"].as_str(), o.slicer["pad_enable"].as_str()), ("0", "0"));
}

#[test]
fn a_supported_cylinder_matches_its_sections_and_every_island_is_held() {
    let printer = small_printer();
    let n = 64;
    let (r, height) = (6.0, 6.0);
    let cylinder = shapes::cylinder(Vec3::ZERO, r, height, n);
    let (plan, bytes) = sl1(&cylinder, &printer, &SlaOptions::default());
    let o = open(&bytes);
    let top = printer.supports.pad_thickness_mm + printer.supports.elevation_mm + height;
    assert_eq!(o.layers.len(), (top / 0.1_f64).round() as usize);
    check_common(&o, &printer, &plan);
    let polygon = n as f64 / 2.0 * r * r * (std::f64::consts::TAU / n as f64).sin();
    let bottom = printer.supports.pad_thickness_mm + printer.supports.elevation_mm;
    check_part_sections(&plan.placed.mesh, &plan, |z| (z > bottom && z < bottom + height).then_some(polygon));
    lit_matches_regions(&o, &plan);
    assert_islands_connected(&o);
    assert!(plan.points.len() >= 4, "a 113 mm² floating disk needs several points");
    assert_eq!(plan.tree.dropped_points, 0);
}

#[test]
fn an_overhanging_t_gets_pillars_under_its_bar_and_stays_connected() {
    let printer = small_printer();
    let t = shapes::t_shape(4.0, 20.0, 6.0, 3.0, 6.0);
    let (plan, bytes) = sl1(&t, &printer, &SlaOptions::default());
    let o = open(&bytes);
    check_common(&o, &printer, &plan);
    let bottom = printer.supports.pad_thickness_mm + printer.supports.elevation_mm;
    check_part_sections(&plan.placed.mesh, &plan, |z| {
        let local = z - bottom;
        if local > 0.0 && local < 6.0 {
            Some(24.0)
        } else if local > 6.0 && local < 9.0 {
            Some(120.0)
        } else {
            None
        }
    });
    lit_matches_regions(&o, &plan);
    assert_islands_connected(&o);
    // Both arms of the bar are held by points at the bar's underside.
    let bar_layer = ((bottom + 6.0) / 0.1).round() as usize;
    for side in [-1.0, 1.0] {
        assert!(
            plan.points.iter().any(|p| p.layer == bar_layer && p.x * side > 3.0),
            "no support under the {} arm",
            if side < 0.0 { "left" } else { "right" }
        );
    }
    // Pillars never run through the stem.
    for pillar in &plan.tree.pillars {
        for f in &pillar.solids {
            for layer in &plan.layers {
                if let Some(radius) = f.radius_at(layer.z_mm)
                    && layer.z_mm < f.z1 - printer.supports.tip_diameter_mm
                {
                    let centre = Point::new(f.x, f.y);
                    assert!(
                        !layer.part.contains(centre) || radius <= 0.0,
                        "pillar inside the part at z {}",
                        layer.z_mm
                    );
                }
            }
        }
    }
}

#[test]
fn a_supported_sphere_matches_its_sections() {
    let printer = small_printer();
    let radius = 7.0;
    let sphere = shapes::uv_sphere(Vec3::new(0.0, 0.0, 20.0), radius, 48, 96);
    let (plan, bytes) = sl1(&sphere, &printer, &SlaOptions::default());
    let o = open(&bytes);
    check_common(&o, &printer, &plan);
    let centre = printer.supports.pad_thickness_mm + printer.supports.elevation_mm + radius;
    // Away from the poles the faceted sphere is within 1 % of the true one.
    check_part_sections(&plan.placed.mesh, &plan, |z| {
        let d = z - centre;
        (d.abs() < 0.8 * radius).then_some(std::f64::consts::PI * (radius * radius - d * d))
    });
    lit_matches_regions(&o, &plan);
    assert_islands_connected(&o);
}

#[test]
fn pixels_land_where_prusaslicers_rules_say() {
    // An L is not symmetric about its bounding-box centre, so a wrong mirror or
    // swap moves its lit centroid.
    let printer = small_printer();
    let l = shapes::prism(
        &[[0.0, 0.0], [12.0, 0.0], [12.0, 3.0], [3.0, 3.0], [3.0, 16.0], [0.0, 16.0]],
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::Z * 2.0,
    );
    let mut options = SlaOptions::default();
    options.supports = false;
    let (plan, bytes) = sl1(&l, &printer, &options);
    let o = open(&bytes);
    let img = &o.layers[5];
    let (mut sum, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (k, &g) in img.pixels.iter().enumerate() {
        let (c, r) = ((k % img.width as usize) as f64 + 0.5, (k / img.width as usize) as f64 + 0.5);
        sum += f64::from(g);
        sx += f64::from(g) * c;
        sy += f64::from(g) * r;
    }
    let (col, row) = (sx / sum, sy / sum);
    // Invert PrusaSlicer's raster transform from the archive's own keys.
    let s = &o.slicer;
    let f = |k: &str| s[k].parse::<f64>().unwrap();
    let portrait = s["display_orientation"] == "portrait";
    let (mx, my) = (s["display_mirror_x"] == "1", s["display_mirror_y"] == "1");
    let (mut w_mm, mut h_mm, mut pw, mut ph) =
        (f("display_width"), f("display_height"), f("display_pixels_x"), f("display_pixels_y"));
    if portrait {
        std::mem::swap(&mut w_mm, &mut h_mm);
        std::mem::swap(&mut pw, &mut ph);
    }
    let mirror_cols = if portrait { !mx } else { mx };
    let mirror_rows = !my;
    let c = if mirror_cols { pw - col } else { col };
    let r = if mirror_rows { ph - row } else { row };
    let (u, v) = ((c - pw / 2.0) * w_mm / pw, (r - ph / 2.0) * h_mm / ph);
    let printer_xy = if portrait { Point::new(v, u) } else { Point::new(u, v) };
    let region = &plan.layers[5].part;
    let want = region.parts[0].outer.centroid();
    assert!((printer_xy - want).length() < 0.02, "lit centroid at {printer_xy:?}, the part's at {want:?}");
    assert!(want.length() > 1.0, "the test needs an off-centre centroid");
    assert_eq!(printer.display.orientation, DisplayOrientation::Portrait);
}

#[test]
fn a_part_that_does_not_fit_is_refused_with_its_size() {
    let printer = small_printer();
    let wide = shapes::cuboid(Vec3::ZERO, Vec3::new(60.0, 5.0, 5.0));
    let err = plan(&wide, &printer, &SlaOptions::default()).unwrap_err();
    assert!(matches!(err, SlaError::TooWide { .. }), "{err}");
    assert!(err.to_string().contains("60.00"), "{err}");
    let tall = shapes::cuboid(Vec3::ZERO, Vec3::new(5.0, 5.0, 149.0));
    let err = plan(&tall, &printer, &SlaOptions::default()).unwrap_err();
    assert!(matches!(err, SlaError::TooTall { .. }), "{err}");
    let empty = Mesh { vertices: vec![], triangles: vec![] };
    assert!(matches!(plan(&empty, &printer, &SlaOptions::default()), Err(SlaError::EmptyMesh)));
    let mut bad = SlaOptions::default();
    bad.critical_angle_deg = 120.0;
    assert!(plan(&wide, &printer, &bad).unwrap_err().to_string().contains("critical_angle_deg"));
}

/// The full-resolution case: a 75 mm sphere shell on the shipped SL1S
/// (1620 × 2560 px, 0.05 mm layers, 1620 layers). Heavy: run in release,
/// `cargo test --release -p dualtile-sla --test archive -- --ignored`.
#[test]
#[ignore = "full SL1S resolution; run in release"]
fn a_sphere_shell_at_full_sl1s_resolution() {
    let set = ProfileSet::builtin().unwrap();
    let printer = set.sla_printer("prusa-sl1s").unwrap().clone();
    let shell = shapes::sphere_shell(Vec3::ZERO, 37.5, 1.2, 128, 256);
    let (plan, bytes) = sl1(&shell, &printer, &SlaOptions::default());
    let o = open(&bytes);
    check_common(&o, &printer, &plan);
    assert_eq!(o.layers.len(), 1620, "1 mm pad + 5 mm elevation + 75 mm shell at 0.05 mm");
    assert_eq!((o.layers[0].width, o.layers[0].height), (1620, 2560));
    check_part_sections(&plan.placed.mesh, &plan, |_| None);
    lit_matches_regions(&o, &plan);
    assert_islands_connected(&o);
    assert_eq!(plan.tree.dropped_points, 0);
    assert!(!plan.tree.braces.is_empty(), "the cavity's tall pillars are braced");
}
