//! The search over four-point choices × rules (Liu §4.2), and library
//! suggestions. Everything is deterministic: no randomness is used, parallel
//! results are sorted by (score, enumeration index) before they are cut.
use dualtile_geom::{Point, Polygon};
use rayon::prelude::*;
use serde::Serialize;

use dualtile_cancel::Cancel;

use crate::candidates::candidate_vertices;
use crate::flow::{FlowOptions, Objective, State, flow, flow_observed, measured};
use crate::morph::{Coupled, MorphOptions, best_alignment, morph, phi_alignment, polish};
use crate::rules::{Layout, Rule, nearest_parallelogram, pin_arcs, split_arcs};
use crate::shape::Shape;
use crate::tar::{DswOptions, Tar, dsw};

/// Search options. The default is the balanced search ([`Self::balanced`]);
/// [`Self::liu`] is Liu's energy at a fixed λ. The choices behind each
/// default, and what they were measured against, are in `docs/tiling.md`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SearchOptions {
    /// Rules tried (default all four).
    pub rules: Vec<Rule>,
    /// Candidate tiling vertices on S1 (default 20: 4845 four-point choices).
    pub candidates: usize,
    /// Schemes per rule kept after TAR matching for the full morph (default 4).
    pub shortlist_per_rule: usize,
    /// A rotation scheme's four points may be this far (share of S1's bounding
    /// box diagonal) from a parallelogram; they are then moved onto the
    /// nearest one (default 0.06).
    pub parallelogram_tolerance: f64,
    /// Every arc must hold at least this share of S1's contour (default 0.06).
    pub min_arc_share: f64,
    /// The hollow's area must be within this factor of S1's (default 4).
    pub max_area_ratio: f64,
    /// Isoperimetric-quotient fast reject in `suggest`: schemes whose hollow's
    /// quotient differs from S2's by more than this are not matched (default 0.2).
    pub iq_reject: f64,
    /// Also try every choice with its vertices pushed outwards by each of
    /// these shares of S1's bounding-box diagonal (default 0.03 and 0.015):
    /// a smooth point is a 180° corner, where copies rarely fit.
    pub spikes: Vec<f64>,
    /// Also try S2 mirrored (default true).
    pub mirror: bool,
    /// Morph options (λ, weights, sample counts).
    pub morph: MorphOptions,
    /// The best this many finished schemes of each candidate set (at least
    /// the `top_k` asked for; 0: none) get the hollow's phi from the search
    /// on phi itself ([`polish`]) and are ranked again (default 4). In
    /// `suggest`, 0 also leaves the refined shapes unpolished.
    pub polish: usize,
    /// The area flow run on the polished schemes at λ; a scheme keeps its
    /// result only where Liu's E falls ([`crate::flow`]).
    pub flow: FlowOptions,
    /// Trade the polished schemes by flowing them at each of these λ in
    /// turn (default empty), each flow starting where the previous ended;
    /// the state on the way with the lowest [`target_score`] wins, its
    /// `energy` is E at the λ it was reached with (`Coupled::lambda`).
    pub auto_lambdas: Vec<f64>,
    /// After the `auto_lambdas` (if any), flow the polished schemes on a
    /// smooth max(φ1 / 0.15, φ2 / 0.30) of this sharpness (default
    /// [`AUTO_SHARPNESS`]; 0 in [`Self::liu`]), keeping the best state as
    /// above; E is then taken at the weight the smooth max puts on the solid
    /// at that state.
    pub auto_sharpness: f64,
    /// Also enumerate the candidates of these counts (default
    /// [`AUTO_EXTRA_CANDIDATES`]; none in [`Self::liu`]): each
    /// count spreads its uniform samples differently, so the union holds
    /// schemes neither has alone. Every set gets its own shortlist per rule
    /// and its own `polish` best schemes.
    pub extra_candidates: Vec<usize>,
    /// Polled per scheme and per morph; once set, the search returns
    /// [`SearchError::Cancelled`] (default: never).
    pub cancel: Cancel,
}

impl SearchOptions {
    /// The balanced search, which is also [`Self::default`]: the schemes of
    /// 20 and of 16 candidates, the best 4 of each polished and flowed
    /// straight on the smooth max of [`target_score`], a step that crosses
    /// the balance φ1 / 0.15 = φ2 / 0.30 bisected for it. How it works and
    /// what it reaches: `docs/tiling.md`.
    pub fn balanced() -> Self {
        let mut o = Self::liu(0.5);
        o.auto_sharpness = AUTO_SHARPNESS;
        o.extra_candidates = AUTO_EXTRA_CANDIDATES.to_vec();
        o.flow.balance = Some((TARGET_PHI_SOLID, TARGET_PHI_HOLLOW));
        o
    }

    /// Liu's energy E at a fixed `lambda` (the weight of the solid shape),
    /// one candidate set, no trade: faster, but at λ = 0.5 the solid stays
    /// almost exact and the hollow takes all the distortion.
    pub fn liu(lambda: f64) -> Self {
        Self {
            rules: Rule::ALL.to_vec(),
            candidates: 20,
            shortlist_per_rule: 4,
            parallelogram_tolerance: 0.06,
            min_arc_share: 0.06,
            max_area_ratio: 4.0,
            iq_reject: 0.2,
            spikes: vec![0.03, 0.015],
            mirror: true,
            morph: MorphOptions { lambda, ..MorphOptions::default() },
            polish: 4,
            flow: FlowOptions::default(),
            auto_lambdas: Vec::new(),
            auto_sharpness: 0.0,
            extra_candidates: Vec::new(),
            cancel: Cancel::never(),
        }
    }

    /// [`Self::balanced`] for [`Lambda::Auto`], [`Self::liu`] for a fixed λ.
    pub fn for_lambda(lambda: Lambda) -> Self {
        match lambda {
            Lambda::Auto => Self::balanced(),
            Lambda::Fixed(l) => Self::liu(l),
        }
    }

    /// Whether the polished schemes are traded for [`target_score`].
    pub fn trades(&self) -> bool {
        !self.auto_lambdas.is_empty() || self.auto_sharpness > 0.0
    }

    /// The flows of a trade, in order.
    fn trade_objectives(&self) -> Vec<Objective> {
        let mut out: Vec<Objective> = self.auto_lambdas.iter().map(|&l| Objective::Weighted(l)).collect();
        if self.auto_sharpness > 0.0 {
            out.push(Objective::Target {
                solid: TARGET_PHI_SOLID,
                hollow: TARGET_PHI_HOLLOW,
                sharpness: self.auto_sharpness,
            });
        }
        out
    }
}

/// The vertex slide (`FlowOptions::slide`, share of the diagonal) as
/// measured in `docs/tiling.md`: not used by default.
pub const SLIDE_MEASURED: f64 = 0.005;

/// The fidelity targets the balanced search aims at (φ of Eq. 3).
pub const TARGET_PHI_SOLID: f64 = 0.15;
pub const TARGET_PHI_HOLLOW: f64 = 0.30;
/// The λ walk the balanced search used before the smooth max, for
/// `auto_lambdas` (not used by default; see `docs/tiling.md`).
pub const WALKED_LAMBDAS: [f64; 3] = [0.4, 0.3, 0.2];
/// Sharpness of the balanced search's smooth max.
pub const AUTO_SHARPNESS: f64 = 20.0;
/// The balanced search's second candidate count: each count spreads its
/// uniform samples elsewhere, so the two sets hold different schemes.
pub const AUTO_EXTRA_CANDIDATES: [usize; 1] = [16];

/// max(φ1 / 0.15, φ2 / 0.30): at most 1 when both targets are met.
pub fn target_score(c: &Coupled) -> f64 {
    (c.solid.phi / TARGET_PHI_SOLID).max(c.hollow.phi / TARGET_PHI_HOLLOW)
}

impl Default for SearchOptions {
    /// The balanced search ([`Self::balanced`]).
    fn default() -> Self {
        Self::balanced()
    }
}

/// How the search weighs the two shapes: `auto` (the default) balances
/// them, a number in [0, 1] is Liu's λ, the weight of the solid shape in E.
/// Read from the CLI's `--lambda` and a job spec's `[options.tiling] lambda`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Lambda {
    #[default]
    Auto,
    Fixed(f64),
}

impl Lambda {
    const EXPECTED: &'static str = "must be between 0 and 1 or `auto`";

    fn fixed(l: f64) -> Result<Self, String> {
        if (0.0..=1.0).contains(&l) { Ok(Self::Fixed(l)) } else { Err(format!("{}, got {l}", Self::EXPECTED)) }
    }
}

impl std::fmt::Display for Lambda {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Auto => f.write_str("auto"),
            Self::Fixed(l) => write!(f, "{l}"),
        }
    }
}

impl std::str::FromStr for Lambda {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "auto" {
            return Ok(Self::Auto);
        }
        match s.parse::<f64>() {
            Ok(l) => Self::fixed(l),
            Err(_) => Err(format!("{}, got {s}", Self::EXPECTED)),
        }
    }
}

impl<'de> serde::Deserialize<'de> for Lambda {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Lambda;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number between 0 and 1 or `auto`")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<Lambda, E> {
                if s == "auto" {
                    Ok(Lambda::Auto)
                } else {
                    Err(E::custom(format!("{}, got \"{s}\"", Lambda::EXPECTED)))
                }
            }
            fn visit_f64<E: serde::de::Error>(self, l: f64) -> Result<Lambda, E> {
                Lambda::fixed(l).map_err(E::custom)
            }
            fn visit_i64<E: serde::de::Error>(self, l: i64) -> Result<Lambda, E> {
                self.visit_f64(l as f64)
            }
            fn visit_u64<E: serde::de::Error>(self, l: u64) -> Result<Lambda, E> {
                self.visit_f64(l as f64)
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl Serialize for Lambda {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Auto => s.serialize_str("auto"),
            Self::Fixed(l) => s.serialize_f64(*l),
        }
    }
}

/// Why no tiling could be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchError {
    #[error("{option} must be {expected}, got {got}")]
    BadOption { option: &'static str, expected: &'static str, got: String },
    #[error(
        "no choice of four tiling vertices on `{shape}` gives non-overlapping copies under the rule(s) {rules}; try \
         another rule or a shape with deeper concavities"
    )]
    NoValidScheme { shape: String, rules: String },
    #[error("no library shape could be coupled with `{shape}`")]
    NoSuggestion { shape: String },
    #[error("the tiling search was cancelled")]
    Cancelled,
}

impl SearchOptions {
    pub fn validate(&self) -> Result<(), SearchError> {
        let bad = |option, expected, got: String| Err(SearchError::BadOption { option, expected, got });
        if !(0.0..=1.0).contains(&self.morph.lambda) {
            return bad("lambda", "between 0 and 1", self.morph.lambda.to_string());
        }
        if let Some(l) = self.auto_lambdas.iter().find(|l| !(0.0..=1.0).contains(*l)) {
            return bad("auto_lambdas", "between 0 and 1", l.to_string());
        }
        if !(self.auto_sharpness.is_finite() && self.auto_sharpness >= 0.0) {
            return bad("auto_sharpness", "finite and at least 0", self.auto_sharpness.to_string());
        }
        if self.rules.is_empty() {
            return bad("rules", "at least one rule", "none".into());
        }
        if self.candidates < 4 {
            return bad("candidates", "at least 4", self.candidates.to_string());
        }
        Ok(())
    }
}

/// The four vertices moved `spike` mm outwards along the contour's normal,
/// the arcs bent over `window` samples to follow. A smooth point is a
/// 180° corner, and two copies meeting there overlap unless their tangents
/// are exactly parallel; a slight spike gives them room to meet.
fn spiked(outline: &Polygon, idx: [usize; 4], spike: f64, window: usize) -> ([Point; 4], [Vec<Point>; 4]) {
    let pts = outline.points();
    let n = pts.len();
    let raw = split_arcs(outline, idx);
    if spike <= 0.0 {
        return (idx.map(|i| pts[i]), raw);
    }
    let offset = |i: usize| {
        let t = pts[(i + 1) % n] - pts[(i + n - 1) % n];
        // Outward normal of a counter-clockwise ring.
        Point::new(t.y, -t.x).normalize_or_zero() * spike
    };
    let d = idx.map(offset);
    let arcs = std::array::from_fn(|k| {
        let arc = &raw[k];
        let m = arc.len();
        let w = window.min(m / 2).max(1) as f64;
        arc.iter()
            .enumerate()
            .map(|(j, p)| {
                let from_start = (1.0 - j as f64 / w).max(0.0);
                let from_end = (1.0 - (m - 1 - j) as f64 / w).max(0.0);
                *p + d[k] * from_start + d[(k + 1) % 4] * from_end
            })
            .collect()
    });
    (std::array::from_fn(|k| pts[idx[k]] + d[k]), arcs)
}

/// A valid placement of S1: four vertex indices and a rule.
#[derive(Debug, Clone)]
pub struct Scheme {
    pub rule: Rule,
    pub indices: [usize; 4],
    pub layout: Layout,
    /// S1's arcs with their ends on the layout's vertices.
    pub arcs: [Vec<Point>; 4],
    /// The hollow M between the copies.
    pub hollow: Polygon,
    tar: Tar,
    iq: f64,
    /// Which candidate set it came from (0: `candidates`, k: the k-th of
    /// `extra_candidates`).
    pub source: usize,
}

/// Every valid scheme for S1, in enumeration order (candidate quadruples in
/// lexicographic order, rules in the order given).
pub fn schemes(s1: &Shape, options: &SearchOptions) -> Vec<Scheme> {
    let mut all = schemes_with(s1, options, options.candidates);
    // Another count places the uniform samples elsewhere: a wider set, not a finer one.
    for (source, &count) in options.extra_candidates.iter().enumerate() {
        for s in schemes_with(s1, options, count) {
            if !all.iter().any(|t| t.rule == s.rule && t.layout.vertices == s.layout.vertices) {
                all.push(Scheme { source: source + 1, ..s });
            }
        }
    }
    all
}

fn schemes_with(s1: &Shape, options: &SearchOptions, candidates: usize) -> Vec<Scheme> {
    let outline = &s1.outline;
    let n = outline.len();
    let cand = candidate_vertices(outline, candidates);
    let min_gap = ((n as f64 * options.min_arc_share).ceil() as usize).max(2);
    let diag = outline.bbox().diagonal();
    let mut quads = Vec::new();
    let c = cand.len();
    for i in 0..c {
        for j in i + 1..c {
            for k in j + 1..c {
                for l in k + 1..c {
                    let idx = [cand[i], cand[j], cand[k], cand[l]];
                    let gaps_ok = (0..4).all(|q| (idx[(q + 1) % 4] + n - idx[q]) % n >= min_gap);
                    if gaps_ok {
                        quads.push(idx);
                    }
                }
            }
        }
    }
    let spikes: Vec<f64> =
        std::iter::once(0.0).chain(options.spikes.iter().filter(|s| **s > 0.0).map(|s| s * diag)).collect();
    let mut jobs: Vec<([usize; 4], Rule, f64)> = Vec::with_capacity(quads.len() * options.rules.len() * spikes.len());
    for q in &quads {
        for r in &options.rules {
            for d in &spikes {
                jobs.push((*q, *r, *d));
            }
        }
    }
    // Most choices fail; find them on a coarse ring (every fourth sample
    // plus the candidates themselves), then confirm survivors at full resolution.
    let mut coarse_idx: Vec<usize> = (0..n).step_by(COARSE_STRIDE).chain(cand.iter().copied()).collect();
    coarse_idx.sort_unstable();
    coarse_idx.dedup();
    let coarse = Polygon::from_points_unchecked(coarse_idx.iter().map(|&i| outline.points()[i]).collect());
    let to_coarse = |i: usize| coarse_idx.binary_search(&i).expect("candidates are in the coarse ring");
    let coarse_window = (min_gap / 2).div_ceil(COARSE_STRIDE);
    let match_n = options.morph.match_points;
    jobs.par_iter()
        .filter(|&&(idx, rule, spike)| {
            // Cancelled: every remaining choice is dropped at once.
            !options.cancel.is_cancelled()
                && build(
                    &coarse,
                    idx.map(to_coarse),
                    rule,
                    spike,
                    coarse_window,
                    options.parallelogram_tolerance * diag,
                )
                .is_some()
        })
        .filter_map(|&(idx, rule, spike)| {
            let (layout, arcs, hollow) =
                build(outline, idx, rule, spike, min_gap / 2, options.parallelogram_tolerance * diag)?;
            let ratio = hollow.area() / s1.area();
            if ratio > options.max_area_ratio || ratio < 1.0 / options.max_area_ratio {
                return None;
            }
            let tar = Tar::of(&hollow, match_n);
            let iq = hollow.compactness();
            Some(Scheme { rule, indices: idx, layout, arcs, hollow, tar, iq, source: 0 })
        })
        .collect()
}

/// Stride of the coarse ring the enumeration pre-checks on.
const COARSE_STRIDE: usize = 4;

fn build(
    outline: &Polygon,
    idx: [usize; 4],
    rule: Rule,
    spike: f64,
    window: usize,
    parallelogram_tolerance: f64,
) -> Option<(Layout, [Vec<Point>; 4], Polygon)> {
    let (v, raw) = spiked(outline, idx, spike, window);
    let (vertices, arcs) = if rule == Rule::Rotation {
        let p = nearest_parallelogram(v);
        if (0..4).any(|q| p[q].distance(v[q]) > parallelogram_tolerance) {
            return None;
        }
        (p, pin_arcs(&raw, p))
    } else {
        (v, raw)
    };
    let layout = Layout::new(rule, vertices)?;
    let (_, hollow) = layout.couple(&arcs).ok()?;
    Some((layout, arcs, hollow))
}

/// One finished tiling scheme.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub scheme: Scheme,
    pub coupled: Coupled,
    /// TAR/DSW cost of matching S2 to the uncoupled hollow M.
    pub match_cost: f64,
    /// Whether S2 was used mirrored (its fidelity is then to the mirror image).
    pub mirrored: bool,
}

fn shortlist(
    schemes: &[Scheme],
    s2_tar: &Tar,
    s2_iq: Option<(f64, f64)>,
    per_rule: usize,
    rules: &[Rule],
) -> Vec<(f64, usize)> {
    let mut scored: Vec<(f64, usize)> = schemes
        .par_iter()
        .enumerate()
        .filter(|(_, s)| s2_iq.is_none_or(|(iq, tol)| (s.iq - iq).abs() <= tol))
        .map(|(i, s)| (dsw(&s.tar, s2_tar, &DswOptions::default()).cost, i))
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    // The best few of every rule, so that each rule gets its chance at the morph.
    let mut out = Vec::new();
    let sources = schemes.iter().map(|s| s.source).max().map_or(0, |m| m + 1);
    for source in 0..sources {
        for rule in rules {
            out.extend(
                scored
                    .iter()
                    .filter(|(_, i)| schemes[*i].rule == *rule && schemes[*i].source == source)
                    .take(per_rule)
                    .copied(),
            );
        }
    }
    out
}

fn finish(
    schemes: &[Scheme],
    picks: &[(f64, usize)],
    s1: &Shape,
    s2: &Shape,
    options: &SearchOptions,
) -> Vec<Candidate> {
    let mut done: Vec<(usize, Candidate)> = picks
        .par_iter()
        .filter_map(|&(cost, i)| {
            if options.cancel.is_cancelled() {
                return None;
            }
            let scheme = &schemes[i];
            let coupled = morph(&scheme.layout, &scheme.arcs, s1, s2, &options.morph)?;
            Some((i, Candidate { scheme: scheme.clone(), coupled, match_cost: cost, mirrored: false }))
        })
        .collect();
    done.sort_by(|a, b| a.1.coupled.energy.total_cmp(&b.1.coupled.energy).then(a.0.cmp(&b.0)));
    done.into_iter().map(|(_, c)| c).collect()
}

/// S2 as given, and (if allowed) mirrored: a dog facing the other way is
/// still a dog, and the flip rules mirror half the hollows anyway.
fn variants(s2: &Shape, mirror: bool) -> Vec<(bool, Shape)> {
    let mut out = vec![(false, s2.clone())];
    if mirror {
        let flip = dualtile_geom::DAffine2::from_scale(Point::new(-1.0, 1.0));
        out.push((true, Shape { name: s2.name.clone(), outline: s2.outline.transformed(flip) }));
    }
    out
}

fn rule_names(rules: &[Rule]) -> String {
    rules.iter().map(|r| r.name()).collect::<Vec<_>>().join(", ")
}

/// The best `top_k` tilings of S1 (solid) with S2 (hollow), best first.
pub fn tile(s1: &Shape, s2: &Shape, top_k: usize, options: &SearchOptions) -> Result<Vec<Candidate>, SearchError> {
    options.validate()?;
    let all = schemes(s1, options);
    options.cancel.check().map_err(|_| SearchError::Cancelled)?;
    tile_schemes(&all, s1, s2, top_k, options)
}

/// [`tile`] on S1's schemes as [`schemes`] enumerated them with `options`.
fn tile_schemes(
    all: &[Scheme],
    s1: &Shape,
    s2: &Shape,
    top_k: usize,
    options: &SearchOptions,
) -> Result<Vec<Candidate>, SearchError> {
    let no_scheme = || SearchError::NoValidScheme { shape: s1.name.clone(), rules: rule_names(&options.rules) };
    if all.is_empty() {
        return Err(no_scheme());
    }
    let per_rule = options.shortlist_per_rule.max(top_k.div_ceil(options.rules.len()));
    let mut done = Vec::new();
    for (mirrored, s2) in variants(s2, options.mirror) {
        let s2_tar = Tar::of(&s2.outline, options.morph.match_points);
        let picks = shortlist(all, &s2_tar, None, per_rule, &options.rules);
        done.extend(finish(all, &picks, s1, &s2, options).into_iter().map(|c| Candidate { mirrored, ..c }));
    }
    // Stable: ties keep the unmirrored, lower-index scheme first.
    options.cancel.check().map_err(|_| SearchError::Cancelled)?;
    done.sort_by(|a, b| a.coupled.energy.total_cmp(&b.coupled.energy));
    if options.trades() {
        // What the trade can reach, not E at λ, picks the schemes it gets (stable: ties keep E's order).
        done.sort_by(|a, b| predicted_score(&a.coupled).total_cmp(&predicted_score(&b.coupled)));
    }
    if !options.extra_candidates.is_empty() {
        // The best `polish` of every candidate set first (stable: each set keeps its order by E).
        let mut taken = vec![0usize; options.extra_candidates.len() + 1];
        let (mut front, mut back) = (Vec::new(), Vec::new());
        for c in done.drain(..) {
            if taken[c.scheme.source] < options.polish {
                taken[c.scheme.source] += 1;
                front.push(c);
            } else {
                back.push(c);
            }
        }
        front.extend(back);
        done = front;
    }
    let sets = options.extra_candidates.len() + 1;
    let polished = if options.polish == 0 { 0 } else { (options.polish * sets).max(top_k).min(done.len()) };
    done[..polished].par_iter_mut().for_each(|c| {
        if !options.cancel.is_cancelled() {
            polish(&mut c.coupled, &options.morph);
            // Also before a trade: skipping it left swan/lily 0.313 and camel/dog 0.326 (not 0.295, 0.317).
            flow_at_lambda(c, s1, options);
        }
    });
    options.cancel.check().map_err(|_| SearchError::Cancelled)?;
    if options.trades() {
        // Only the polished schemes are traded, whatever the E of the rest.
        done[..polished].sort_by(|a, b| a.coupled.energy.total_cmp(&b.coupled.energy));
        done[..polished].par_iter_mut().for_each(|c| trade(c, s1, options));
        options.cancel.check().map_err(|_| SearchError::Cancelled)?;
        // The traded schemes first, by score; the rest keep their order.
        done[..polished].sort_by(|a, b| {
            target_score(&a.coupled)
                .total_cmp(&target_score(&b.coupled))
                .then(a.coupled.energy.total_cmp(&b.coupled.energy))
        });
    } else {
        done.sort_by(|a, b| a.coupled.energy.total_cmp(&b.coupled.energy));
    }
    if done.is_empty() {
        return Err(no_scheme());
    }
    done.truncate(top_k.max(1));
    if options.trades() {
        // φ is Eq. 3 after the best similarity alignment; the trade took it
        // after ICP. The search on φ itself, for the returned tilings only.
        done.par_iter_mut().for_each(|c| polish_alignments(&mut c.coupled, &s1.outline, options));
        done.sort_by(|a, b| {
            target_score(&a.coupled)
                .total_cmp(&target_score(&b.coupled))
                .then(a.coupled.energy.total_cmp(&b.coupled.energy))
        });
    }
    Ok(done)
}

/// Where a scheme's trade is expected to end: moving a mm² of arc between
/// the tiles changes the symmetric difference of one by what it changes the
/// other's, so D = φ1·A1 + φ2·A2 (A = tile area) stays about constant along
/// the trade and the balance point φ1 / 0.15 = φ2 / 0.30 = s lies at
/// s = D / (0.15·A1 + 0.30·A2).
pub fn predicted_score(c: &Coupled) -> f64 {
    let (a1, a2) = (c.t1.area().abs(), c.t2.area().abs());
    (c.solid.phi * a1 + c.hollow.phi * a2) / (TARGET_PHI_SOLID * a1 + TARGET_PHI_HOLLOW * a2).max(f64::MIN_POSITIVE)
}

/// Both tiles' φ after the pattern search on φ itself ([`polish`] and
/// [`phi_alignment`]), S1's alignment started from ICP on S1 as given (the
/// solid stays in S1's frame); E is taken again at the pair's λ.
fn polish_alignments(c: &mut Coupled, s1: &Polygon, options: &SearchOptions) {
    let start = best_alignment(&c.t1, s1, options.flow.icp_steps).1;
    let (solid, aligned) = phi_alignment(&c.t1, &start, &options.morph.phi_steps);
    // fidelity.png draws S1 where its φ was measured: the alignment goes with the φ it gave.
    if solid < c.solid.phi {
        c.solid.phi = solid;
        c.s1_aligned = aligned;
    }
    polish(c, &options.morph);
}

/// The area flow at the scheme's λ, kept where it lowers Liu's E.
fn flow_at_lambda(c: &mut Candidate, s1: &Shape, options: &SearchOptions) {
    if options.flow.rounds == 0 {
        return;
    }
    let lambda = c.coupled.lambda;
    let mut layout = c.scheme.layout.clone();
    let found = flow(
        &mut layout,
        &c.coupled,
        &s1.outline,
        &c.coupled.s2_aligned,
        lambda,
        options.morph.match_points,
        &options.flow,
    );
    if let Some(f) = found
        && f.energy < c.coupled.energy
    {
        c.coupled = f;
        c.scheme.layout = layout;
    }
}

/// Flows the scheme at each weighted λ of `auto_lambdas` in turn and then
/// on the smooth max of [`target_score`] (if `auto_sharpness` > 0), each
/// flow from where the previous ended, and keeps the state on the way with
/// the lowest [`target_score`]: the flow trades area between the tiles
/// almost all at once (every traded mm² costs one tile what it gains the
/// other), so the best trade is usually a state in the middle of a flow,
/// often inside one step ([`FlowOptions::balance`]).
fn trade(c: &mut Candidate, s1: &Shape, options: &SearchOptions) {
    // (score, arcs, S1 and S2 as aligned, objective, φ, layout) of the best state seen.
    type Kept = (f64, [Vec<Point>; 4], Polygon, Polygon, Objective, (f64, f64), Layout);
    let score = |p: (f64, f64)| (p.0 / TARGET_PHI_SOLID).max(p.1 / TARGET_PHI_HOLLOW);
    let mut kept: Option<Kept> = None;
    let mut current = c.coupled.clone();
    let mut layout = c.scheme.layout.clone();
    let m = options.morph.match_points;
    for objective in options.trade_objectives() {
        if options.cancel.is_cancelled() {
            return;
        }
        let mut observe = |s: State| {
            let v = score(s.phi);
            if kept.as_ref().is_none_or(|k| v < k.0) {
                let arcs = s.arcs.clone();
                let (a1, a2) = (s.s1_aligned.clone(), s.s2_aligned.clone());
                kept = Some((v, arcs, a1, a2, objective, s.phi, s.layout.clone()));
            }
        };
        let s2 = current.s2_aligned.clone();
        let lambda = objective.lambda_at(current.solid.phi, current.hollow.phi);
        if let Some(f) =
            flow_observed(&mut layout, &current, &s1.outline, &s2, objective, lambda, m, &options.flow, &mut observe)
        {
            current = f;
        }
    }
    let Some((_, arcs, a1, a2, objective, phi, layout)) = kept else { return };
    // E is reported at the weight the state was reached with.
    let lambda = objective.lambda_at(phi.0, phi.1);
    if let Some(found) = measured(&layout, arcs, &a1, &a2, lambda, m, c.coupled.weights, options.flow.icp_steps)
        && target_score(&found) < target_score(&c.coupled)
    {
        c.coupled = found;
        c.scheme.layout = layout;
    }
}

/// A library shape ranked as S2 for a given S1.
#[derive(Debug, Clone)]
pub struct Suggestion {
    pub shape: Shape,
    /// Liu's E that ranked it (see [`suggest`]).
    pub energy: f64,
    pub best: Candidate,
}

/// Scores of a suggestion, for suggestions.json.
#[derive(Debug, Clone, Serialize)]
pub struct SuggestionScore {
    pub rank: usize,
    pub name: String,
    pub energy: f64,
    pub match_cost: f64,
    pub rule: Rule,
    pub fidelity_solid: f64,
    pub fidelity_hollow: f64,
}

/// Ranks `library` as the second shape for S1 (Liu Fig. 8): the schemes of
/// S1 are enumerated once; each library shape is matched only against
/// hollows (of the first candidate set) whose isoperimetric quotient is
/// close to its own (the fast reject), and its best few schemes are scored
/// with S1 kept as it is (w = 1, one energy evaluation each, Liu's E at
/// `morph.lambda`). The best `refine` shapes are then searched in full as
/// [`tile`] would. When that search trades (the balanced default) their
/// tilings are replaced but the ranking stays the fast one (the trade's E
/// is taken at each result's own λ and does not compare); at a fixed λ a
/// refined tiling replaces the fast one where its E is no higher, and the
/// refined shapes are re-ranked among themselves.
pub fn suggest(
    s1: &Shape,
    library: &[Shape],
    refine: usize,
    options: &SearchOptions,
) -> Result<Vec<Suggestion>, SearchError> {
    options.validate()?;
    let all = schemes(s1, options);
    options.cancel.check().map_err(|_| SearchError::Cancelled)?;
    if all.is_empty() {
        return Err(SearchError::NoValidScheme { shape: s1.name.clone(), rules: rule_names(&options.rules) });
    }
    // The fast ranking sees the first candidate set only: the others would
    // double its morphs, and it only orders shapes for the full search.
    let first: Vec<Scheme> = all.iter().filter(|s| s.source == 0).cloned().collect();
    let mut quick = options.clone();
    quick.morph.weights = vec![1.0];
    quick.morph.arc_sweeps = 0;
    // Mirrors double the matching work; only the shapes that get refined try them.
    quick.mirror = false;
    let per_rule = options.shortlist_per_rule.div_ceil(2).max(1);
    let rank = |s2: &Shape| -> Option<Candidate> {
        let iq = Some((s2.outline.compactness(), quick.iq_reject));
        let s2_tar = Tar::of(&s2.outline, quick.morph.match_points);
        let picks = shortlist(&first, &s2_tar, iq, per_rule, &quick.rules);
        finish(&first, &picks, s1, s2, &quick).into_iter().next()
    };
    let mut ranked: Vec<(usize, Suggestion)> = library
        .iter()
        .enumerate()
        .filter(|(_, s2)| s2.name != s1.name)
        .filter_map(|(li, s2)| {
            let best = rank(s2)?;
            Some((li, Suggestion { shape: s2.clone(), energy: best.coupled.energy, best }))
        })
        .collect();
    options.cancel.check().map_err(|_| SearchError::Cancelled)?;
    if ranked.is_empty() {
        return Err(SearchError::NoSuggestion { shape: s1.name.clone() });
    }
    let order =
        |a: &(usize, Suggestion), b: &(usize, Suggestion)| a.1.energy.total_cmp(&b.1.energy).then(a.0.cmp(&b.0));
    ranked.sort_by(order);
    let refine = refine.min(ranked.len());
    for (_, s) in &mut ranked[..refine] {
        let Ok(found) = tile_schemes(&all, s1, &s.shape, 1, options) else {
            options.cancel.check().map_err(|_| SearchError::Cancelled)?;
            continue;
        };
        let Some(best) = found.into_iter().next() else { continue };
        if options.trades() {
            s.best = best;
        } else if best.coupled.energy <= s.energy {
            s.energy = best.coupled.energy;
            s.best = best;
        }
    }
    options.cancel.check().map_err(|_| SearchError::Cancelled)?;
    if !options.trades() {
        ranked[..refine].sort_by(order);
    }
    Ok(ranked.into_iter().map(|(_, s)| s).collect())
}
