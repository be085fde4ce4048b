//! The coupled morph: T1's four arcs are moved towards both S1 and the
//! aligned S2 while the tiling vertices stay fixed, and T2 follows.
//!
//! Formulation (a least-squares coupling in the spirit of Koizumi & Sugihara's
//! eigenvalue Escherization, measured against Liu's hierarchical
//! interpolation in the README). Every arc point x of T1 appears once on T1
//! and once, placed by an isometry g, on T2. With S2 aligned to M by a
//! similarity from the TAR/DSW correspondence,
//!
//!   min  w·Σ|x − a|² + (1 − w)·Σ|g(x) − b|²   (arc ends pinned to the vertices)
//!
//! has the closed form x = w·a + (1 − w)·g⁻¹(b), with b's ends moved onto the
//! vertices by the least-squares linear correction. The similarity is then
//! refitted to the new T2 and the arcs recomputed once. The weight w is chosen
//! by measuring Liu's energy E on a few values and keeping the best valid one
//! (w = 1 reproduces S1, which is always valid for a valid scheme).
use dualtile_geom::{DAffine2, Point, Polygon, Region, similarity_fit};

use crate::rules::{Layout, pin};
use crate::shape::Shape;
use crate::tar::{DswOptions, Tar, dsw};

/// Morph options.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MorphOptions {
    /// λ of Liu Eq. 1: weight of the solid tile's deformation (default 0.5).
    pub lambda: f64,
    /// Arc weights w tried (1 = keep S1's arcs).
    pub weights: Vec<f64>,
    /// Samples per contour for TAR matching (default 64).
    pub match_points: usize,
    /// Coordinate-descent sweeps over per-arc weights after the best common
    /// weight is found (default 0: measured on the shipped pairs, sweeps never
    /// beat the best common weight and cost four times the evaluations).
    pub arc_sweeps: usize,
    /// Blend arcs intrinsically (edge lengths and directions) rather than by
    /// point positions (default true).
    pub intrinsic: bool,
    /// Fit S2's corner points to the fixed tiling vertices (default true).
    pub fit_corners: bool,
    /// Iterative-closest-point steps refining the similarity alignment of S2
    /// to T2 that the hollow's phi is measured after (default 8: on the
    /// shipped pairs 4 steps leave phi 0.005 higher, 0 steps 0.04 higher on
    /// swan/lily and bird/fish). The solid is not refined: T1 stays so close
    /// to S1 that the point-to-point fit is already the best one.
    pub icp_steps: usize,
    /// Steps (shares of the tile's bounding-box diagonal; turns and log
    /// scales in radians at twice that) of the pattern search on phi itself
    /// that [`polish`] runs from the ICP alignment (default 4%, 2%, 1%, 0.5%).
    pub phi_steps: Vec<f64>,
    /// Rounds of the nearest-shape coupling after the TAR-matched blend:
    /// T1's arcs blended (at each of `weights`) towards the nearest points of
    /// S2 as aligned to T2, each round from the best pair so far (default 0:
    /// measured on the shipped pairs, E at λ = 0.5 never chose it, see the
    /// README; it triples the time of a pair).
    pub nearest_rounds: usize,
}

impl Default for MorphOptions {
    fn default() -> Self {
        Self {
            lambda: 0.5,
            weights: vec![0.4, 0.7, 0.85, 1.0],
            match_points: 64,
            arc_sweeps: 0,
            intrinsic: true,
            fit_corners: true,
            icp_steps: 8,
            phi_steps: vec![0.04, 0.02, 0.01, 0.005],
            nearest_rounds: 0,
        }
    }
}

/// Liu's per-shape deformation terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deformation {
    /// Eq. 3 after the best similarity alignment of the source to the tile.
    pub phi: f64,
    /// TAR dissimilarity in [0, 1] (1 − ω of Eq. 2).
    pub tar: f64,
    /// Self-intersection penalty: 0 for simple tiles (others are never emitted).
    pub insec: f64,
}

impl Deformation {
    /// F of Eq. 2, with ω taken as 1 − TAR dissimilarity so that 0 is perfect.
    pub fn f(&self) -> f64 {
        self.phi + self.insec + self.tar
    }
}

/// A coupled pair of tiles.
#[derive(Debug, Clone, PartialEq)]
pub struct Coupled {
    pub arcs: [Vec<Point>; 4],
    pub t1: Polygon,
    pub t2: Polygon,
    pub solid: Deformation,
    pub hollow: Deformation,
    /// E of Eq. 1.
    pub energy: f64,
    /// The λ that `energy` is measured with.
    pub lambda: f64,
    /// Weight of S1 in each of the four arcs (1 = S1's arc unchanged).
    pub weights: [f64; 4],
    /// S2 as aligned to T2 (for previews).
    pub s2_aligned: Polygon,
    /// S1 as aligned to T1 when `solid.phi` was measured (for fidelity.png).
    pub s1_aligned: Polygon,
}

/// Where S2 meets M: for an arc-length fraction along M, the fraction along
/// S2 that DSW matched to it, and the similarity aligning S2 onto M.
struct Correspondence {
    /// Mean matched S2 sample (unwrapped, so increasing) for each M sample.
    mean: Vec<f64>,
    alignment: DAffine2,
}

impl Correspondence {
    fn new(m: &Polygon, s2: &Polygon, n: usize) -> Self {
        let (mr, sr) = (m.resampled(n), s2.resampled(n));
        let found = dsw(&Tar::of_points(mr.points()), &Tar::of_points(sr.points()), &DswOptions::default());
        let mut sum = vec![0.0; n];
        let mut count = vec![0usize; n];
        let mut last: Option<usize> = None;
        let mut wraps = 0usize;
        for &(i, j) in &found.pairs {
            if last.is_some_and(|prev| j < prev) {
                wraps += n;
            }
            last = Some(j);
            sum[i] += (j + wraps) as f64;
            count[i] += 1;
        }
        let mean = (0..n).map(|i| if count[i] > 0 { sum[i] / count[i] as f64 } else { i as f64 }).collect();
        let from: Vec<Point> = found.pairs.iter().map(|&(_, j)| sr.points()[j]).collect();
        let to: Vec<Point> = found.pairs.iter().map(|&(i, _)| mr.points()[i]).collect();
        Self { mean, alignment: similarity_fit(&from, &to) }
    }

    /// The S2 fraction (unwrapped: may exceed 1) matched to M fraction `f` in [0, 1].
    fn at(&self, f: f64) -> f64 {
        let n = self.mean.len();
        let x = (f * n as f64).clamp(0.0, n as f64);
        let i = (x.floor() as usize).min(n - 1);
        let t = x - i as f64;
        let next = if i + 1 < n { self.mean[i + 1] } else { self.mean[0] + n as f64 };
        (self.mean[i] * (1.0 - t) + next * t) / n as f64
    }
}

/// The similarity taking `from` to (0, 0) and `to` to (1, 0).
fn chord_frame(from: Point, to: Point) -> Option<DAffine2> {
    let d = to - from;
    let len2 = d.length_squared();
    if len2 <= f64::MIN_POSITIVE {
        return None;
    }
    // Complex division by d: rotate by −arg(d), scale by 1/|d|.
    let linear = glam::DMat2::from_cols(Point::new(d.x, -d.y) / len2, Point::new(d.y, d.x) / len2);
    Some(DAffine2::from_mat2_translation(linear, -(linear * from)))
}

/// Intrinsic blend (Sederberg et al. 1993) of two open arcs with the same
/// number of points: both are brought onto the unit chord by similarities,
/// their edge lengths and unwrapped edge directions interpolated, and the
/// result mapped by a similarity onto the chord `v0 → v1`. Each source arc's
/// own shape survives intact at w = 0 or 1 (only scaled and turned), where a
/// positional blend shears it to meet the pinned ends.
pub fn intrinsic_blend(a: &[Point], b: &[Point], w: f64, v0: Point, v1: Point) -> Vec<Point> {
    let m = a.len().min(b.len());
    let (Some(fa), Some(fb)) = (chord_frame(a[0], a[m - 1]), chord_frame(b[0], b[m - 1])) else {
        return pin(&a[..m], v0, v1);
    };
    let polar = |pts: &[Point], f: DAffine2| -> Vec<(f64, f64)> {
        let local: Vec<Point> = pts.iter().map(|p| f.transform_point2(*p)).collect();
        let mut out: Vec<(f64, f64)> = Vec::with_capacity(m - 1);
        for e in local.windows(2).map(|w| w[1] - w[0]) {
            let mut angle = e.y.atan2(e.x);
            if let Some(&(prev, _)) = out.last() {
                angle = prev + (angle - prev + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
            }
            out.push((angle, e.length()));
        }
        out
    };
    let (pa, mut pb) = (polar(&a[..m], fa), polar(&b[..m], fb));
    // Start b's unwrapping on the branch nearest a's, so blends turn the short way.
    if let (Some(&(a0, _)), Some(&(b0, _))) = (pa.first(), pb.first()) {
        let shift =
            ((a0 - b0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI) - (a0 - b0);
        for e in &mut pb {
            e.0 -= shift;
        }
    }
    let mut pts = Vec::with_capacity(m);
    let mut p = Point::ZERO;
    pts.push(p);
    for ((ta, la), (tb, lb)) in pa.iter().zip(&pb) {
        let (t, l) = (w * ta + (1.0 - w) * tb, w * la + (1.0 - w) * lb);
        p += Point::new(t.cos(), t.sin()) * l;
        pts.push(p);
    }
    let (Some(back), Some(target)) = (chord_frame(pts[0], pts[m - 1]), chord_frame(v0, v1)) else {
        return pin(&a[..m], v0, v1);
    };
    let map = target.inverse() * back;
    let mut out: Vec<Point> = pts.iter().map(|q| map.transform_point2(*q)).collect();
    out[0] = v0;
    out[m - 1] = v1;
    out
}

/// Moves the four S2 points matched to M's corners along S2 (keeping their
/// cyclic order) so that one similarity puts them as near the fixed corners
/// as possible: the arcs then need only small end corrections. Returns the
/// fractions (increasing, within one turn of the first) and the similarity.
fn fit_corners(s2: &Polygon, corners: &[Point], start: [f64; 4]) -> ([f64; 4], DAffine2) {
    let perimeter = s2.perimeter();
    let mut g = start;
    for p in 1..4 {
        while g[p] < g[p - 1] {
            g[p] += 1.0;
        }
    }
    let residual = |g: &[f64; 4]| -> (f64, DAffine2) {
        let from: Vec<Point> = g.iter().map(|&f| s2.point_at(f * perimeter)).collect();
        let fit = similarity_fit(&from, corners);
        let r = from.iter().zip(corners).map(|(a, b)| fit.transform_point2(*a).distance_squared(*b)).sum::<f64>();
        // Relative to the corners' spread, so scale does not decide.
        (r / corners.iter().map(|c| c.distance_squared(corners[0])).sum::<f64>().max(f64::MIN_POSITIVE), fit)
    };
    let min_gap = 0.04;
    let mut best = residual(&g);
    for step in [0.04, 0.02, 0.01, 0.005] {
        for _ in 0..4 {
            let mut improved = false;
            for p in 0..4 {
                for d in [-step, step] {
                    let mut trial = g;
                    trial[p] += d;
                    let ordered =
                        (0..3).all(|q| trial[q + 1] - trial[q] >= min_gap) && trial[0] + 1.0 - trial[3] >= min_gap;
                    if !ordered {
                        continue;
                    }
                    let r = residual(&trial);
                    if r.0 < best.0 {
                        best = r;
                        g = trial;
                        improved = true;
                    }
                }
            }
            if !improved {
                break;
            }
        }
    }
    (g, best.1)
}

/// The point of `ring`'s boundary nearest to `q`.
pub(crate) fn nearest_on(ring: &Polygon, q: Point) -> Point {
    let pts = ring.points();
    let mut best = (f64::INFINITY, q);
    for (i, &a) in pts.iter().enumerate() {
        let b = pts[(i + 1) % pts.len()];
        let d = b - a;
        let t = if d.length_squared() > 0.0 { ((q - a).dot(d) / d.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
        let c = a + d * t;
        let dist = c.distance_squared(q);
        if dist < best.0 {
            best = (dist, c);
        }
    }
    best.1
}

/// Eq. 3: (Area(T ∪ S) − Area(T ∩ S)) / Area(T ∪ S).
pub fn phi(t: &Polygon, s: &Polygon) -> f64 {
    let (rt, rs) = (Region::from_polygon(t), Region::from_polygon(s));
    // One boolean instead of two: xor = |T| + |S| − 2|T∩S| on the same grid.
    let inter = rt.intersection(&rs).area();
    let xor = (rt.area() + rs.area() - 2.0 * inter).max(0.0);
    let union = xor + inter;
    // An empty xor is exactly 0 (not −0, which JSON would print as -0.0).
    if union <= 0.0 {
        1.0
    } else if xor <= 0.0 {
        0.0
    } else {
        xor / union
    }
}

/// Eq. 3 is taken after the best similarity alignment; the point-to-point
/// fit the morph starts from is only a guess at it. Iterative closest point
/// (source onto tile) refines it; the alignment with the lowest phi is kept.
pub(crate) fn best_alignment(t: &Polygon, source_aligned: &Polygon, steps: usize) -> (f64, Polygon) {
    let start = phi(t, source_aligned);
    if steps == 0 {
        return (start, source_aligned.clone());
    }
    // Boolean areas dominate the cost: ICP runs blind, phi is taken once at its end.
    let probe = t.resampled(96);
    let mut current = source_aligned.clone();
    for _ in 0..steps {
        let near: Vec<Point> = probe.points().iter().map(|q| nearest_on(&current, *q)).collect();
        current = current.transformed(similarity_fit(&near, probe.points()));
    }
    let refined = phi(t, &current);
    if refined < start { (refined, current) } else { (start, source_aligned.clone()) }
}

fn deformation(
    t: &Polygon,
    source_aligned: &Polygon,
    tar_t: &Tar,
    tar_s: &Tar,
    steps: usize,
) -> (Deformation, Polygon) {
    let (phi, aligned) = best_alignment(t, source_aligned, steps);
    (Deformation { phi, tar: dsw(tar_t, tar_s, &DswOptions::default()).cost, insec: 0.0 }, aligned)
}

/// Couples T1 and T2 for one scheme: `s1_arcs` are S1's arcs with their ends
/// on the layout's vertices. `None` if no weight gives a valid tiling.
pub fn morph(
    layout: &Layout,
    s1_arcs: &[Vec<Point>; 4],
    s1: &Shape,
    s2: &Shape,
    options: &MorphOptions,
) -> Option<Coupled> {
    let n = options.match_points.max(16);
    let m = layout.hollow(s1_arcs);
    let piece_lengths: Vec<f64> =
        layout.pieces.iter().map(|p| dualtile_geom::polyline_length(&s1_arcs[p.arc])).collect();
    let total: f64 = piece_lengths.iter().sum();
    let mut acc = 0.0;
    let corners_m: [f64; 4] = std::array::from_fn(|p| {
        let f = acc / total;
        acc += piece_lengths[p];
        f
    });
    let mut corr = Correspondence::new(&m, &s2.outline, n);
    let corner_points: Vec<Point> = layout.pieces.iter().map(|p| layout.piece_points(p, &s1_arcs[p.arc])[0]).collect();
    let corners_s2 = if options.fit_corners {
        let (g, alignment) = fit_corners(&s2.outline, &corner_points, corners_m.map(|f| corr.at(f)));
        corr.alignment = alignment;
        Some(g)
    } else {
        None
    };
    // The S2 fraction matched to M fraction f: DSW's, or (with fitted corners)
    // uniform within each piece between the fitted corners.
    let s2_fraction = |p: usize, f: f64| -> f64 {
        let Some(g) = corners_s2 else { return corr.at(f) };
        let (c0, c1) = (corners_m[p], if p == 3 { 1.0 } else { corners_m[p + 1] });
        let (g0, g1) = (g[p], if p == 3 { g[0] + 1.0 } else { g[p + 1] });
        let t = if c1 > c0 { ((f - c0) / (c1 - c0)).clamp(0.0, 1.0) } else { 0.0 };
        g0 + t * (g1 - g0)
    };
    let tar_s1 = Tar::of(&s1.outline, n);
    let tar_s2 = Tar::of(&s2.outline, n);
    let s1_points: Vec<Point> = s1_arcs.iter().flat_map(|a| a[..a.len() - 1].iter().copied()).collect();
    // M fractions of every point of every piece, in M's walk order.
    let piece_fractions: Vec<Vec<f64>> = layout
        .pieces
        .iter()
        .enumerate()
        .map(|(p, piece)| {
            let placed = layout.piece_points(piece, &s1_arcs[piece.arc]);
            let mut s = corners_m[p] * total;
            let mut out = Vec::with_capacity(placed.len());
            for (q, pt) in placed.iter().enumerate() {
                if q > 0 {
                    s += pt.distance(placed[q - 1]);
                }
                out.push(s / total);
            }
            out
        })
        .collect();

    // S2's pieces in T1's frame for a given alignment: each M point takes the
    // S2 point DSW matched to it, so ears meet ears rather than equal lengths.
    let s2_arcs = |alignment: DAffine2| -> ([Vec<Point>; 4], Vec<Point>, Polygon) {
        let aligned = s2.outline.transformed(alignment);
        let perimeter = aligned.perimeter();
        let mut back: [Vec<Point>; 4] = Default::default();
        let mut along_all = Vec::new();
        for (p, piece) in layout.pieces.iter().enumerate() {
            let along: Vec<Point> =
                piece_fractions[p].iter().map(|&f| aligned.point_at(s2_fraction(p, f) * perimeter)).collect();
            along_all.extend_from_slice(&along[..along.len() - 1]);
            back[piece.arc] = layout.unplace(piece, &along);
        }
        (back, along_all, aligned)
    };
    let blend = |b: &[Vec<Point>; 4], w: [f64; 4]| -> [Vec<Point>; 4] {
        std::array::from_fn(|k| {
            let (a, v0, v1) = (&s1_arcs[k], layout.vertices[k], layout.vertices[(k + 1) % 4]);
            if options.intrinsic {
                intrinsic_blend(a, &b[k], w[k], v0, v1)
            } else {
                let b = pin(&b[k], v0, v1);
                let mixed: Vec<Point> = a.iter().zip(&b).map(|(pa, pb)| *pa * w[k] + *pb * (1.0 - w[k])).collect();
                pin(&mixed, v0, v1)
            }
        })
    };

    // The deformations of both shapes onto a coupled pair and its energy;
    // S2's ICP starts from `s2_start`, S1 is fitted afresh.
    let coupled = |arcs: [Vec<Point>; 4], t1: Polygon, t2: Polygon, s2_start: &Polygon, w: [f64; 4]| -> Coupled {
        let s1_fit = similarity_fit(&s1_points, t1.points());
        let (solid, s1_aligned) = deformation(&t1, &s1.outline.transformed(s1_fit), &Tar::of(&t1, n), &tar_s1, 0);
        let (hollow, s2_aligned) = deformation(&t2, s2_start, &Tar::of(&t2, n), &tar_s2, options.icp_steps);
        let energy = options.lambda * solid.f() + (1.0 - options.lambda) * hollow.f();
        Coupled { arcs, t1, t2, solid, hollow, energy, lambda: options.lambda, weights: w, s2_aligned, s1_aligned }
    };

    let evaluate = |w: [f64; 4]| -> Option<Coupled> {
        let mut alignment = corr.alignment;
        let mut result = None;
        for _refit in 0..2 {
            let (b, along, _) = s2_arcs(alignment);
            let arcs = blend(&b, w);
            let Ok((t1, t2)) = layout.couple(&arcs) else { break };
            // Refit S2 to the coupled T2 (points correspond one to one).
            let fit = similarity_fit(&along, t2.points());
            alignment = fit * alignment;
            result = Some((arcs, t1, t2));
        }
        let (arcs, t1, t2) = result?;
        let (_, along, s2_aligned) = s2_arcs(alignment);
        let s2_start = s2_aligned.transformed(similarity_fit(&along, t2.points()));
        Some(coupled(arcs, t1, t2, &s2_start, w))
    };

    // One coupled pair from finished arcs; S2's alignment starts from the
    // one `from` was measured with, carried along T2's point correspondence.
    let evaluate_arcs = |arcs: [Vec<Point>; 4], from: &Coupled, w: [f64; 4]| -> Option<Coupled> {
        let (t1, t2) = layout.couple(&arcs).ok()?;
        let guess = from.s2_aligned.transformed(similarity_fit(from.t2.points(), t2.points()));
        Some(coupled(arcs, t1, t2, &guess, w))
    };
    let better = |c: &Option<Coupled>, best: &Option<Coupled>| match (c, best) {
        (Some(c), Some(b)) => c.energy < b.energy,
        (Some(_), None) => true,
        _ => false,
    };
    let mut best: Option<Coupled> = None;
    for &w in &options.weights {
        let c = evaluate([w; 4]);
        if better(&c, &best) {
            best = c;
        }
    }
    // Each arc is a different part of both shapes (the camel's legs may be
    // the dog's back): let each arc find its own compromise.
    for _sweep in 0..options.arc_sweeps {
        let Some(start) = best.as_ref().map(|b| b.weights) else { break };
        for k in 0..4 {
            for &v in &options.weights {
                let current = best.as_ref().map_or(start, |b| b.weights);
                if v == current[k] {
                    continue;
                }
                let mut w = current;
                w[k] = v;
                let c = evaluate(w);
                if better(&c, &best) {
                    best = c;
                }
            }
        }
    }
    // The nearest-shape coupling: every point of T2 pulled towards the
    // nearest point of S2 as aligned to it, so that the area an arc gives up
    // goes straight to S2 (no sliding along it, as TAR-matched targets do).
    for _round in 0..options.nearest_rounds {
        let Some(current) = best.as_ref() else { break };
        let targets: Vec<Point> = current.t2.points().iter().map(|q| nearest_on(&current.s2_aligned, *q)).collect();
        let mut offset = 0;
        let mut back: [Vec<Point>; 4] = Default::default();
        let ring = current.t2.len();
        for piece in &layout.pieces {
            let len = current.arcs[piece.arc].len();
            let along: Vec<Point> = (0..len).map(|q| targets[(offset + q) % ring]).collect();
            offset += len - 1;
            back[piece.arc] = layout.unplace(piece, &along);
        }
        let start = current.clone();
        for &w in &options.weights {
            if w >= 1.0 {
                continue;
            }
            let arcs: [Vec<Point>; 4] = std::array::from_fn(|k| {
                let mixed: Vec<Point> = s1_arcs[k].iter().zip(&back[k]).map(|(a, b)| *a * w + *b * (1.0 - w)).collect();
                pin(&mixed, layout.vertices[k], layout.vertices[(k + 1) % 4])
            });
            let c = evaluate_arcs(arcs, &start, [w; 4]);
            if better(&c, &best) {
                best = c;
            }
        }
    }
    best
}

/// Samples per ring while [`phi_alignment`] searches (the booleans dominate
/// its cost; the final phi is taken at full resolution).
const PHI_SEARCH_POINTS: usize = 128;

/// Eq. 3 asks for the best similarity alignment, and ICP only minimises
/// point distances: a pattern search on phi itself (translation, turn and
/// log scale about the tile's centroid) from `start`, coarse to fine. Returns
/// phi at full resolution and the aligned source; never worse than `start`.
pub fn phi_alignment(t: &Polygon, start: &Polygon, steps: &[f64]) -> (f64, Polygon) {
    let initial = phi(t, start);
    if steps.is_empty() {
        return (initial, start.clone());
    }
    let (tc, sc) = (t.resampled(PHI_SEARCH_POINTS), start.resampled(PHI_SEARCH_POINTS));
    let size = t.bbox().diagonal();
    let centre = t.centroid();
    let transform = |p: [f64; 4]| -> DAffine2 {
        DAffine2::from_translation(centre + Point::new(p[0], p[1]))
            * DAffine2::from_scale_angle_translation(Point::splat(p[3].exp()), p[2], Point::ZERO)
            * DAffine2::from_translation(-centre)
    };
    let mut p = [0.0; 4];
    let mut best = phi(&tc, &sc);
    for &share in steps {
        let deltas = [share * size, share * size, share * 2.0, share * 2.0];
        for _pass in 0..6 {
            let mut improved = false;
            for k in 0..4 {
                for sign in [1.0, -1.0] {
                    let mut q = p;
                    q[k] += sign * deltas[k];
                    let f = phi(&tc, &sc.transformed(transform(q)));
                    if f < best {
                        (best, p) = (f, q);
                        improved = true;
                    }
                }
            }
            if !improved {
                break;
            }
        }
    }
    let aligned = start.transformed(transform(p));
    let refined = phi(t, &aligned);
    if refined < initial { (refined, aligned) } else { (initial, start.clone()) }
}

/// Takes the hollow's phi after the [`phi_alignment`] search and updates E.
/// Run on the finished schemes only: it costs tens of milliseconds a scheme,
/// the whole morph's evaluations a few each. The solid is left as measured:
/// searching its alignment too changed no solid phi on the shipped pairs
/// (T1 stays within a few percent of S1, where the point fit is the best).
pub fn polish(c: &mut Coupled, options: &MorphOptions) {
    let (hollow, aligned) = phi_alignment(&c.t2, &c.s2_aligned, &options.phi_steps);
    if hollow < c.hollow.phi {
        c.hollow.phi = hollow;
        c.s2_aligned = aligned;
    }
    c.energy = c.lambda * c.solid.f() + (1.0 - c.lambda) * c.hollow.f();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_phi_search_undoes_a_misalignment() {
        let star: Vec<Point> = (0..120)
            .map(|i| {
                let a = f64::from(i) / 120.0 * std::f64::consts::TAU;
                Point::new(a.cos(), a.sin()) * (10.0 + 3.0 * (5.0 * a).cos())
            })
            .collect();
        let t = Polygon::new(star).unwrap();
        let off = DAffine2::from_scale_angle_translation(Point::splat(1.06), 0.08, Point::new(0.8, -0.5));
        let start = t.transformed(off);
        let before = phi(&t, &start);
        let (after, aligned) = phi_alignment(&t, &start, &[0.04, 0.02, 0.01, 0.005]);
        assert!(before > 0.1, "the start is visibly off: {before}");
        assert!(after < 0.25 * before, "{before} -> {after}");
        assert!((phi(&t, &aligned) - after).abs() < 1e-12);
        // Never worse than where it started, even with nothing to gain.
        assert_eq!(phi_alignment(&t, &t, &[0.04]).0, 0.0);
    }
}
