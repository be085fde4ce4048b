//! A doubly periodic set of polygons: one period's rings repeated over a lattice.
//!
//! This is the hand-off between the pattern stage (which decides what is cut out of one period) and every consumer
//! that lays the pattern over something bigger: a flat panel, a laser sheet, a 3D model's parameter domain.
use serde::{Deserialize, Serialize};

use crate::{BoundingBox, DAffine2, Point, Polygon, Region};

/// `islands` of one period, repeated at every `i·lattice[0] + j·lattice[1]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicPattern {
    pub lattice: [Point; 2],
    pub islands: Vec<Polygon>,
}

impl PeriodicPattern {
    /// The area of one lattice cell (mm²); zero for a degenerate lattice.
    pub fn cell_area(&self) -> f64 {
        self.lattice[0].perp_dot(self.lattice[1]).abs()
    }

    /// Every island copy whose bounding box overlaps `window`, in a stable order (by period, then island).
    pub fn instances_within(&self, window: BoundingBox) -> Vec<Polygon> {
        let [a, b] = self.lattice;
        let det = a.perp_dot(b);
        if window.is_empty() || self.islands.is_empty() || det.abs() <= f64::EPSILON * a.length() * b.length() {
            return Vec::new();
        }
        let period_box = self.islands.iter().fold(BoundingBox::EMPTY, |acc, p| acc.union(p.bbox()));
        // Lattice coordinates of the window's corners, widened by the period's own extent so that an island whose
        // anchor lies outside the window but whose body reaches into it is still found.
        let grown = BoundingBox {
            min: window.min - period_box.max.max(Point::ZERO) - period_box.size(),
            max: window.max - period_box.min.min(Point::ZERO) + period_box.size(),
        };
        let mut out = Vec::new();
        for (_, offset) in lattice_translations(self.lattice, grown) {
            for island in &self.islands {
                let placed_box = BoundingBox { min: island.bbox().min + offset, max: island.bbox().max + offset };
                if placed_box.overlaps(&window) {
                    out.push(island.translated(offset));
                }
            }
        }
        out
    }
}

/// Every lattice translation `a·i + b·j` (with its `(i, j)`) whose lattice coordinates lie within those of `reach`'s
/// corners, rounded outwards, in the order i, then j. A superset of the translations inside `reach`: callers keep
/// their own exact test. Nothing for a degenerate lattice.
pub fn lattice_translations(lattice: [Point; 2], reach: BoundingBox) -> Vec<((i64, i64), Point)> {
    let [a, b] = lattice;
    let det = a.perp_dot(b);
    if det == 0.0 || reach.is_empty() {
        return Vec::new();
    }
    let to_lattice = |p: Point| Point::new(p.perp_dot(b) / det, a.perp_dot(p) / det);
    let corners = [reach.min, Point::new(reach.max.x, reach.min.y), reach.max, Point::new(reach.min.x, reach.max.y)]
        .map(to_lattice);
    let lo = corners.iter().fold(Point::splat(f64::INFINITY), |m, c| m.min(*c)).floor();
    let hi = corners.iter().fold(Point::splat(f64::NEG_INFINITY), |m, c| m.max(*c)).ceil();
    let mut out = Vec::new();
    for i in lo.x as i64..=hi.x as i64 {
        for j in lo.y as i64..=hi.y as i64 {
            out.push(((i, j), a * i as f64 + b * j as f64));
        }
    }
    out
}

/// How many copies of `sites` (one period's points at scale 1, repeated over `lattice`) `placement` maps into
/// `region`: the points are taken at scale 1 and `placement` carries them to the region's coordinates.
pub fn count_within(lattice: [Point; 2], sites: &[Point], region: &Region, placement: DAffine2) -> usize {
    let det = placement.matrix2.determinant();
    if sites.is_empty() || region.is_empty() || det == 0.0 || !det.is_finite() {
        return 0;
    }
    let back = placement.inverse();
    let b = region.bbox();
    let corners = [b.min, Point::new(b.max.x, b.min.y), b.max, Point::new(b.min.x, b.max.y)];
    let reach = BoundingBox::from_points(&corners.map(|c| back.transform_point2(c)));
    let site_box = BoundingBox::from_points(sites);
    let reach = BoundingBox { min: reach.min - site_box.max, max: reach.max - site_box.min };
    let mut count = 0;
    for (_, offset) in lattice_translations(lattice, reach) {
        for &site in sites {
            let p = placement.transform_point2(site + offset);
            if b.contains(p) && region.contains(p) {
                count += 1;
            }
        }
    }
    count
}

/// Scales tried on each side of the area estimate: steps of 1 % in scale are about 2 % in count, finer than any
/// boundary effect.
const STEPS: i32 = 41;

/// The scale at which about `n` copies of `sites` fall inside `region` (see [`count_within`]; `placement(s)` maps
/// the scale-1 plane for scale `s`), with the count it gives.
///
/// The estimate comes from areas alone: at scale `s` a region of area A holds about `A / (s² · cell)` periods,
/// each with `sites.len()` sites, so `s₀ = sqrt(sites · A / (n · cell))`. The boundary makes the true count a step
/// function of `s` around that, so scales within a factor 1.5 of `s₀` are counted and the one whose count is
/// nearest `n` wins (ties: the one nearest `s₀`). `None` for a degenerate lattice, no sites, an empty region or
/// `n = 0`.
pub fn scale_for_count(
    lattice: [Point; 2],
    sites: &[Point],
    region: &Region,
    n: usize,
    placement: impl Fn(f64) -> DAffine2,
) -> Option<(f64, usize)> {
    let cell = lattice[0].perp_dot(lattice[1]).abs();
    let area = region.area();
    if n == 0 || sites.is_empty() || !(cell > 0.0 && cell.is_finite()) || area <= 0.0 {
        return None;
    }
    let s0 = (sites.len() as f64 * area / (n as f64 * cell)).sqrt();
    let mut best: Option<(usize, i32, f64, usize)> = None;
    for k in -STEPS..=STEPS {
        let s = s0 * 1.5_f64.powf(f64::from(k) / f64::from(STEPS));
        let count = count_within(lattice, sites, region, placement(s));
        let key = (count.abs_diff(n), k.abs());
        if best.is_none_or(|(miss, far, _, _)| key < (miss, far)) {
            best = Some((key.0, key.1, s, count));
        }
    }
    best.map(|(_, _, s, count)| (s, count))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(c: Point, half: f64) -> Polygon {
        Polygon::new(vec![
            c + Point::new(-half, -half),
            c + Point::new(half, -half),
            c + Point::new(half, half),
            c + Point::new(-half, half),
        ])
        .unwrap()
    }

    #[test]
    fn the_fitted_scale_puts_about_n_sites_in_the_region() {
        // A sheared lattice with two sites per period, a disc-like octagon and a rotated, shifted placement.
        let lattice = [Point::new(7.0, 0.0), Point::new(2.5, 6.0)];
        let sites = [Point::new(0.3, 0.2), Point::new(3.9, 3.1)];
        let ring: Vec<Point> = (0..64)
            .map(|k| Point::new(60.0, 40.0) + 50.0 * Point::from_angle(std::f64::consts::TAU * k as f64 / 64.0))
            .collect();
        let region = Region::from_polygon(&Polygon::new(ring).unwrap());
        let placement = |s: f64| {
            DAffine2::from_translation(Point::new(60.0, 40.0))
                * DAffine2::from_angle(0.7)
                * DAffine2::from_scale(Point::splat(s))
                * DAffine2::from_translation(-sites[0])
        };
        for n in [3, 12, 40, 150] {
            let (s, count) = scale_for_count(lattice, &sites, &region, n, placement).unwrap();
            assert_eq!(count, count_within(lattice, &sites, &region, placement(s)));
            // Brute force over a generous index range, independently of lattice_translations.
            let mut brute = 0;
            for i in -40..=40 {
                for j in -40..=40 {
                    for site in sites {
                        let p =
                            placement(s).transform_point2(site + lattice[0] * f64::from(i) + lattice[1] * f64::from(j));
                        brute += usize::from(region.contains(p));
                    }
                }
            }
            assert_eq!(brute, count, "n = {n}");
            assert!(count.abs_diff(n) <= 1 + n / 10, "n = {n}: {count} sites at scale {s}");
        }
        assert_eq!(scale_for_count(lattice, &sites, &region, 0, placement), None);
        assert_eq!(scale_for_count([Point::X, Point::X], &sites, &region, 5, placement), None);
    }

    #[test]
    fn a_square_lattice_fills_the_window_with_every_overlapping_copy() {
        let pattern = PeriodicPattern {
            lattice: [Point::new(10.0, 0.0), Point::new(0.0, 10.0)],
            islands: vec![square(Point::ZERO, 2.0)],
        };
        let window = BoundingBox { min: Point::new(0.0, 0.0), max: Point::new(30.0, 20.0) };
        let copies = pattern.instances_within(window);
        // Centres at x in {0,10,20,30}, y in {0,10,20}: all overlap the closed window.
        assert_eq!(copies.len(), 12);
        assert!(copies.iter().all(|p| p.bbox().overlaps(&window)));
        assert!((pattern.cell_area() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn a_sheared_lattice_with_an_offset_period_finds_the_same_count_as_brute_force() {
        let pattern = PeriodicPattern {
            lattice: [Point::new(7.0, 1.0), Point::new(-2.0, 6.0)],
            islands: vec![square(Point::new(40.0, -25.0), 1.5), square(Point::new(43.0, -22.0), 1.0)],
        };
        let window = BoundingBox { min: Point::new(-13.0, 4.0), max: Point::new(29.0, 31.0) };
        let found = pattern.instances_within(window).len();
        let mut brute = 0;
        for i in -60..60 {
            for j in -60..60 {
                let o = pattern.lattice[0] * f64::from(i) + pattern.lattice[1] * f64::from(j);
                brute += pattern.islands.iter().filter(|p| p.translated(o).bbox().overlaps(&window)).count();
            }
        }
        assert!(brute > 0);
        assert_eq!(found, brute);
    }

    #[test]
    fn a_degenerate_lattice_yields_nothing_instead_of_looping() {
        let pattern = PeriodicPattern {
            lattice: [Point::new(1.0, 1.0), Point::new(2.0, 2.0)],
            islands: vec![square(Point::ZERO, 0.2)],
        };
        assert!(pattern.instances_within(BoundingBox { min: Point::ZERO, max: Point::splat(5.0) }).is_empty());
    }

    #[test]
    fn lattice_translations_cover_every_lattice_point_of_the_box_on_a_skewed_lattice() {
        let lattice = [Point::new(7.0, 1.5), Point::new(-2.0, 5.5)];
        let reach = BoundingBox { min: Point::new(-13.0, -4.0), max: Point::new(21.0, 17.0) };
        let found = lattice_translations(lattice, reach);
        let inside = |o: &Point| reach.contains(*o);
        for i in -20..=20_i64 {
            for j in -20..=20_i64 {
                let o = lattice[0] * i as f64 + lattice[1] * j as f64;
                if inside(&o) {
                    assert!(found.contains(&((i, j), o)), "({i}, {j}) at {o} is missing");
                }
            }
        }
        let mut order = found.iter().map(|(ij, _)| *ij).collect::<Vec<_>>();
        order.sort_unstable();
        assert_eq!(order, found.iter().map(|(ij, _)| *ij).collect::<Vec<_>>(), "i, then j");
        assert!(lattice_translations([Point::new(1.0, 2.0), Point::new(2.0, 4.0)], reach).is_empty(), "degenerate");
    }
}
