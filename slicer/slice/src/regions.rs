//! Each layer split into what gets printed how: perimeters and gap fill per
//! island, then top, solid, bridge and sparse infill areas, and supports.
use dualtile_geom::{Join, Point, Region};
use rayon::prelude::*;

use crate::infill;
use crate::outline::offset;
use crate::perimeters::{Perimeters, perimeters};
use crate::support::{self, SupportLayer};
use crate::{Config, LayerStack};

/// A bridge: an area printed over air with lines spanning it in one direction.
#[derive(Debug, Clone)]
pub struct Bridge {
    pub area: Region,
    pub angle_rad: f64,
}

/// One connected part of a layer.
#[derive(Debug, Clone)]
pub struct Island {
    pub outline: Region,
    pub perimeters: Perimeters,
    /// Exposed to the top: printed as top solid infill.
    pub top: Region,
    /// Within the top/bottom solid layers, not exposed.
    pub solid: Region,
    pub bridges: Vec<Bridge>,
    pub sparse: Region,
}

/// A layer's classified areas.
#[derive(Debug, Clone, Default)]
pub struct LayerRegions {
    pub islands: Vec<Island>,
    pub support: SupportLayer,
}

/// Classifies every layer of the stack.
pub fn classify(stack: &LayerStack, config: &Config) -> Vec<LayerRegions> {
    let layers = &stack.layers;
    let print = &config.printer.print;
    let (top_n, bottom_n) = (print.top_solid_layers as usize, print.bottom_solid_layers as usize);
    let region_at =
        |i: isize| -> Option<&Region> { usize::try_from(i).ok().and_then(|i| layers.get(i)).map(|l| &l.region) };
    let mut out: Vec<LayerRegions> = layers
        .par_iter()
        .map(|layer| {
            // Cancelled: the rest stay empty; `slice` then returns Cancelled.
            if config.options.cancel.is_cancelled() {
                return LayerRegions { islands: Vec::new(), support: SupportLayer::default() };
            }
            let i = layer.index as isize;
            let s = config.spacing(layer.height_mm);
            let above = region_at(i + 1);
            let below = region_at(i - 1).filter(|_| i > 0);
            let islands = layer
                .region
                .parts
                .iter()
                .map(|part| {
                    let outline = Region { parts: vec![part.clone()] };
                    let perimeters = perimeters(&outline, print.perimeters, s);
                    let inner = &perimeters.inner;
                    // Thin walls leave nothing inside their perimeters: no surfaces to sort.
                    if inner.is_empty() {
                        let empty = Region::empty();
                        return Island {
                            outline,
                            perimeters,
                            top: empty.clone(),
                            solid: empty.clone(),
                            bridges: Vec::new(),
                            sparse: empty,
                        };
                    }
                    // Solid where any of the next `top_n` (previous `bottom_n`)
                    // layers lacks material: what all of them cover stays sparse.
                    let covered = covered_by(inner, (1..=top_n as isize).map(|k| region_at(i + k)));
                    let sparse_ok = covered_by(&covered, (1..=bottom_n as isize).map(|k| region_at(i - k)));
                    let top = match above {
                        Some(above) => inner.difference(above),
                        None => inner.clone(),
                    };
                    let mut bridges = Vec::new();
                    let mut bridged = Region::empty();
                    if let Some(below) = below {
                        for candidate in &inner.difference(below).difference(&top).parts {
                            let area = Region { parts: vec![candidate.clone()] };
                            if let Some(angle_rad) = bridge_angle(&area, below, s, print.max_bridge_length_mm) {
                                bridged = bridged.union(&area);
                                bridges.push(Bridge { area, angle_rad });
                            }
                        }
                    }
                    let solid = inner.difference(&sparse_ok).difference(&top).difference(&bridged);
                    let sparse = sparse_ok.difference(&top).difference(&bridged);
                    Island { outline, perimeters, top, solid, bridges, sparse }
                })
                .collect();
            LayerRegions { islands, support: SupportLayer::default() }
        })
        .collect();
    if config.options.cancel.is_cancelled() {
        return out;
    }
    let supports = support::generate(stack, &out, config);
    for (layer, support) in out.iter_mut().zip(supports) {
        layer.support = support;
    }
    out
}

/// The part of `region` that every given layer also covers (a missing layer covers nothing).
fn covered_by<'a>(region: &Region, others: impl Iterator<Item = Option<&'a Region>>) -> Region {
    let mut covered = region.clone();
    for other in others {
        match other {
            Some(o) => covered = covered.intersection(o),
            None => return Region::empty(),
        }
        if covered.is_empty() {
            break;
        }
    }
    covered
}

/// How far from the layer below a bridge line may end and still count as resting on it.
pub const ANCHOR_SLACK_MM: f64 = 0.05;

/// The direction to bridge `area` in, if lines in some direction all end on
/// the layer below and none is longer than `max_length`: the direction with
/// the shortest longest line.
pub fn bridge_angle(area: &Region, below: &Region, s: f64, max_length: f64) -> Option<f64> {
    if max_length <= 0.0 {
        return None;
    }
    // Bridge lines end where the part's bottom meets the layer below; allow
    // only grid-and-simplification slack, or a thin ledge would count as anchored.
    let anchor = offset(below, ANCHOR_SLACK_MM, Join::default());
    let mut best: Option<(f64, f64)> = None;
    for step in 0..12 {
        let angle = std::f64::consts::PI * step as f64 / 12.0;
        let lines = infill::lines(area, angle, s.max(0.5));
        if lines.is_empty() {
            continue;
        }
        let longest = lines.iter().map(|[a, b]| a.distance(*b)).fold(0.0, f64::max);
        let anchored = lines.iter().all(|[a, b]| anchor.contains(*a) && anchor.contains(*b));
        if anchored && longest <= max_length && best.is_none_or(|(l, _)| longest < l) {
            best = Some((longest, angle));
        }
    }
    best.map(|(_, angle)| angle)
}

/// Midpoint helper for tests and planning.
pub fn midpoint(a: Point, b: Point) -> Point {
    (a + b) * 0.5
}
