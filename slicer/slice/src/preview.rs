//! PNG previews of a move plan: chosen layers side by side (model in one
//! colour, support in another), and a top-view thumbnail for G-code headers.
use dualtile_geom::raster::{Raster, RasterError, Rgba};
use dualtile_geom::{BoundingBox, Point};

use crate::plan::{LayerPlan, MovePlan, Step};

const BACKGROUND: Rgba = [255, 255, 255, 255];
const MODEL: Rgba = [230, 120, 20, 255];
const SUPPORT: Rgba = [30, 110, 220, 255];

/// Up to four interesting layers: the first, the one with the most support,
/// and two spread over the height.
pub fn chosen_layers(plan: &MovePlan) -> Vec<usize> {
    let n = plan.layers.len();
    if n == 0 {
        return Vec::new();
    }
    let support_length = |l: &LayerPlan| -> f64 {
        l.steps
            .iter()
            .map(|s| match s {
                Step::Extrude { path, role, .. } if role.is_support() => {
                    path.windows(2).map(|w| w[0].distance(w[1])).sum()
                }
                _ => 0.0,
            })
            .sum()
    };
    let most_support =
        (0..n).max_by(|&a, &b| support_length(&plan.layers[a]).total_cmp(&support_length(&plan.layers[b])));
    let mut chosen = vec![0, n / 3, 2 * n / 3];
    if let Some(k) = most_support.filter(|&k| support_length(&plan.layers[k]) > 0.0) {
        chosen.push(k);
    } else {
        chosen.push(n - 1);
    }
    chosen.sort_unstable();
    chosen.dedup();
    chosen
}

fn extent(plan: &MovePlan) -> BoundingBox {
    let mut b = BoundingBox::EMPTY;
    for layer in &plan.layers {
        for step in &layer.steps {
            if let Step::Extrude { path, .. } = step {
                for p in path {
                    b = b.including(*p);
                }
            }
        }
    }
    b
}

/// The chosen layers side by side, `panel_px` pixels tall.
pub fn layers_png(plan: &MovePlan, layers: &[usize], panel_px: u32) -> Result<Vec<u8>, RasterError> {
    let one = extent(plan).expanded(2.0);
    if one.is_empty() || layers.is_empty() {
        return Err(RasterError::EmptyWindow);
    }
    let step = one.size().x * 1.1;
    let count = layers.len() as f64;
    let window = BoundingBox::from_points(&[one.min, Point::new(one.min.x + step * count, one.max.y)]);
    let aspect = window.size().x / window.size().y;
    let width = ((f64::from(panel_px) * aspect).ceil() as u32).clamp(1, 8192);
    let mut raster = Raster::fit(width, panel_px, window, BACKGROUND)?;
    for (k, &index) in layers.iter().enumerate() {
        let Some(layer) = plan.layers.get(index) else { continue };
        let shift = Point::new(step * k as f64, 0.0);
        for s in &layer.steps {
            if let Step::Extrude { path, role, width_mm, .. } = s {
                let moved: Vec<Point> = path.iter().map(|p| *p + shift).collect();
                raster.stroke_polyline(&moved, if role.is_support() { SUPPORT } else { MODEL }, *width_mm);
            }
        }
    }
    raster.encode_png()
}

/// A top view of the whole print, higher layers drawn over lower ones and lighter.
pub fn thumbnail_png(plan: &MovePlan, width: u32, height: u32) -> Result<Vec<u8>, RasterError> {
    let window = extent(plan).expanded(1.0);
    let mut raster = Raster::fit(width, height, window, [0, 0, 0, 0])?;
    let n = plan.layers.len().max(1) as f64;
    for layer in &plan.layers {
        let t = layer.index as f64 / n;
        let shade = |c: u8| (f64::from(c) * (0.5 + 0.5 * t)).round() as u8;
        for s in &layer.steps {
            if let Step::Extrude { path, role, width_mm, .. } = s {
                if role.is_support() {
                    continue;
                }
                raster.stroke_polyline(path, [shade(MODEL[0]), shade(MODEL[1]), shade(MODEL[2]), 255], *width_mm);
            }
        }
    }
    raster.encode_png()
}
