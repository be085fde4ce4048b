//! Travel on the typed move plan: routed inside islands instead of over
//! holes, retracted otherwise, and fewer retractions than straight travel.
use dualtile_geom::{Join, Point, Polygon, Region};
use dualtile_mesh::{Vec3, shapes};
use dualtile_profiles::{FdmPrinter, Filament, Material, ProfileSet};
use dualtile_slice::layers::{Layer, LayerStack};
use dualtile_slice::{
    Config, MovePlan, SliceOptions, Step, SupportMode, place::place_on_bed, regions, slice, toolpath,
};

fn profiles() -> (FdmPrinter, Filament) {
    let set = ProfileSet::builtin().expect("shipped profiles load");
    let printer = set.fdm_printer("prusa-mk3s").expect("mk3s").clone();
    let Material::Filament(pla) = &set.material("pla").unwrap().profile else { panic!("pla is a filament") };
    (printer, pla.clone())
}

fn circle(centre: Point, radius: f64, n: usize) -> Polygon {
    Polygon::new(
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                centre + Point::new(a.cos(), a.sin()) * radius
            })
            .collect(),
    )
    .unwrap()
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Region {
    Region::from_polygon(
        &Polygon::new(vec![Point::new(x0, y0), Point::new(x1, y0), Point::new(x1, y1), Point::new(x0, y1)]).unwrap(),
    )
}

/// A stack of `regions`, one per 0.2 mm layer, bottom first.
fn stack_of(regions: Vec<Region>) -> LayerStack {
    let layers = regions
        .into_iter()
        .enumerate()
        .map(|(index, region)| Layer {
            index,
            z_mm: 0.2 * (index + 1) as f64,
            height_mm: 0.2,
            slice_z_mm: 0.2 * index as f64 + 0.1,
            region,
        })
        .collect();
    LayerStack { layers, report: dualtile_slice::SectionReport::default() }
}

fn plan(stack: &LayerStack, printer: &FdmPrinter, filament: &Filament, avoid: bool) -> MovePlan {
    let mut options = SliceOptions::default();
    options.avoid_crossing_perimeters = avoid;
    // The windows' tops would get support; this is about travel in the part.
    options.supports = SupportMode::Off;
    let config = Config { printer, filament, options: &options };
    let classified = regions::classify(stack, &config);
    toolpath::plan(stack, &classified, &config)
}

/// Travel legs per layer: (from, to, retracted).
fn legs(plan: &MovePlan) -> Vec<Vec<(Point, Point, bool)>> {
    let mut at = Point::ZERO;
    plan.layers
        .iter()
        .map(|layer| {
            let mut out = Vec::new();
            for step in &layer.steps {
                match step {
                    Step::Travel { to, retract } => {
                        out.push((at, *to, *retract));
                        at = *to;
                    }
                    Step::Extrude { path, .. } => at = *path.last().unwrap(),
                    Step::Fan { .. } => {}
                }
            }
            out
        })
        .collect()
}

fn retractions(plan: &MovePlan) -> usize {
    legs(plan).iter().flatten().filter(|l| l.2).count()
}

/// How much of the segment lies inside `region`.
fn inside_length(region: &Region, a: Point, b: Point) -> f64 {
    region.clip_segments(&[[a, b]]).iter().map(|[p, q]| p.distance(*q)).sum()
}

/// Every unretracted travel that is long enough to need a retraction stays
/// inside the part or wholly outside it: none crosses a layer's outline, so
/// none crosses a perimeter. Returns how many unretracted legs ran inside.
fn assert_no_unretracted_crossing(stack: &LayerStack, plan: &MovePlan, min_travel: f64) -> usize {
    let mut inside = 0;
    for (layer, legs) in stack.layers.iter().zip(legs(plan)) {
        let region = layer.region.offset(1e-3, Join::default());
        for (a, b, retracted) in legs {
            let length = a.distance(b);
            if retracted || length <= 1e-3 {
                continue;
            }
            let within = inside_length(&region, a, b);
            let crosses = within > 1e-3 && within < length - 1e-3;
            assert!(
                !crosses || length <= min_travel,
                "layer {}: an unretracted travel {a} → {b} ({length:.2} mm) crosses the outline ({within:.2} mm inside)",
                layer.index
            );
            if within >= length - 1e-3 {
                inside += 1;
            }
        }
    }
    inside
}

#[test]
fn a_plate_full_of_holes_travels_round_them_inside() {
    let (printer, pla) = profiles();
    // A 60 × 40 mm plate, 3 mm thick, with a 4 × 3 grid of round holes.
    let mut plate = rect(70.0, 80.0, 130.0, 120.0);
    for i in 0..4 {
        for j in 0..3 {
            let c = Point::new(77.5 + 15.0 * i as f64, 87.0 + 13.0 * j as f64);
            plate = plate.difference(&Region::from_polygon(&circle(c, 3.5, 48)));
        }
    }
    let stack = stack_of(vec![plate; 8]);
    let straight = plan(&stack, &printer, &pla, false);
    let routed = plan(&stack, &printer, &pla, true);
    let min_travel = printer.retraction.min_travel_mm;
    let (before, after) = (retractions(&straight), retractions(&routed));
    // Every layer keeps its first travel's retraction; most others go.
    assert!(after * 3 < before, "retractions {before} straight, {after} routed");
    assert!(after <= stack.layers.len() + 2, "{after} retractions for {} layers", stack.layers.len());
    let inside = assert_no_unretracted_crossing(&stack, &routed, min_travel);
    assert!(inside > 100, "only {inside} travels ran inside");
    // Without routing the same rule holds, by retracting.
    assert_no_unretracted_crossing(&stack, &straight, min_travel);
    // Routing adds legs but the volume printed stays the same.
    assert!((routed.volume_mm3() - straight.volume_mm3()).abs() < 1e-6);
}

#[test]
fn a_ring_wall_with_windows_retracts_between_its_pieces_and_goes_round_the_ring() {
    let (printer, pla) = profiles();
    // A 1.2 mm ring wall, r = 20 mm; layers 5 to 9 cut by six windows into six arcs.
    let centre = Point::new(100.0, 100.0);
    let ring =
        Region::from_polygon(&circle(centre, 20.0, 180)).difference(&Region::from_polygon(&circle(centre, 18.8, 180)));
    let mut windows = Region::empty();
    for k in 0..6 {
        let a = std::f64::consts::TAU * k as f64 / 6.0;
        let (dir, side) = (Point::new(a.cos(), a.sin()), Point::new(-a.sin(), a.cos()));
        let quad = Polygon::new(vec![
            centre + dir * 15.0 - side * 2.0,
            centre + dir * 25.0 - side * 2.0,
            centre + dir * 25.0 + side * 2.0,
            centre + dir * 15.0 + side * 2.0,
        ])
        .unwrap();
        windows = windows.union(&Region::from_polygon(&quad));
    }
    let pierced = ring.difference(&windows);
    assert_eq!(pierced.parts.len(), 6);
    let regions: Vec<Region> =
        (0..15).map(|i| if (5..10).contains(&i) { pierced.clone() } else { ring.clone() }).collect();
    let stack = stack_of(regions);
    let straight = plan(&stack, &printer, &pla, false);
    let routed = plan(&stack, &printer, &pla, true);
    let min_travel = printer.retraction.min_travel_mm;
    assert_no_unretracted_crossing(&stack, &routed, min_travel);
    assert!(retractions(&routed) <= retractions(&straight));
    for (i, layer_legs) in legs(&routed).iter().enumerate() {
        let retracted = layer_legs.iter().filter(|l| l.2).count();
        if (5..10).contains(&i) {
            // Between the six arcs the nozzle leaves the part: retract, once per gap.
            assert!(retracted >= 5, "layer {i}: {retracted} retractions for six pieces");
            for &(a, b, r) in layer_legs {
                if r {
                    // Straight across: the gap is crossed once, never along the ring.
                    let outside = a.distance(b) - inside_length(&stack.layers[i].region, a, b);
                    assert!(outside < 10.0, "layer {i}: {a} → {b} is {outside:.1} mm outside the part");
                }
            }
        } else if i > 0 {
            // A whole ring: only the layer's first travel retracts (on the
            // first layer the travel from the skirt to the part does too).
            assert!(retracted <= 1, "layer {i}: {retracted} retractions on an unbroken ring");
        }
    }
}

#[test]
fn a_sliced_sphere_shell_retracts_less_and_never_strings_across() {
    let (printer, pla) = profiles();
    let shell = shapes::sphere_shell(Vec3::ZERO, 10.0, 1.2, 24, 48);
    let placed = place_on_bed(&shell, &printer.bed, None).unwrap();
    let mut off = SliceOptions::default();
    off.avoid_crossing_perimeters = false;
    let routed = slice(&placed, &printer, &pla, &SliceOptions::default()).unwrap();
    let straight = slice(&placed, &printer, &pla, &off).unwrap();
    let (before, after) = (retractions(&straight.plan), retractions(&routed.plan));
    assert!(after < before, "retractions {before} straight, {after} routed");
    assert_no_unretracted_crossing(&routed.stack, &routed.plan, printer.retraction.min_travel_mm);
}

#[test]
fn a_detour_ratio_below_one_is_refused() {
    let (printer, pla) = profiles();
    let mut options = SliceOptions::default();
    options.max_detour_ratio = 0.5;
    let cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(10.0));
    let error = slice(&cube, &printer, &pla, &options).unwrap_err().to_string();
    assert!(error.contains("max_detour_ratio"), "{error}");
}
