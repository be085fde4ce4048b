//! Parallel-line patterns clipped to a region: sparse and solid infill,
//! bridges and support all use them.
//!
//! Lines sit at whole multiples of the spacing from the origin along their
//! normal, so the same pattern in consecutive layers stacks line on line.
use dualtile_geom::{Point, Region};

/// Segments of lines at `angle_rad` with centre distance `spacing`, clipped
/// to each part of `region` separately and ordered part by part, back and
/// forth (boustrophedon), so consecutive segments are neighbours.
pub fn lines(region: &Region, angle_rad: f64, spacing: f64) -> Vec<[Point; 2]> {
    if region.is_empty() || spacing.is_nan() || spacing <= 0.0 {
        return Vec::new();
    }
    let dir = Point::new(angle_rad.cos(), angle_rad.sin());
    let normal = dir.perp();
    let mut out = Vec::new();
    for part in &region.parts {
        let points = part.outer.points();
        let (mut tmin, mut tmax, mut umin, mut umax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in points {
            let (t, u) = (p.dot(normal), p.dot(dir));
            tmin = tmin.min(t);
            tmax = tmax.max(t);
            umin = umin.min(u);
            umax = umax.max(u);
        }
        let first = (tmin / spacing).ceil() as i64;
        let last = (tmax / spacing).floor() as i64;
        if last < first || last - first > 1_000_000 {
            continue;
        }
        let candidates: Vec<[Point; 2]> = (first..=last)
            .map(|k| {
                let t = k as f64 * spacing;
                [normal * t + dir * (umin - 1.0), normal * t + dir * (umax + 1.0)]
            })
            .collect();
        let single = Region { parts: vec![part.clone()] };
        let mut pieces: Vec<(i64, f64, [Point; 2])> = single
            .clip_segments(&candidates)
            .into_iter()
            .map(|[a, b]| {
                let (a, b) = if a.dot(dir) <= b.dot(dir) { (a, b) } else { (b, a) };
                ((a.dot(normal) / spacing).round() as i64, a.dot(dir), [a, b])
            })
            .collect();
        pieces.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
        let mut forward = true;
        let mut row = None;
        for (k, _, [a, b]) in pieces {
            if row != Some(k) {
                row = Some(k);
                forward = !forward;
            }
            out.push(if forward { [a, b] } else { [b, a] });
        }
    }
    out
}

/// Sum of segment lengths.
pub fn total_length(segments: &[[Point; 2]]) -> f64 {
    segments.iter().map(|[a, b]| a.distance(*b)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_geom::Polygon;

    #[test]
    fn lines_fill_a_square_at_the_density_asked() {
        let square = Region::from_polygon(
            &Polygon::new(vec![
                Point::new(0.0, 0.0),
                Point::new(10.0, 0.0),
                Point::new(10.0, 10.0),
                Point::new(0.0, 10.0),
            ])
            .unwrap(),
        );
        for angle in [0.0, 0.3, std::f64::consts::FRAC_PI_4, 2.0] {
            let segments = lines(&square, angle, 0.5);
            // Area covered at spacing 0.5 ≈ length × spacing.
            let covered = total_length(&segments) * 0.5;
            assert!((covered - 100.0).abs() < 6.0, "angle {angle}: {covered}");
            // Clipping snaps to its integer grid: ends may sit a grid step outside.
            let tolerant = square.offset(1e-3, dualtile_geom::Join::default());
            for [a, b] in &segments {
                assert!(tolerant.contains(*a) && tolerant.contains(*b), "{a} {b}");
            }
        }
    }
}
