//! Support areas: overhangs found by the threshold angle, their shadow carried
//! down to the bed or the model, kept an XY gap from the model and a Z gap
//! under and over it, with a denser interface right under the part.
use dualtile_geom::{Join, Point, Polygon, Region};
use rayon::prelude::*;

use crate::outline::offset;
use crate::regions::LayerRegions;
use crate::{Config, LayerStack, SupportMode};

/// Support need not follow the model to a few µm: coarser arcs keep its outlines light.
const ARC: Join = Join::Round { max_error_mm: 0.02 };

/// Support areas of one layer.
#[derive(Debug, Clone, Default)]
pub struct SupportLayer {
    /// Sparse support.
    pub base: Region,
    /// Denser layers right under the part.
    pub interface: Region,
}

impl SupportLayer {
    pub fn all(&self) -> Region {
        self.base.union(&self.interface)
    }

    pub fn is_empty(&self) -> bool {
        self.base.is_empty() && self.interface.is_empty()
    }
}

/// Per layer, the area that hangs out beyond what the threshold angle allows
/// over the layer below, less what prints as a bridge.
pub fn overhangs(stack: &LayerStack, regions: &[LayerRegions], config: &Config) -> Vec<Region> {
    let print = &config.printer.print;
    let angle = print.support_overhang_threshold_deg.clamp(0.0, 89.0).to_radians();
    stack
        .layers
        .par_iter()
        .map(|layer| {
            let i = layer.index;
            if i == 0 {
                return Region::empty();
            }
            let s = config.spacing(layer.height_mm);
            let below = &stack.layers[i - 1].region;
            let reach = layer.height_mm * angle.tan();
            // What hangs out beyond the reach needs support, and with it the
            // whole band between it and the layer below: the bands of
            // consecutive layers then tile the shadow without stripes.
            let beyond = layer.region.difference(&offset(below, reach, ARC));
            if beyond.is_empty() {
                return Region::empty();
            }
            let mut overhang = layer.region.difference(below).intersection(&offset(&beyond, reach * 1.05 + 0.01, ARC));
            // A bridge spans its own area; the perimeters around it still get support.
            for island in &regions[i].islands {
                for bridge in &island.bridges {
                    overhang = overhang.difference(&offset(&bridge.area, s / 2.0, ARC));
                }
            }
            overhang.parts.retain(|p| p.area() > 0.25 * s * s);
            overhang
        })
        .collect()
}

/// Support areas for every layer.
pub fn generate(stack: &LayerStack, regions: &[LayerRegions], config: &Config) -> Vec<SupportLayer> {
    let n = stack.layers.len();
    let mut out = vec![SupportLayer::default(); n];
    if config.options.supports == SupportMode::Off || n < 2 {
        return out;
    }
    let print = &config.printer.print;
    let overhang = overhangs(stack, regions, config);
    if overhang.iter().all(Region::is_empty) {
        return out;
    }
    let (z_gap, interface_layers) = (print.support_z_gap_layers as usize, print.support_interface_layers as usize);
    let xy = print.support_xy_gap_mm;
    let grown: Vec<Region> = stack.layers.par_iter().map(|l| offset(&l.region, xy, ARC)).collect();

    // Where a column from the bed may stand: shrinks upward wherever the model is.
    let allowed: Option<Vec<Region>> = (config.options.supports == SupportMode::BuildplateOnly).then(|| {
        let everything = everything(stack);
        let mut free = everything;
        grown
            .iter()
            .map(|g| {
                free = free.difference(g);
                free.clone()
            })
            .collect()
    });

    let mut shadow = Region::empty();
    let mut raw = vec![Region::empty(); n];
    for i in (0..n).rev() {
        if let Some(o) = overhang.get(i + 1 + z_gap) {
            shadow = shadow.union(o);
        }
        // Support stops where it meets the model.
        shadow = shadow.difference(&stack.layers[i].region);
        if shadow.is_empty() {
            continue;
        }
        let mut area = shadow.difference(&grown[i]);
        // A Z gap over the model too: nothing right above its top surfaces.
        for k in 1..=z_gap {
            if let Some(g) = i.checked_sub(k).and_then(|j| grown.get(j)) {
                area = area.difference(g);
            }
        }
        if let Some(allowed) = &allowed {
            area = area.intersection(&allowed[i]);
        }
        raw[i] = area;
    }
    out.par_iter_mut().enumerate().for_each(|(i, layer)| {
        let s = config.spacing(stack.layers[i].height_mm);
        let mut area = raw[i].clone();
        area.parts.retain(|p| p.area() > 0.5 * s * s);
        if area.is_empty() {
            return;
        }
        let mut under_part = Region::empty();
        for k in (i + 1 + z_gap)..=(i + z_gap + interface_layers) {
            if let Some(l) = stack.layers.get(k) {
                under_part = under_part.union(&l.region);
            }
        }
        let interface = if interface_layers == 0 { Region::empty() } else { area.intersection(&under_part) };
        layer.base = area.difference(&interface);
        layer.interface = interface;
    });
    out
}

/// A rectangle well beyond everything in the stack.
fn everything(stack: &LayerStack) -> Region {
    let b = stack.layers.iter().fold(dualtile_geom::BoundingBox::EMPTY, |b, l| b.union(l.region.bbox())).expanded(10.0);
    Polygon::new(vec![Point::new(b.min.x, b.min.y), Point::new(b.max.x, b.min.y), b.max, Point::new(b.min.x, b.max.y)])
        .map(|p| Region::from_polygon(&p))
        .unwrap_or_default()
}
