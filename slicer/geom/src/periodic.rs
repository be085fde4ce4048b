//! A doubly periodic set of polygons: one period's rings repeated over a lattice.
//!
//! This is the hand-off between the pattern stage (which decides what is cut out of one period) and every consumer
//! that lays the pattern over something bigger: a flat panel, a laser sheet, a 3D model's parameter domain.
use serde::{Deserialize, Serialize};

use crate::{BoundingBox, Point, Polygon};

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
