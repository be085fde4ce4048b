//! From classified regions to the typed move plan: what prints in which
//! order, where to retract, how fast, and how much fan.
//!
//! Order in a layer: skirt and brim (first layer), support, then the islands
//! nearest-first; in each island the perimeters inside out (the external one
//! last, for a clean surface), gap fill, then infill. Loops start at their
//! vertex nearest to the nozzle and open paths are reversed when their far end
//! is nearer. A travel within an island is routed inside it ([`crate::travel`])
//! when that is not much longer; otherwise a travel retracts (and lifts) when
//! it is long and leaves the model's outline, where oozing would show.
use std::collections::HashMap;

use dualtile_geom::simplify::simplify_polyline;
use dualtile_geom::{Join, Point, Polygon, Region};
use rayon::prelude::*;

use crate::infill;
use crate::outline::offset;
use crate::perimeters::path_length;
use crate::plan::{LayerPlan, MovePlan, Role, Step};
use crate::regions::{Island, LayerRegions};
use crate::travel::{Boundary, legs_within};
use crate::{Config, Layer, LayerStack, width_for_spacing};

/// Paths are simplified to this deviation before they become moves: finer
/// than any nozzle resolves, coarse enough to keep the firmware's planner fed.
pub const RESOLUTION_MM: f64 = 0.0125;

/// One path to print before ordering.
#[derive(Debug, Clone)]
struct Path {
    points: Vec<Point>,
    closed: bool,
    role: Role,
    width_mm: f64,
}

pub fn plan(stack: &LayerStack, regions: &[LayerRegions], config: &Config) -> MovePlan {
    let start = stack.layers.first().map_or(Point::ZERO, |l| l.region.bbox().min);
    let layers = stack
        .layers
        .par_iter()
        .zip(regions.par_iter())
        .map(|(layer, classified)| {
            // Cancelled: the rest are left empty; `slice` then returns Cancelled.
            if config.options.cancel.is_cancelled() {
                LayerPlan { index: layer.index, z_mm: layer.z_mm, height_mm: layer.height_mm, steps: Vec::new() }
            } else {
                plan_layer(layer, classified, config, start)
            }
        })
        .collect();
    MovePlan { layers }
}

fn plan_layer(layer: &Layer, classified: &LayerRegions, config: &Config, start: Point) -> LayerPlan {
    let h = layer.height_mm;
    let s = config.spacing(h);
    let w = config.width();
    let mut groups: Vec<Vec<Path>> = Vec::new();
    if layer.index == 0 {
        groups.push(skirt_and_brim(&layer.region, &classified.support.all(), config, s, w));
    }
    let support = support_paths(layer, classified, config, s, w);
    if !support.is_empty() {
        groups.push(support);
    }
    let island_groups: Vec<Vec<Path>> =
        classified.islands.iter().map(|island| island_paths(island, layer.index, config, s, w, h)).collect();

    let edges = EdgeIndex::new(&layer.region);
    // Travel boundaries a quarter spacing inside each island (see `travel`).
    let boundaries: Vec<Boundary> = if config.options.avoid_crossing_perimeters {
        classified.islands.iter().map(|island| Boundary::new(&island.outline, s / 4.0)).collect()
    } else {
        Vec::new()
    };
    let min_travel = config.printer.retraction.min_travel_mm;
    let mut steps = Vec::new();
    let mut at = start;
    // The island the nozzle is in, when it last printed in one.
    let mut at_island: Option<usize> = None;
    let mut first_travel = true;
    let mut emit = |paths: Vec<Path>, island: Option<usize>, at: &mut Point, steps: &mut Vec<Step>| {
        for path in order(paths, *at) {
            let from = *at;
            let to = path.points[0];
            let routed = match (island, first_travel) {
                (Some(i), false) if at_island == Some(i) && !boundaries.is_empty() && !boundaries[i].is_empty() => {
                    legs_within(&boundaries[i], from, to, config.options.max_detour_ratio)
                }
                _ => None,
            };
            if let Some(legs) = routed {
                steps.extend(legs.into_iter().map(|(to, retract)| Step::Travel { to, retract }));
            } else {
                let long = from.distance(to) > min_travel;
                let retract = first_travel || (long && edges.crosses(from, to));
                steps.push(Step::Travel { to, retract });
            }
            first_travel = false;
            at_island = island;
            let mut points = path.points;
            if path.closed {
                points.push(points[0]);
            }
            let points = simplify_polyline(&points, RESOLUTION_MM);
            *at = *points.last().expect("paths have points");
            let speed = speed_for(path.role, layer.index, config);
            steps.push(Step::Extrude { path: points, role: path.role, width_mm: path.width_mm, speed_mm_s: speed });
        }
    };
    for group in groups {
        emit(group, None, &mut at, &mut steps);
    }
    // Islands nearest-first, each printed whole.
    let mut pending: Vec<(usize, Vec<Path>)> =
        island_groups.into_iter().enumerate().filter(|(_, g)| !g.is_empty()).collect();
    while !pending.is_empty() {
        let nearest = pending
            .iter()
            .enumerate()
            .map(|(i, (_, g))| {
                (i, g.iter().flat_map(|p| &p.points).map(|p| p.distance_squared(at)).fold(f64::MAX, f64::min))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(i, _)| i);
        let (island, group) = pending.swap_remove(nearest);
        emit(group, Some(island), &mut at, &mut steps);
    }
    let steps = cool(steps, layer.index, config);
    LayerPlan { index: layer.index, z_mm: layer.z_mm, height_mm: h, steps }
}

fn island_paths(island: &Island, index: usize, config: &Config, s: f64, w: f64, h: f64) -> Vec<Path> {
    let mut paths = Vec::new();
    let mut loops: Vec<_> = island.perimeters.loops.iter().collect();
    loops.sort_by_key(|l| std::cmp::Reverse(l.depth));
    for l in loops {
        let role = if l.depth == 0 { Role::ExternalPerimeter } else { Role::Perimeter };
        paths.push(Path { points: l.ring.points().to_vec(), closed: true, role, width_mm: w });
    }
    for g in &island.perimeters.gaps {
        paths.push(Path {
            points: g.points.clone(),
            closed: g.closed,
            role: Role::GapFill,
            width_mm: width_for_spacing(g.spacing_mm, h),
        });
    }
    let alternate = if index % 2 == 0 { std::f64::consts::FRAC_PI_4 } else { 3.0 * std::f64::consts::FRAC_PI_4 };
    let mut add_lines = |segments: Vec<[Point; 2]>, role: Role| {
        paths.extend(segments.into_iter().map(|[a, b]| Path { points: vec![a, b], closed: false, role, width_mm: w }));
    };
    add_lines(infill::lines(&island.solid, alternate, s), Role::SolidInfill);
    add_lines(infill::lines(&island.top, alternate, s), Role::TopSolidInfill);
    for bridge in &island.bridges {
        add_lines(infill::lines(&bridge.area, bridge.angle_rad, s), Role::BridgeInfill);
    }
    let density = config.density();
    if density > 0.0 {
        match config.pattern() {
            dualtile_profiles::InfillPattern::Rectilinear => {
                add_lines(infill::lines(&island.sparse, alternate, s / density), Role::InternalInfill);
            }
            dualtile_profiles::InfillPattern::Grid => {
                let spacing = (2.0 * s / density).max(s);
                add_lines(infill::lines(&island.sparse, std::f64::consts::FRAC_PI_4, spacing), Role::InternalInfill);
                add_lines(
                    infill::lines(&island.sparse, 3.0 * std::f64::consts::FRAC_PI_4, spacing),
                    Role::InternalInfill,
                );
            }
        }
    }
    paths
}

fn support_paths(layer: &Layer, classified: &LayerRegions, config: &Config, s: f64, w: f64) -> Vec<Path> {
    let support = &classified.support;
    let mut paths = Vec::new();
    if support.is_empty() {
        return paths;
    }
    // An outline holds the sparse lines together and keeps narrow columns from being missed.
    for ring in offset(&support.base, -s / 2.0, Join::Round { max_error_mm: 0.02 }).rings() {
        paths.push(Path { points: ring.points().to_vec(), closed: true, role: Role::SupportMaterial, width_mm: w });
    }
    let spacing = config.printer.print.support_spacing_mm.max(s);
    for [a, b] in infill::lines(&support.base, 0.0, spacing) {
        paths.push(Path { points: vec![a, b], closed: false, role: Role::SupportMaterial, width_mm: w });
    }
    let interface_angle = if layer.index % 2 == 0 { std::f64::consts::FRAC_PI_2 } else { 0.0 };
    for [a, b] in infill::lines(&support.interface, interface_angle, 1.5 * s) {
        paths.push(Path { points: vec![a, b], closed: false, role: Role::SupportMaterialInterface, width_mm: w });
    }
    paths
}

fn skirt_and_brim(first: &Region, support: &Region, config: &Config, s: f64, w: f64) -> Vec<Path> {
    let print = &config.printer.print;
    let mut paths = Vec::new();
    let brim_loops = (print.brim_width_mm / s).floor() as usize;
    let outers = |r: &Region| r.parts.iter().map(|p| p.outer.clone()).collect::<Vec<Polygon>>();
    let mut footprint = first.union(support);
    // Brim loops, outermost first so the brim grows inward onto the part.
    let mut brim = Vec::new();
    for k in 0..brim_loops {
        for ring in outers(&first.offset(s / 2.0 + k as f64 * s, Join::default())) {
            brim.push(ring);
        }
    }
    if brim_loops > 0 {
        footprint = footprint.union(&first.offset(brim_loops as f64 * s, Join::default()));
    }
    for k in (0..print.skirt_loops).rev() {
        let d = print.skirt_distance_mm + s / 2.0 + f64::from(k) * s;
        for ring in outers(&footprint.offset(d, Join::default())) {
            paths.push(Path { points: ring.points().to_vec(), closed: true, role: Role::SkirtBrim, width_mm: w });
        }
    }
    for ring in brim.into_iter().rev() {
        paths.push(Path { points: ring.points().to_vec(), closed: true, role: Role::SkirtBrim, width_mm: w });
    }
    paths
}

/// Greedy nearest-next order, keeping the given order of roles: paths are
/// taken role block by role block, as they were listed.
fn order(paths: Vec<Path>, mut at: Point) -> Vec<Path> {
    let mut out = Vec::with_capacity(paths.len());
    let mut blocks: Vec<Vec<Path>> = Vec::new();
    for p in paths {
        if p.points.len() < 2 {
            continue;
        }
        match blocks.last_mut() {
            Some(block) if block[0].role == p.role && block[0].closed == p.closed => block.push(p),
            _ => blocks.push(vec![p]),
        }
    }
    for mut block in blocks {
        // Large blocks are already in scanline order; greedy search on them costs more than it saves.
        if block.len() > 1500 {
            for p in block {
                at = *p.points.last().expect("points");
                out.push(p);
            }
            continue;
        }
        while !block.is_empty() {
            let (mut best, mut best_d, mut best_pos) = (0, f64::MAX, 0usize);
            for (i, p) in block.iter().enumerate() {
                if p.closed {
                    for (k, q) in p.points.iter().enumerate() {
                        let d = q.distance_squared(at);
                        if d < best_d {
                            (best, best_d, best_pos) = (i, d, k);
                        }
                    }
                } else {
                    let last = p.points.len() - 1;
                    for (k, q) in [(0, p.points[0]), (last, p.points[last])] {
                        let d = q.distance_squared(at);
                        if d < best_d {
                            (best, best_d, best_pos) = (i, d, k);
                        }
                    }
                }
            }
            let mut p = block.swap_remove(best);
            if p.closed {
                p.points.rotate_left(best_pos);
            } else if best_pos != 0 {
                p.points.reverse();
            }
            at = if p.closed { p.points[0] } else { *p.points.last().expect("points") };
            out.push(p);
        }
    }
    out
}

fn speed_for(role: Role, layer: usize, config: &Config) -> f64 {
    let s = &config.printer.speeds;
    let speed = match role {
        Role::ExternalPerimeter => s.external_perimeter_mm_s,
        Role::Perimeter | Role::SkirtBrim => s.perimeter_mm_s,
        Role::GapFill => s.gap_fill_mm_s,
        Role::InternalInfill => s.infill_mm_s,
        Role::SolidInfill => s.solid_infill_mm_s,
        Role::TopSolidInfill => s.top_solid_infill_mm_s,
        Role::BridgeInfill => s.bridge_mm_s,
        Role::SupportMaterial | Role::SupportMaterialInterface => s.support_mm_s,
    };
    if layer == 0 { speed.min(s.first_layer_mm_s) } else { speed }
}

/// Fan per the material's cooling rules, and slow-down of layers printed
/// faster than the minimum layer time.
fn cool(mut steps: Vec<Step>, layer: usize, config: &Config) -> Vec<Step> {
    let cooling = &config.filament.cooling;
    let time: f64 = steps
        .iter()
        .map(|s| match s {
            Step::Extrude { path, speed_mm_s, .. } => path_length(path, false) / speed_mm_s,
            _ => 0.0,
        })
        .sum();
    let short = time > 0.0 && time < cooling.slowdown_below_layer_time_s;
    if short {
        let factor = time / cooling.slowdown_below_layer_time_s;
        for step in &mut steps {
            if let Step::Extrude { speed_mm_s, .. } = step {
                *speed_mm_s = (*speed_mm_s * factor).max(cooling.min_print_speed_mm_s.min(*speed_mm_s));
            }
        }
    }
    let fan_on = layer >= cooling.disable_fan_first_layers as usize;
    let layer_fan = if !fan_on {
        0.0
    } else if short {
        cooling.fan_max_percent
    } else {
        cooling.fan_min_percent
    };
    let mut out = Vec::with_capacity(steps.len() + 2);
    out.push(Step::Fan { percent: layer_fan });
    let mut current = layer_fan;
    for step in steps {
        if let Step::Extrude { role, .. } = &step {
            let want = if *role == Role::BridgeInfill && fan_on { cooling.bridge_fan_percent } else { layer_fan };
            if want != current {
                out.push(Step::Fan { percent: want });
                current = want;
            }
        }
        out.push(step);
    }
    out
}

/// The outline's edges bucketed on a grid, to ask cheaply whether a travel crosses it.
struct EdgeIndex {
    cell: f64,
    buckets: HashMap<(i64, i64), Vec<(Point, Point)>>,
}

impl EdgeIndex {
    fn new(region: &Region) -> Self {
        let cell = 2.0;
        let mut buckets: HashMap<(i64, i64), Vec<(Point, Point)>> = HashMap::new();
        for ring in region.rings() {
            for (a, b) in ring.edges() {
                let (lo, hi) = (a.min(b), a.max(b));
                for cx in (lo.x / cell).floor() as i64..=(hi.x / cell).floor() as i64 {
                    for cy in (lo.y / cell).floor() as i64..=(hi.y / cell).floor() as i64 {
                        buckets.entry((cx, cy)).or_default().push((a, b));
                    }
                }
            }
        }
        Self { cell, buckets }
    }

    fn crosses(&self, a: Point, b: Point) -> bool {
        let (lo, hi) = (a.min(b), a.max(b));
        for cx in (lo.x / self.cell).floor() as i64..=(hi.x / self.cell).floor() as i64 {
            for cy in (lo.y / self.cell).floor() as i64..=(hi.y / self.cell).floor() as i64 {
                if let Some(edges) = self.buckets.get(&(cx, cy)) {
                    if edges.iter().any(|&(c, d)| segments_cross(a, b, c, d)) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

/// Half-open at ring vertices (see [`crate::travel`]), so a travel through a
/// hole's vertex is still seen to cross its outline.
fn segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool {
    crate::travel::proper_crossing(a, b, c, d).is_some()
}
