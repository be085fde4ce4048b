//! Triangle-area representation (TAR, Alajlan et al. 2007) and dynamic space
//! warping (DSW) over cyclic start offsets: Liu §4.2, ref. 35.
use dualtile_geom::{Point, Polygon};

/// Triangle spans, as fractions of the contour's sample count: fine scales
/// see local detail (ears, paws), coarse ones the overall outline.
const SCALES: [f64; 8] = [1.0 / 64.0, 1.0 / 32.0, 1.0 / 21.0, 1.0 / 16.0, 1.0 / 11.0, 1.0 / 8.0, 1.0 / 6.0, 1.0 / 4.0];

/// Per-point TAR signature of a closed contour sampled at `n` even points.
#[derive(Debug, Clone, PartialEq)]
pub struct Tar {
    n: usize,
    /// `n × SCALES.len()` values, point-major; each scale divided by its
    /// largest magnitude so every value lies in [-1, 1].
    values: Vec<f64>,
}

impl Tar {
    /// The signature of `ring`, resampled to `n` points (counter-clockwise
    /// rings give convex points positive values).
    pub fn of(ring: &Polygon, n: usize) -> Self {
        Self::of_points(ring.resampled(n).points())
    }

    pub fn of_points(pts: &[Point]) -> Self {
        let n = pts.len();
        let s = SCALES.len();
        let mut values = vec![0.0; n * s];
        for (k, frac) in SCALES.iter().enumerate() {
            let ts = ((n as f64 * frac).round() as usize).max(1);
            let mut max = 0.0f64;
            for i in 0..n {
                let (a, b, c) = (pts[(i + n - ts % n) % n], pts[i], pts[(i + ts) % n]);
                let area = 0.5 * (b - a).perp_dot(c - b);
                values[i * s + k] = area;
                max = max.max(area.abs());
            }
            if max > 0.0 {
                for i in 0..n {
                    values[i * s + k] /= max;
                }
            }
        }
        Self { n, values }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn at(&self, i: usize) -> &[f64] {
        &self.values[i * SCALES.len()..(i + 1) * SCALES.len()]
    }
}

fn cost(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / (2.0 * a.len() as f64)
}

/// The best correspondence found between two signatures.
#[derive(Debug, Clone, PartialEq)]
pub struct Match {
    /// Mean matched-point cost in [0, 1]: 0 for identical shapes.
    pub cost: f64,
    /// Index pairs (i in the first contour, j in the second), monotone and
    /// cyclic: j runs forward from the best start offset.
    pub pairs: Vec<(usize, usize)>,
}

/// DSW matching options.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DswOptions {
    /// Warping band half-width as a fraction of the point count (default 1/8).
    pub band: f64,
    /// How many of the best rigid offsets are refined by warping (default 3).
    pub offsets_refined: usize,
}

impl Default for DswOptions {
    fn default() -> Self {
        Self { band: 0.125, offsets_refined: 3 }
    }
}

/// Matches `a` to `b` over every cyclic start offset of `b`: offsets are
/// ranked by the unwarped cost, the best few refined by banded DSW.
/// Deterministic: ties go to the smaller offset.
pub fn dsw(a: &Tar, b: &Tar, options: &DswOptions) -> Match {
    let n = a.n.min(b.n);
    assert_eq!(a.n, b.n, "TAR signatures must have the same sample count");
    if n == 0 {
        return Match { cost: 0.0, pairs: Vec::new() };
    }
    let mut offsets: Vec<(f64, usize)> =
        (0..n).map(|s| ((0..n).map(|i| cost(a.at(i), b.at((i + s) % n))).sum::<f64>() / n as f64, s)).collect();
    offsets.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let band = ((n as f64 * options.band).round() as usize).max(1);
    let mut best: Option<Match> = None;
    for &(_, shift) in offsets.iter().take(options.offsets_refined.max(1)) {
        let m = warp(a, b, shift, band);
        if best.as_ref().is_none_or(|b| m.cost < b.cost) {
            best = Some(m);
        }
    }
    best.expect("at least one offset")
}

/// Banded dynamic time warping of a against b started at `shift`.
fn warp(a: &Tar, b: &Tar, shift: usize, band: usize) -> Match {
    let n = a.n;
    let width = 2 * band + 1;
    let idx = |i: usize, j: usize| i * width + (j + band - i);
    let inside = |i: usize, j: usize| j + band >= i && j <= i + band && j < n;
    let mut dp = vec![f64::INFINITY; n * width];
    let mut steps = vec![0u32; n * width];
    for i in 0..n {
        for j in i.saturating_sub(band)..(i + band + 1).min(n) {
            let c = cost(a.at(i), b.at((j + shift) % n));
            let (prev, len) = if i == 0 && j == 0 {
                (0.0, 0)
            } else {
                let mut best = (f64::INFINITY, 0);
                for (pi, pj) in [(i.wrapping_sub(1), j.wrapping_sub(1)), (i.wrapping_sub(1), j), (i, j.wrapping_sub(1))]
                {
                    if pi < n && pj < n && inside(pi, pj) {
                        let v = dp[idx(pi, pj)];
                        // Compare by mean cost so long detours are not favoured.
                        if v < best.0 {
                            best = (v, steps[idx(pi, pj)]);
                        }
                    }
                }
                best
            };
            dp[idx(i, j)] = prev + c;
            steps[idx(i, j)] = len + 1;
        }
    }
    // Backtrack greedily along the cheapest predecessor.
    let (mut i, mut j) = (n - 1, n - 1);
    let mut pairs = vec![(i, (j + shift) % n)];
    while i > 0 || j > 0 {
        let mut next = None;
        let mut best = f64::INFINITY;
        for (pi, pj) in [(i.wrapping_sub(1), j.wrapping_sub(1)), (i.wrapping_sub(1), j), (i, j.wrapping_sub(1))] {
            if pi < n && pj < n && inside(pi, pj) && dp[idx(pi, pj)] < best {
                best = dp[idx(pi, pj)];
                next = Some((pi, pj));
            }
        }
        let Some((pi, pj)) = next else { break };
        (i, j) = (pi, pj);
        pairs.push((i, (j + shift) % n));
    }
    pairs.reverse();
    let total = dp[idx(n - 1, n - 1)];
    Match { cost: total / steps[idx(n - 1, n - 1)] as f64, pairs }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_geom::DAffine2;

    fn blob(k: f64) -> Polygon {
        Polygon::new(
            (0..90)
                .map(|i| {
                    let t = f64::from(i) * std::f64::consts::TAU / 90.0;
                    let r = 30.0 + 10.0 * (3.0 * t).sin() + k * (5.0 * t).cos();
                    Point::new(r * t.cos(), r * t.sin())
                })
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn a_shape_matches_its_similar_copy_started_elsewhere() {
        let a = blob(4.0);
        let moved =
            a.transformed(DAffine2::from_scale_angle_translation(Point::splat(2.5), 1.1, Point::new(40.0, 7.0)));
        let moved = moved.rotated_start(37);
        let (ta, tb) = (Tar::of(&a, 64), Tar::of(&moved, 64));
        let same = dsw(&ta, &tb, &DswOptions::default());
        assert!(same.cost < 0.03, "{}", same.cost);
        let other = dsw(&ta, &Tar::of(&blob(-9.0), 64), &DswOptions::default());
        assert!(other.cost > 2.0 * same.cost.max(0.01), "{} vs {}", other.cost, same.cost);
        assert_eq!(same.pairs.first().map(|p| p.0), Some(0));
        assert_eq!(same.pairs.last().map(|p| p.0), Some(63));
    }
}
