//! Candidate tiling vertices on S1 (Liu §4.1): points of high discrete
//! curvature, then uniform samples in the widest gaps between them.
use dualtile_geom::Polygon;

/// Turning angle (radians) above which a local maximum counts as a feature.
pub const FEATURE_MIN_TURN_RAD: f64 = 0.35;

/// Indices into `outline` (a uniformly resampled, counter-clockwise ring),
/// sorted, at most `count` of them: up to half are convex curvature features
/// (tips: ears, feet, snouts), the rest split the widest remaining gaps so
/// candidates cover the whole contour. Only convex features count because
/// two solids meet at a tiling vertex without overlapping only if their
/// corner angles there add up to less than a full turn; a concave corner
/// (more than half a turn) leaves its partner almost no room.
pub fn candidate_vertices(outline: &Polygon, count: usize) -> Vec<usize> {
    let pts = outline.points();
    let n = pts.len();
    if n < 8 || count == 0 {
        return Vec::new();
    }
    let count = count.min(n / 2);
    // Turning angle over a window, so sampling noise does not make features.
    let w = (n / 64).max(1);
    let turn: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b, c) = (pts[(i + n - w) % n], pts[i], pts[(i + w) % n]);
            // Signed: left turns are convex corners of a counter-clockwise ring.
            (b - a).angle_to(c - b)
        })
        .collect();
    let suppress = (n / (2 * count)).max(1);
    let mut features: Vec<usize> = (0..n)
        .filter(|&i| {
            turn[i] >= FEATURE_MIN_TURN_RAD
                && (1..=suppress).all(|d| turn[i] >= turn[(i + d) % n] && turn[i] > turn[(i + n - d) % n])
        })
        .collect();
    // Strongest first, ties by index, so the choice is deterministic.
    features.sort_by(|&a, &b| turn[b].total_cmp(&turn[a]).then(a.cmp(&b)));
    features.truncate(count / 2);
    let mut chosen = features;
    if chosen.is_empty() {
        chosen.push(0);
    }
    chosen.sort_unstable();
    while chosen.len() < count {
        // Split the widest cyclic gap at its middle.
        let (gap_start, gap) = (0..chosen.len())
            .map(|k| {
                let (a, b) = (chosen[k], chosen[(k + 1) % chosen.len()]);
                (a, (b + n - a - 1) % n + 1)
            })
            .max_by(|x, y| x.1.cmp(&y.1).then(y.0.cmp(&x.0)))
            .expect("at least one candidate");
        if gap < 2 {
            break;
        }
        chosen.push((gap_start + gap / 2) % n);
        chosen.sort_unstable();
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_geom::Point;

    #[test]
    fn corners_of_an_l_are_candidates_and_the_rest_is_spread() {
        let pts = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)];
        let l =
            Polygon::new(pts.iter().map(|&(x, y)| Point::new(x * 10.0, y * 10.0)).collect()).unwrap().resampled(128);
        let c = candidate_vertices(&l, 12);
        assert_eq!(c.len(), 12);
        assert!(c.windows(2).all(|w| w[0] < w[1]));
        // Every corner of the L is within two samples of a candidate.
        for corner in pts.map(|(x, y)| Point::new(x * 10.0, y * 10.0)) {
            let near = c.iter().any(|&i| l.points()[i].distance(corner) < 2.0 * l.perimeter() / 128.0);
            assert!(near, "no candidate near {corner}");
        }
    }
}
