//! Invariants of the booleans and offsets on random inputs.
use dualtile_geom::{Join, Point, Polygon, Region};
use proptest::prelude::*;

/// A random star-shaped (hence simple) polygon around `centre`.
fn star(centre: (f64, f64), radii: &[f64]) -> Polygon {
    let n = radii.len();
    let points = radii
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            Point::new(centre.0 + r * a.cos(), centre.1 + r * a.sin())
        })
        .collect();
    Polygon::new(points).unwrap()
}

fn arb_star() -> impl Strategy<Value = Polygon> {
    ((-20.0..20.0f64, -20.0..20.0f64), prop::collection::vec(2.0..15.0f64, 5..40)).prop_map(|(c, r)| star(c, &r))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn star_polygons_are_simple_in_both_orientations(p in arb_star(), shift in 0usize..40) {
        prop_assert!(p.is_simple());
        prop_assert!(p.reversed().is_simple());
        prop_assert!(p.rotated_start(shift).is_simple());
    }

    #[test]
    fn inclusion_exclusion_holds(a in arb_star(), b in arb_star()) {
        let (ra, rb) = (Region::from_polygon(&a), Region::from_polygon(&b));
        let lhs = ra.union(&rb).area() + ra.intersection(&rb).area();
        let rhs = a.area() + b.area();
        prop_assert!((lhs - rhs).abs() < 1e-3 * rhs.max(1.0), "{lhs} vs {rhs}");
        let xor = ra.xor(&rb).area();
        prop_assert!((xor - (ra.union(&rb).area() - ra.intersection(&rb).area())).abs() < 1e-3 * rhs.max(1.0));
    }

    #[test]
    fn orientation_does_not_change_the_region(a in arb_star()) {
        let forward = Region::from_polygon(&a);
        let backward = Region::from_polygon(&a.reversed());
        prop_assert!(forward.xor(&backward).area() < 1e-6);
    }

    #[test]
    fn offset_out_then_in_contains_the_original(a in arb_star(), d in 0.2..3.0f64) {
        let region = Region::from_polygon(&a);
        let closed = region.offset(d, Join::default()).offset(-d, Join::default());
        // A morphological closing only adds area.
        prop_assert!(region.difference(&closed).area() < 1e-3 * region.area());
        prop_assert!(closed.area() + 1e-6 >= region.area() * (1.0 - 1e-3));
    }

    #[test]
    fn boolean_results_are_oriented_and_simple(a in arb_star(), b in arb_star()) {
        let u = Region::from_polygon(&a).union(&Region::from_polygon(&b));
        for part in &u.parts {
            prop_assert!(part.outer.is_ccw());
            prop_assert!(part.outer.is_simple());
            for hole in &part.holes {
                prop_assert!(!hole.is_ccw());
            }
        }
    }
}
