//! The writer's output on a tiny hand-made plan, against a golden file.
use dualtile_gcode::{WriterOptions, write};
use dualtile_geom::Point;
use dualtile_profiles::{Material, ProfileSet};
use dualtile_slice::plan::{LayerPlan, MovePlan, Role, Step};

fn tiny_plan() -> MovePlan {
    let square = |z: f64| {
        let _ = z;
        vec![
            Point::new(10.0, 10.0),
            Point::new(20.0, 10.0),
            Point::new(20.0, 20.0),
            Point::new(10.0, 20.0),
            Point::new(10.0, 10.0),
        ]
    };
    let layer = |index: usize, z: f64, fan: f64| LayerPlan {
        index,
        z_mm: z,
        height_mm: 0.2,
        steps: vec![
            Step::Fan { percent: fan },
            Step::Travel { to: Point::new(10.0, 10.0), retract: true },
            Step::Extrude { path: square(z), role: Role::ExternalPerimeter, width_mm: 0.45, speed_mm_s: 25.0 },
            Step::Travel { to: Point::new(11.0, 11.0), retract: false },
            Step::Extrude {
                path: vec![Point::new(11.0, 11.0), Point::new(19.0, 19.0)],
                role: Role::SolidInfill,
                width_mm: 0.45,
                speed_mm_s: 80.0,
            },
            Step::Travel { to: Point::new(40.0, 40.0), retract: true },
            Step::Extrude {
                path: vec![Point::new(40.0, 40.0), Point::new(45.0, 40.0)],
                role: Role::SupportMaterial,
                width_mm: 0.45,
                speed_mm_s: 50.0,
            },
        ],
    };
    MovePlan { layers: vec![layer(0, 0.2, 0.0), layer(1, 0.4, 100.0)] }
}

#[test]
fn tiny_plan_for_the_mk3s() {
    let set = ProfileSet::builtin().unwrap();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let Material::Filament(pla) = &set.material("pla").unwrap().profile else { panic!("pla") };
    let mut options = WriterOptions::default();
    options.generator = "dualtile (golden test)".into();
    let gcode = write(&tiny_plan(), printer, pla, &options).unwrap();
    insta::assert_snapshot!("tiny_plan_mk3s", gcode.text);
}

#[test]
fn absolute_extrusion_counts_up_from_each_layer_change() {
    let set = ProfileSet::builtin().unwrap();
    let mut printer = set.fdm_printer("prusa-mk3s").unwrap().clone();
    printer.gcode.relative_e = false;
    let Material::Filament(pla) = &set.material("pla").unwrap().profile else { panic!("pla") };
    let relative = write(&tiny_plan(), set.fdm_printer("prusa-mk3s").unwrap(), pla, &WriterOptions::default()).unwrap();
    let absolute = write(&tiny_plan(), &printer, pla, &WriterOptions::default()).unwrap();
    assert!(absolute.text.contains("M82 ; absolute extrusion"));
    assert!((absolute.filament_mm - relative.filament_mm).abs() < 1e-9);
    // Read back the body (the profile's start and end G-code are written for
    // relative E): E counts up from each G92 E0, retractions cancel out.
    let mut net = 0.0;
    let mut e = 0.0;
    let from = absolute.text.find("M82 ; absolute extrusion").unwrap();
    let to = absolute.text.find("M73 P100 R0").unwrap();
    for line in dualtile_gcode::parse(&absolute.text[from..to]).into_iter().flatten() {
        let Some(c) = line.command else { continue };
        if c.is('G', 92) {
            e = c.get('E').unwrap_or(e);
        } else if c.is('G', 1) {
            if let Some(v) = c.get('E') {
                net += v - e;
                e = v;
            }
        }
    }
    assert!((net - relative.filament_mm).abs() < 1e-4, "{net} vs {}", relative.filament_mm);
}

#[test]
fn thumbnails_round_trip_through_base64() {
    use base64::Engine as _;
    let set = ProfileSet::builtin().unwrap();
    let printer = set.fdm_printer("prusa-mk3s").unwrap();
    let Material::Filament(pla) = &set.material("pla").unwrap().profile else { panic!("pla") };
    let png: Vec<u8> = (0..=255u8).cycle().take(500).collect();
    let mut options = WriterOptions::default();
    options.thumbnails.push(dualtile_gcode::Thumbnail { width: 16, height: 12, png: png.clone() });
    let text = write(&tiny_plan(), printer, pla, &options).unwrap().text;
    let begin = text.lines().position(|l| l.starts_with("; thumbnail begin 16x12 ")).unwrap();
    let announced: usize = text.lines().nth(begin).unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    let body: String = text
        .lines()
        .skip(begin + 1)
        .take_while(|l| *l != "; thumbnail end")
        .inspect(|l| assert!(l.len() <= 80))
        .map(|l| l.trim_start_matches("; "))
        .collect();
    assert_eq!(body.len(), announced);
    assert_eq!(base64::engine::general_purpose::STANDARD.decode(body).unwrap(), png);
}
