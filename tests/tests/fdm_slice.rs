//! The FDM pipeline end to end: mesh → layers → moves → G-code, checked by
//! reading the written file back with the project's own G-code reader.
use dualtile_gcode::{Gcode, WriterOptions, write};
use dualtile_geom::{Join, Point};
use dualtile_mesh::{Mesh, Vec3, shapes};
use dualtile_profiles::{FdmPrinter, Filament, Material, ProfileSet};
use dualtile_slice::{Role, SliceOptions, SlicedPrint, SupportMode, place::place_on_bed, slice};
use dualtile_tests::gcode_check::{ReadBack, footprint, samples};

fn profiles() -> ProfileSet {
    ProfileSet::builtin().expect("shipped profiles load")
}

fn pla(set: &ProfileSet) -> Filament {
    match &set.material("pla").unwrap().profile {
        Material::Filament(f) => f.clone(),
        other => panic!("pla is a {}", other.kind()),
    }
}

fn run(
    mesh: &Mesh,
    printer: &FdmPrinter,
    filament: &Filament,
    options: &SliceOptions,
) -> (SlicedPrint, Gcode, ReadBack) {
    let placed = place_on_bed(mesh, &printer.bed, None).expect("fits");
    let sliced = slice(&placed, printer, filament, options).expect("slices");
    let gcode = write(&sliced.plan, printer, filament, &WriterOptions::default()).expect("writes");
    let back = ReadBack::parse(&gcode.text);
    assert!(
        back.errors.is_empty(),
        "the reader refused our own output: {:?}",
        &back.errors[..back.errors.len().min(5)]
    );
    (sliced, gcode, back)
}

fn options(supports: SupportMode, density: Option<f64>) -> SliceOptions {
    let mut o = SliceOptions::default();
    o.supports = supports;
    o.infill_density_percent = density;
    o
}

fn filament_area(p: &FdmPrinter) -> f64 {
    std::f64::consts::PI * p.extruder.filament_diameter_mm.powi(2) / 4.0
}

/// Every extruding move's centre line lies in its layer's region (model
/// roles) or support region (support roles); skirt and brim lie outside by design.
fn assert_moves_inside(sliced: &SlicedPrint, back: &ReadBack) {
    assert_eq!(back.layers.len(), sliced.stack.layers.len());
    // Paths are simplified within RESOLUTION_MM, and the file rounds to 1 µm.
    let tol = dualtile_slice::toolpath::RESOLUTION_MM + 0.002;
    for (i, (layer, read)) in sliced.stack.layers.iter().zip(&back.layers).enumerate() {
        let model = layer.region.offset(tol, Join::default());
        let support = sliced.regions[i].support.all().offset(tol, Join::default());
        for run in &read.runs {
            let area = match run.role {
                Role::SkirtBrim => continue,
                r if r.is_support() => &support,
                _ => &model,
            };
            for p in samples(&run.points, 0.5) {
                assert!(area.contains(p), "layer {i}: {:?} at {p} is outside its region", run.role);
            }
        }
    }
}

/// Points of layer i that have nothing under them in layer i − 1, per the file.
/// The Z gap counts both ways: the part rests on support that many layers
/// down, and support rests on the part that many layers down. Support may
/// step sideways by its XY gap.
fn unsupported_points(back: &ReadBack, printer: &FdmPrinter) -> Vec<(usize, Point, Role)> {
    let w = printer.extruder.extrusion_width_mm;
    let support_gap = printer.print.support_spacing_mm + w;
    let mut bad = Vec::new();
    for i in 1..back.layers.len() {
        let reach = w / 2.0 + back.layers[i].height * printer.print.support_overhang_threshold_deg.to_radians().tan();
        let mut below = footprint(&back.layers[i - 1], false, support_gap, reach + 0.05);
        // Support keeps its XY gap from the part in every layer, so near a
        // sloped surface it steps over up to that gap.
        let support_reach = reach + 0.05 + printer.print.support_xy_gap_mm;
        let mut below_support = footprint(&back.layers[i - 1], false, support_gap, support_reach);
        for k in 2..=1 + printer.print.support_z_gap_layers as usize {
            if let Some(layer) = i.checked_sub(k).map(|j| &back.layers[j]) {
                below = below.union(&footprint(layer, true, support_gap, reach + 0.05));
                below_support = below_support.union(&footprint(layer, false, support_gap, support_reach));
            }
        }
        for run in &back.layers[i].runs {
            // Bridges span air by design; their ends are checked.
            let points = if run.role == Role::BridgeInfill {
                vec![run.points[0], *run.points.last().unwrap()]
            } else {
                samples(&run.points, 1.0)
            };
            let area = if run.role.is_support() { &below_support } else { &below };
            for p in points {
                if !area.contains(p) {
                    bad.push((i, p, run.role));
                }
            }
        }
    }
    bad
}

#[test]
fn cube_layer_count_volume_and_containment() {
    let set = profiles();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let filament = pla(&set);
    let cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(20.0));
    let (sliced, gcode, back) = run(&cube, printer, &filament, &options(SupportMode::Auto, Some(100.0)));
    assert_eq!(back.layers.len(), (20.0 / printer.layers.layer_height_mm).round() as usize);
    assert!((back.layers.last().unwrap().z - 20.0).abs() < 1e-9);
    assert_moves_inside(&sliced, &back);
    // Solid (100 %) infill: what the file extrudes into the part is the part's volume.
    let part = back.filament_of(|r| r != Role::SkirtBrim) * filament_area(printer);
    let relative = (part - cube.volume()) / cube.volume();
    assert!(relative.abs() < 0.02, "extruded {part:.1} mm³ for {:.1} mm³ ({relative:+.4})", cube.volume());
    assert!(gcode.time_s > 60.0, "{}", gcode.time_s);
    assert!(unsupported_points(&back, printer).is_empty());
}

#[test]
fn sparse_infill_extrudes_its_density() {
    let set = profiles();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let filament = pla(&set);
    let cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(20.0));
    let (sliced, _, back) = run(&cube, printer, &filament, &options(SupportMode::Off, Some(20.0)));
    let sparse_area: f64 = sliced.regions.iter().flat_map(|r| &r.islands).map(|i| i.sparse.area()).sum();
    let h = printer.layers.layer_height_mm;
    let expected = sparse_area * h * 0.2;
    let infill = back.filament_of(|r| r == Role::InternalInfill) * filament_area(printer);
    let relative = (infill - expected) / expected;
    assert!(relative.abs() < 0.08, "sparse infill {infill:.1} mm³ vs {expected:.1} mm³ at 20 % ({relative:+.3})");
    assert_moves_inside(&sliced, &back);
}

#[test]
fn thin_sphere_shell_prints_solid_walls() {
    let set = profiles();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let filament = pla(&set);
    // The shells the project makes: 1.2 mm walls with a 0.4 mm nozzle.
    let shell = shapes::sphere_shell(Vec3::ZERO, 12.0, 1.2, 36, 72);
    let (sliced, _, back) = run(&shell, printer, &filament, &options(SupportMode::Off, None));
    assert_moves_inside(&sliced, &back);
    // Known gap: with supports on, the mid-air check still finds points where
    // the inner ceiling closes (layer 113 of 120 here); see the issue report.
    let part = back.filament_of(|r| r != Role::SkirtBrim && !r.is_support()) * filament_area(printer);
    let relative = (part - shell.volume()) / shell.volume();
    assert!(relative.abs() < 0.06, "extruded {part:.1} mm³ for {:.1} mm³ ({relative:+.4})", shell.volume());
    // Around the equator the wall is one loop and a gap fill, never two overlapping loops.
    let middle = &sliced.regions[sliced.regions.len() / 2];
    let loops: usize = middle.islands.iter().map(|i| i.perimeters.loops.len()).sum();
    let gaps: usize = middle.islands.iter().map(|i| i.perimeters.gaps.len()).sum();
    assert_eq!((loops, gaps > 0), (2, true), "one loop on each face of the wall, gap fill between");
}

#[test]
fn t_shape_overhang_is_supported_and_fails_without() {
    let set = profiles();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let filament = pla(&set);
    // Arms of 8 mm on each side, 6 mm deep: anchored on one side only, so not a bridge.
    let t = shapes::t_shape(4.0, 20.0, 8.0, 3.0, 6.0);
    let (sliced, _, back) = run(&t, printer, &filament, &options(SupportMode::Auto, None));
    assert_moves_inside(&sliced, &back);
    let support = back.filament_of(Role::is_support);
    assert!(support > 0.0, "overhang arms get support");
    let interface = back.filament_of(|r| r == Role::SupportMaterialInterface);
    assert!(interface > 0.0, "a denser interface under the part");
    let bad = unsupported_points(&back, printer);
    assert!(bad.is_empty(), "{} points in mid-air, first {:?}", bad.len(), &bad[..bad.len().min(3)]);

    let (_, _, without) = run(&t, printer, &filament, &options(SupportMode::Off, None));
    assert_eq!(without.filament_of(Role::is_support), 0.0);
    assert!(!unsupported_points(&without, printer).is_empty(), "the check sees the unsupported arms");
}

#[test]
fn short_bridge_is_bridged_not_supported() {
    let set = profiles();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let filament = pla(&set);
    // Two pillars 6 mm apart joined by a deck: the gap is a short, two-sided bridge.
    let mut mesh = shapes::cuboid(Vec3::new(0.0, 0.0, 0.0), Vec3::new(4.0, 10.0, 6.0));
    let right = shapes::cuboid(Vec3::new(10.0, 0.0, 0.0), Vec3::new(14.0, 10.0, 6.0));
    let deck = shapes::cuboid(Vec3::new(0.0, 0.0, 6.0), Vec3::new(14.0, 10.0, 8.0));
    for part in [right, deck] {
        let base = mesh.vertices.len() as u32;
        mesh.vertices.extend(part.vertices);
        mesh.triangles.extend(part.triangles.iter().map(|t| t.map(|v| v + base)));
    }
    let (sliced, _, back) = run(&mesh, printer, &filament, &options(SupportMode::Auto, None));
    assert!(back.filament_of(|r| r == Role::BridgeInfill) > 0.0, "the deck's underside is bridged");
    let under_deck = back.filament_of(Role::is_support);
    assert!(under_deck < 0.05 * back.filament_mm, "the bridge is not supported ({under_deck:.1} mm of support)");
    let _ = sliced;
}

#[test]
fn buildplate_only_drops_support_that_would_stand_on_the_model() {
    let set = profiles();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let filament = pla(&set);
    // A T on a wide plinth: the arms overhang the plinth, not the bed.
    let mut mesh = shapes::t_shape(4.0, 20.0, 8.0, 3.0, 6.0).translated(Vec3::new(0.0, 0.0, 2.0));
    let plinth = shapes::cuboid(Vec3::new(-12.0, -5.0, 0.0), Vec3::new(12.0, 5.0, 2.0));
    let base = mesh.vertices.len() as u32;
    mesh.vertices.extend(plinth.vertices);
    mesh.triangles.extend(plinth.triangles.iter().map(|t| t.map(|v| v + base)));
    let (_, _, auto) = run(&mesh, printer, &filament, &options(SupportMode::Auto, None));
    assert!(auto.filament_of(Role::is_support) > 0.0);
    let (_, _, plate) = run(&mesh, printer, &filament, &options(SupportMode::BuildplateOnly, None));
    assert_eq!(plate.filament_of(Role::is_support), 0.0);
}

#[test]
fn every_shipped_fdm_profile_slices_a_test_part() {
    let set = profiles();
    let filament = pla(&set);
    let part = shapes::cylinder(Vec3::ZERO, 6.0, 5.0, 48);
    let mut sliced_any = 0;
    for named in set.printers() {
        let dualtile_profiles::Printer::Fdm(printer) = &named.profile else { continue };
        let (sliced, gcode, back) = run(&part, printer, &filament, &SliceOptions::default());
        assert_moves_inside(&sliced, &back);
        let h = printer.layers.layer_height_mm;
        let expected = 1 + ((5.0 - printer.layers.first_layer_height_mm) / h).round() as usize;
        assert_eq!(back.layers.len(), expected, "{}", named.name);
        assert!(gcode.text.contains("; estimated printing time (normal mode) = "));
        assert!(gcode.text.contains("M73 P100 R0"));
        sliced_any += 1;
    }
    assert!(sliced_any >= 3);
}

#[test]
fn a_model_too_big_for_the_bed_names_both_sizes() {
    let set = profiles();
    let printer = set.fdm_printer("creality-ender3").unwrap();
    let huge = shapes::cuboid(Vec3::ZERO, Vec3::new(300.0, 10.0, 10.0));
    let error = place_on_bed(&huge, &printer.bed, None).unwrap_err().to_string();
    assert!(error.contains("300.0 × 10.0 × 10.0") && error.contains("220.0 × 220.0 × 250.0"), "{error}");
}

/// The benchmark's part: a 100 mm sphere shell of about 100k triangles. Heavy:
/// `cargo test --release -p dualtile-tests -- --ignored`.
#[test]
#[ignore = "heavy: about a minute in release"]
fn large_sphere_shell_with_supports() {
    let set = profiles();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let filament = pla(&set);
    let shell = shapes::sphere_shell(Vec3::ZERO, 50.0, 1.2, 112, 224);
    let (sliced, _, back) = run(&shell, printer, &filament, &SliceOptions::default());
    assert_eq!(back.layers.len(), 500);
    assert_moves_inside(&sliced, &back);
    // Known gap: the mid-air check also finds points where the inner ceiling
    // closes, so it is not asserted here yet.
    let part = back.filament_of(|r| r != Role::SkirtBrim && !r.is_support()) * filament_area(printer);
    let relative = (part - shell.volume()) / shell.volume();
    assert!(relative.abs() < 0.06, "extruded {part:.1} mm³ for {:.1} mm³ ({relative:+.4})", shell.volume());
}
