//! The area flow: a descent on Liu's Eq. 3 of both tiles at once, run after
//! the morph on the finished schemes.
//!
//! The morph blends whole arcs towards targets fixed before it starts, so
//! an arc that is right in one place and wrong in another can only move
//! as a whole. Here every arc point moves on its own, along T1's normal,
//! with the tiling vertices fixed. Because the arc is shared, a point that
//! moves out of T1 moves into T2 by the same amount, so one normal speed
//! serves both tiles: the derivative of each tile's symmetric difference
//! with its aligned source is ±1 per unit area depending on which side of
//! the source boundary the point lies, so the speed is the signed distance
//! to each aligned source (clamped to a band, where it becomes that sign),
//! weighted by λ / area(T1) and (1 − λ) / area(T2) (for another
//! [`Objective`] of (φ1, φ2), by its partial derivatives instead of λ and
//! 1 − λ). Steps are accepted only when the objective falls and both tiles
//! stay simple; every round
//! re-aligns S1 and S2 to the current tiles by ICP, which is what lets
//! both tiles improve together (Koizumi & Sugihara's alternation of shape
//! fit and alignment, on areas instead of point distances).
use dualtile_geom::{Point, Polygon};

use crate::morph::{Coupled, Deformation, best_alignment, phi};
use crate::rules::Layout;
use crate::tar::{DswOptions, Tar, dsw};

/// Options of the area flow (defaults measured on the shipped pairs, see
/// the README's Tilings section).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct FlowOptions {
    /// Re-alignment rounds (default 6; 0 switches the flow off).
    pub rounds: usize,
    /// Normal steps per round (default 6).
    pub steps: usize,
    /// Largest move of a point per step, as a share of T1's bounding-box
    /// diagonal (default 0.01).
    pub step: f64,
    /// A point this close to a source's boundary (share of the diagonal)
    /// counts as on it, where moving either way costs (default 0.002).
    pub on_boundary: f64,
    /// Passes of a [1 2 1] / 4 filter over the speeds along each arc (default 1).
    pub smoothing: usize,
    /// ICP steps of each re-alignment (default 4).
    pub icp_steps: usize,
    /// After each round, try sliding each tiling vertex by this share of
    /// the diagonal (default 0: off; measured in
    /// `search::SLIDE_MEASURED`). Moving ends linearly along whole arcs instead of over a
    /// short window made the copies overlap or sheared the arcs: no gain.
    pub slide: f64,
    /// Targets (φ1, φ2) whose balance line φ1 / t1 = φ2 / t2 a step may
    /// cross; where one does, the states between its start and end (arcs
    /// interpolated point by point) are bisected for the crossing and shown
    /// to the observer too (default none). One step trades much area at
    /// once, so the state closest to the balance is usually inside a step.
    pub balance: Option<(f64, f64)>,
}

impl Default for FlowOptions {
    fn default() -> Self {
        Self {
            rounds: 6,
            steps: 6,
            step: 0.01,
            on_boundary: 0.002,
            smoothing: 1,
            icp_steps: 4,
            slide: 0.0,
            balance: None,
        }
    }
}

/// What the flow descends on, as a function of (φ1, φ2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Objective {
    /// λ·φ1 + (1 − λ)·φ2.
    Weighted(f64),
    /// A smooth max(φ1 / solid, φ2 / hollow): log(e^(k·a) + e^(k·b)) / k
    /// with a, b the two ratios and k the sharpness.
    Target { solid: f64, hollow: f64, sharpness: f64 },
}

impl Objective {
    pub fn value(&self, phi: (f64, f64)) -> f64 {
        match *self {
            Self::Weighted(l) => l * phi.0 + (1.0 - l) * phi.1,
            Self::Target { solid, hollow, sharpness: k } => {
                let (a, b) = (phi.0 / solid, phi.1 / hollow);
                let top = a.max(b);
                top + ((k * (a - top)).exp() + (k * (b - top)).exp()).ln() / k
            }
        }
    }

    /// The weight on the solid that the objective puts at (φ1, φ2): λ for
    /// [`Self::Weighted`], ∂J/∂φ1 / (∂J/∂φ1 + ∂J/∂φ2) to 0.01 for the smooth max.
    pub fn lambda_at(&self, phi1: f64, phi2: f64) -> f64 {
        match *self {
            Self::Weighted(l) => l,
            Self::Target { .. } => {
                let (g1, g2) = self.grad((phi1, phi2));
                (100.0 * g1 / (g1 + g2)).round() / 100.0
            }
        }
    }

    /// (∂J/∂φ1, ∂J/∂φ2).
    fn grad(&self, phi: (f64, f64)) -> (f64, f64) {
        match *self {
            Self::Weighted(l) => (l, 1.0 - l),
            Self::Target { solid, hollow, sharpness: k } => {
                let (a, b) = (phi.0 / solid, phi.1 / hollow);
                let top = a.max(b);
                let (ea, eb) = ((k * (a - top)).exp(), (k * (b - top)).exp());
                (ea / (ea + eb) / solid, eb / (ea + eb) / hollow)
            }
        }
    }
}

/// Signed distance from `p` to `ring`'s boundary, positive inside, its
/// size capped at `cap` (the flow never needs more: it only compares it
/// with the step and the boundary band, both below the cap). One pass over
/// the edges for the crossing parity; the distance is only worked out for
/// edges whose box comes within the cap. The parity need not be exact on
/// the boundary, where the flow treats anything within
/// `FlowOptions::on_boundary` as on it anyway.
fn signed_distance(ring: &Polygon, p: Point, cap: f64) -> f64 {
    let pts = ring.points();
    let mut best = cap * cap;
    let mut inside = false;
    for (i, &a) in pts.iter().enumerate() {
        let b = pts[(i + 1) % pts.len()];
        let d = b - a;
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * d.x {
            inside = !inside;
        }
        let near = p.x >= a.x.min(b.x) - cap
            && p.x <= a.x.max(b.x) + cap
            && p.y >= a.y.min(b.y) - cap
            && p.y <= a.y.max(b.y) + cap;
        if near {
            let len2 = d.length_squared();
            let t = if len2 > 0.0 { ((p - a).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
            best = best.min((a + d * t).distance_squared(p));
        }
    }
    if inside { best.sqrt() } else { -best.sqrt() }
}

/// `count` points evenly spaced by arc length along an open polyline, ends kept.
fn resample_open(arc: &[Point], count: usize) -> Vec<Point> {
    let lengths: Vec<f64> = arc.windows(2).map(|w| w[0].distance(w[1])).collect();
    let total: f64 = lengths.iter().sum();
    if count < 2 || total <= 0.0 {
        return arc.to_vec();
    }
    let mut out = Vec::with_capacity(count);
    let (mut edge, mut start) = (0usize, 0.0);
    for k in 0..count {
        let s = total * k as f64 / (count - 1) as f64;
        while edge + 1 < lengths.len() && s > start + lengths[edge] {
            start += lengths[edge];
            edge += 1;
        }
        let t = if lengths[edge] > 0.0 { ((s - start) / lengths[edge]).clamp(0.0, 1.0) } else { 0.0 };
        out.push(arc[edge].lerp(arc[edge + 1], t));
    }
    out[0] = arc[0];
    out[count - 1] = arc[arc.len() - 1];
    out
}

/// (φ1, φ2) against fixed alignments, or `None` if the arcs do not tile.
pub fn phis(layout: &Layout, arcs: &[Vec<Point>; 4], a1: &Polygon, a2: &Polygon) -> Option<(f64, f64)> {
    let (t1, t2) = layout.couple(arcs).ok()?;
    Some((phi(&t1, a1), phi(&t2, a2)))
}

/// What one step needs to know about the current tiles.
struct Frame<'a> {
    a1: &'a Polygon,
    a2: &'a Polygon,
    /// ∂J/∂φ1 and ∂J/∂φ2 at the current state.
    grad: (f64, f64),
    /// Current φ and area of each tile.
    phi: (f64, f64),
    area: (f64, f64),
    /// Distances below this count as on the source's boundary.
    on: f64,
}

impl Frame<'_> {
    /// Signed normal move of an arc point p (T1 outwards, T2 inwards at its
    /// placed copy q) that lowers the objective to first order, at most
    /// `h` and never past the source boundary where the rate changes sign.
    fn delta(&self, p: Point, q: Point, h: f64) -> f64 {
        // Twice the larger of the step and the band: a capped distance
        // compares with both exactly as the true one would.
        let cap = 2.0 * h.max(self.on);
        let (d1, d2) = (signed_distance(self.a1, p, cap), signed_distance(self.a2, q, cap));
        let (l1, l2) = (self.grad.0 / self.area.0, self.grad.1 / self.area.1);
        let (keep1, keep2) = (1.0 - self.phi.0, 1.0 - self.phi.1);
        // d(xor)/d(area) is −1 where a tile grows into its source and
        // +1 − φ where it grows out of it (the union grows too); on the
        // boundary either move costs.
        let grow1 = if d1 > self.on { -l1 } else { l1 * keep1 };
        let shrink1 = if d1 < -self.on { -l1 * keep1 } else { l1 };
        let grow2 = if d2 > self.on { -l2 } else { l2 * keep2 };
        let shrink2 = if d2 < -self.on { -l2 * keep2 } else { l2 };
        // Moving outwards grows T1 and shrinks T2.
        let (out, inward) = (grow1 + shrink2, shrink1 + grow2);
        if out < 0.0 && out <= inward {
            let mut reach = h;
            if d1 > self.on {
                reach = reach.min(d1);
            }
            if d2 < -self.on {
                reach = reach.min(-d2);
            }
            reach
        } else if inward < 0.0 {
            let mut reach = h;
            if d1 < -self.on {
                reach = reach.min(-d1);
            }
            if d2 > self.on {
                reach = reach.min(d2);
            }
            -reach
        } else {
            0.0
        }
    }
}

/// One normal step of at most `h` mm.
fn step_arcs(
    layout: &Layout,
    arcs: &[Vec<Point>; 4],
    frozen: &[Vec<bool>; 4],
    frame: &Frame,
    smoothing: usize,
    h: f64,
) -> [Vec<Point>; 4] {
    std::array::from_fn(|k| {
        let arc = &arcs[k];
        let m = arc.len();
        if m < 3 {
            return arc.clone();
        }
        let piece = layout.pieces.iter().find(|p| p.arc == k).expect("every arc is one piece of the hollow");
        let mut delta: Vec<f64> = (0..m)
            .map(|j| {
                if j == 0 || j == m - 1 || frozen[k][j] {
                    return 0.0;
                }
                frame.delta(arc[j], piece.placement.transform_point2(arc[j]), h)
            })
            .collect();
        for _ in 0..smoothing {
            let prev = delta.clone();
            for j in 1..m - 1 {
                delta[j] = 0.25 * prev[j - 1] + 0.5 * prev[j] + 0.25 * prev[j + 1];
            }
        }
        let moved: Vec<Point> = (0..m)
            .map(|j| {
                if j == 0 || j == m - 1 {
                    return arc[j];
                }
                let t = arc[j + 1] - arc[j - 1];
                // Outward normal of the counter-clockwise T1.
                let n = Point::new(t.y, -t.x).normalize_or_zero();
                arc[j] + n * delta[j]
            })
            .collect();
        // Keep the points evenly spread, so that no stretch of arc runs out of them.
        resample_open(&moved, m)
    })
}

/// Retries of one step (freezing crossings or halving the step).
const MAX_TRIES: usize = 12;
/// Halvings of the step before a round gives up.
const MAX_HALVINGS: usize = 3;

/// Points either side of a self-intersection that are held still on retry.
const FREEZE_WINDOW: usize = 3;

/// Where a trial step made a tile touch itself: freezes the arc points of
/// both touching edges (and their neighbours), so the retry moves the rest.
/// `false` if the failure is of another kind (or already frozen there).
fn freeze_crossing(layout: &Layout, trial: &[Vec<Point>; 4], frozen: &mut [Vec<bool>; 4]) -> bool {
    let t1 = Layout::solid(trial);
    // (arc, index along the arc) of every ring point, for T1 and for T2.
    let mut solid_map = Vec::new();
    for (k, arc) in trial.iter().enumerate() {
        solid_map.extend((0..arc.len() - 1).map(|j| (k, j)));
    }
    let edges = if let Some(e) = t1.first_self_intersection() {
        Some((e, solid_map))
    } else {
        let t2 = layout.hollow(trial);
        t2.first_self_intersection().map(|e| {
            let mut map = Vec::new();
            for piece in &layout.pieces {
                let m = trial[piece.arc].len();
                map.extend((0..m - 1).map(|j| (piece.arc, if piece.reversed() { m - 1 - j } else { j })));
            }
            (e, map)
        })
    };
    let Some(((e1, e2), map)) = edges else { return false };
    let mut changed = false;
    for e in [e1, e2] {
        let (k, j) = map[e % map.len()];
        let m = frozen[k].len();
        for f in &mut frozen[k][j.saturating_sub(FREEZE_WINDOW)..=(j + 1 + FREEZE_WINDOW).min(m - 1)] {
            changed |= !*f;
            *f = true;
        }
    }
    changed
}

/// A state of the flow after an accepted step: the arcs, the alignments of
/// S1 and S2 they were measured against, and the φ of each tile.
#[derive(Debug, Clone, Copy)]
pub struct State<'a> {
    pub arcs: &'a [Vec<Point>; 4],
    pub s1_aligned: &'a Polygon,
    pub s2_aligned: &'a Polygon,
    pub phi: (f64, f64),
    pub layout: &'a Layout,
}

/// Runs the flow from a coupled pair at weight `lambda`; returns the result
/// with Liu's E (same λ) or `None` if no step was ever accepted.
pub fn flow(
    layout: &mut Layout,
    start: &Coupled,
    s1: &Polygon,
    s2_aligned: &Polygon,
    lambda: f64,
    match_points: usize,
    options: &FlowOptions,
) -> Option<Coupled> {
    flow_observed(
        layout,
        start,
        s1,
        s2_aligned,
        Objective::Weighted(lambda),
        lambda,
        match_points,
        options,
        &mut |_| {},
    )
}

/// [`flow`] on any [`Objective`] (E of the result at `lambda`), showing
/// `observe` every accepted step (to keep a state on the way by another
/// measure than the flow's own).
#[allow(clippy::too_many_arguments)]
pub fn flow_observed(
    layout: &mut Layout,
    start: &Coupled,
    s1: &Polygon,
    s2_aligned: &Polygon,
    objective: Objective,
    lambda: f64,
    match_points: usize,
    options: &FlowOptions,
    observe: &mut dyn FnMut(State),
) -> Option<Coupled> {
    let mut arcs = start.arcs.clone();
    let mut a1 = best_alignment(&start.t1, s1, options.icp_steps).1;
    let mut a2 = s2_aligned.clone();
    let diag = start.t1.bbox().diagonal();
    if !flow_aligned(layout, &mut arcs, &mut a1, &mut a2, objective, diag, options, true, observe) {
        return None;
    }
    measured(layout, arcs, &a1, &a2, lambda, match_points, start.weights, 0)
}

/// The flow's loop on `arcs` from the given alignments of S1 and S2
/// (re-aligned by ICP after every round if `realign`); `diag` sets the
/// step scale. Whether any step was accepted.
#[allow(clippy::too_many_arguments)]
pub fn flow_aligned(
    layout: &mut Layout,
    arcs: &mut [Vec<Point>; 4],
    a1: &mut Polygon,
    a2: &mut Polygon,
    objective: Objective,
    diag: f64,
    options: &FlowOptions,
    realign: bool,
    observe: &mut dyn FnMut(State),
) -> bool {
    let mut accepted = false;
    let on = options.on_boundary * diag;
    let mut frozen: [Vec<bool>; 4] = std::array::from_fn(|k| vec![false; arcs[k].len()]);
    for _round in 0..options.rounds {
        let Some(mut current) = phis(layout, arcs, a1, a2) else { break };
        let mut h = options.step * diag;
        let mut moved = false;
        for _ in 0..options.steps {
            let (t1, t2) = (Layout::solid(arcs), layout.hollow(arcs));
            let grad = objective.grad(current);
            let frame = Frame { a1, a2, grad, phi: current, area: (t1.area(), t2.area()), on };
            let j0 = objective.value(current);
            let mut taken = false;
            let mut halvings = 0;
            for _try in 0..MAX_TRIES {
                let trial = step_arcs(layout, arcs, &frozen, &frame, options.smoothing, h);
                let found = phis(layout, &trial, a1, a2);
                if let Some(f) = found
                    && objective.value(f) < j0
                {
                    if let Some(targets) = options.balance {
                        bisect_balance(layout, arcs, &trial, (current, f), targets, a1, a2, observe);
                    }
                    (*arcs, current, taken) = (trial, f, true);
                    observe(State { arcs, s1_aligned: a1, s2_aligned: a2, phi: current, layout });
                    break;
                }
                if found.is_some() || !freeze_crossing(layout, &trial, &mut frozen) {
                    halvings += 1;
                    if halvings > MAX_HALVINGS {
                        break;
                    }
                    h *= 0.5;
                }
            }
            if !taken {
                break;
            }
            moved = true;
        }
        if options.slide > 0.0 && layout.rule != crate::rules::Rule::Rotation {
            moved |= slide_vertices(layout, arcs, a1, a2, objective, options.slide * diag, &mut current);
            observe(State { arcs, s1_aligned: a1, s2_aligned: a2, phi: current, layout });
        }
        if !moved {
            break;
        }
        accepted = true;
        if realign {
            let Ok((t1, t2)) = layout.couple(arcs) else { break };
            *a1 = best_alignment(&t1, a1, options.icp_steps).1;
            *a2 = best_alignment(&t2, a2, options.icp_steps).1;
        }
    }
    accepted
}

/// Bisection steps on a step that crosses the balance line.
const BALANCE_BISECTIONS: usize = 6;

/// If the step from `from` to `to` (φ at each end in `phi`) crosses the
/// balance line of `targets`, bisects the point-by-point interpolation of
/// the arcs for it and shows every valid state on the way to `observe`.
#[allow(clippy::too_many_arguments)]
fn bisect_balance(
    layout: &Layout,
    from: &[Vec<Point>; 4],
    to: &[Vec<Point>; 4],
    phi: ((f64, f64), (f64, f64)),
    targets: (f64, f64),
    a1: &Polygon,
    a2: &Polygon,
    observe: &mut dyn FnMut(State),
) {
    let side = |p: (f64, f64)| p.0 / targets.0 - p.1 / targets.1;
    let (s0, s1) = (side(phi.0), side(phi.1));
    if s0 * s1 >= 0.0 || from.iter().zip(to).any(|(a, b)| a.len() != b.len()) {
        return;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..BALANCE_BISECTIONS {
        let t = 0.5 * (lo + hi);
        let mid: [Vec<Point>; 4] =
            std::array::from_fn(|k| from[k].iter().zip(&to[k]).map(|(p, q)| p.lerp(*q, t)).collect());
        let Some(f) = phis(layout, &mid, a1, a2) else { return };
        observe(State { arcs: &mid, s1_aligned: a1, s2_aligned: a2, phi: f, layout });
        if side(f) * s0 > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
    }
}

/// Samples at each end of an arc that bend to follow a sliding vertex.
const SLIDE_WINDOW: usize = 12;

/// Tries moving each tiling vertex by `d` mm along ±x and ±y, the arcs
/// bent over [`SLIDE_WINDOW`] samples at that end to follow and the
/// layout rebuilt, and keeps every move that lowers λ·φ1 + (1 − λ)·φ2.
/// Rotation needs a parallelogram and is not offered here.
fn slide_vertices(
    layout: &mut Layout,
    arcs: &mut [Vec<Point>; 4],
    a1: &Polygon,
    a2: &Polygon,
    objective: Objective,
    d: f64,
    current: &mut (f64, f64),
) -> bool {
    let mut moved = false;
    for k in 0..4 {
        for dir in [Point::new(d, 0.0), Point::new(-d, 0.0), Point::new(0.0, d), Point::new(0.0, -d)] {
            let mut v = layout.vertices;
            v[k] += dir;
            let Some(trial_layout) = Layout::new(layout.rule, v) else { continue };
            let mut trial = arcs.clone();
            // Arc k starts at vertex k, arc k − 1 ends there.
            let (start, end) = (&mut trial[k], k);
            let w = SLIDE_WINDOW.min(start.len() / 2).max(1) as f64;
            for (j, p) in start.iter_mut().enumerate() {
                *p += dir * (1.0 - j as f64 / w).max(0.0);
            }
            let before = &mut trial[(end + 3) % 4];
            let m = before.len();
            let w = SLIDE_WINDOW.min(m / 2).max(1) as f64;
            for (j, p) in before.iter_mut().enumerate() {
                *p += dir * (1.0 - (m - 1 - j) as f64 / w).max(0.0);
            }
            trial[k][0] = v[k];
            let last = trial[(k + 3) % 4].len() - 1;
            trial[(k + 3) % 4][last] = v[k];
            if let Some(f) = phis(&trial_layout, &trial, a1, a2)
                && objective.value(f) < objective.value(*current)
            {
                (*layout, *arcs, *current, moved) = (trial_layout, trial, f, true);
                break;
            }
        }
    }
    moved
}

/// The coupled pair of finished arcs, φ and TAR measured against the given
/// alignments after `icp_steps` of ICP each (which only ever lowers φ), and
/// E at `lambda`. `None` if the arcs do not tile.
#[allow(clippy::too_many_arguments)]
pub fn measured(
    layout: &Layout,
    arcs: [Vec<Point>; 4],
    s1_aligned: &Polygon,
    s2_aligned: &Polygon,
    lambda: f64,
    match_points: usize,
    weights: [f64; 4],
    icp_steps: usize,
) -> Option<Coupled> {
    let (t1, t2) = layout.couple(&arcs).ok()?;
    let a1 = best_alignment(&t1, s1_aligned, icp_steps).1;
    let a2 = best_alignment(&t2, s2_aligned, icp_steps).1;
    let n = match_points.max(16);
    let measure = |t: &Polygon, a: &Polygon| Deformation {
        phi: phi(t, a),
        tar: dsw(&Tar::of(t, n), &Tar::of(a, n), &DswOptions::default()).cost,
        insec: 0.0,
    };
    let (solid, hollow) = (measure(&t1, &a1), measure(&t2, &a2));
    let energy = lambda * solid.f() + (1.0 - lambda) * hollow.f();
    Some(Coupled { arcs, t1, t2, solid, hollow, energy, lambda, weights, s2_aligned: a2, s1_aligned: a1 })
}
