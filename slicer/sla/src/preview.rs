//! A front view (looking along +y) of the placed part with its supports and
//! pad, for the archive's thumbnails and the CLI's preview PNG.
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Transform};

use crate::{SlaError, SlaPlan};

/// An RGBA PNG of `width × height` pixels.
pub fn render(plan: &SlaPlan, width: u32, height: u32) -> Result<Vec<u8>, SlaError> {
    let mut pixmap =
        Pixmap::new(width, height).ok_or_else(|| SlaError::Preview(format!("bad size {width}×{height}")))?;
    pixmap.fill(Color::from_rgba8(236, 239, 241, 255));
    let Some(bounds) = plan.placed.mesh.bounds() else { return encode(&pixmap) };
    let support_box = plan.tree.bbox();
    let (mut x0, mut x1) = (bounds.min.x, bounds.max.x);
    if !support_box.is_empty() {
        x0 = x0.min(support_box.min.x);
        x1 = x1.max(support_box.max.x);
    }
    let (z0, z1) = (0.0, bounds.max.z);
    let margin = 0.05 * (x1 - x0).max(z1 - z0).max(1.0);
    let (x0, x1, z0, z1) = (x0 - margin, x1 + margin, z0 - margin, z1 + margin);
    let scale = (f64::from(width) / (x1 - x0)).min(f64::from(height) / (z1 - z0));
    let (cx, cz) = (0.5 * (x0 + x1), 0.5 * (z0 + z1));
    let transform = Transform::from_row(
        scale as f32,
        0.0,
        0.0,
        -scale as f32,
        (f64::from(width) / 2.0 - cx * scale) as f32,
        (f64::from(height) / 2.0 + cz * scale) as f32,
    );
    let mut fill = |points: &[(f64, f64)], color: Color, smooth: bool| {
        let mut b = PathBuilder::new();
        b.move_to(points[0].0 as f32, points[0].1 as f32);
        for p in &points[1..] {
            b.line_to(p.0 as f32, p.1 as f32);
        }
        b.close();
        if let Some(path) = b.finish() {
            let mut paint = Paint::default();
            paint.set_color(color);
            // Neighbouring mesh triangles drawn smooth would leave seams between them.
            paint.anti_alias = smooth;
            pixmap.fill_path(&path, &paint, FillRule::Winding, transform, None);
        }
    };
    // Pad, then supports behind the part, then the part shaded by a light
    // from the front left and above, far triangles first.
    let tree = &plan.tree;
    if !tree.pad.is_empty() {
        let b = tree.pad.bbox();
        fill(&[(b.min.x, 0.0), (b.max.x, 0.0), (b.max.x, tree.pad_top_z), (b.min.x, tree.pad_top_z)], grey(120), true);
    }
    for f in tree.pillars.iter().flat_map(|p| &p.solids) {
        fill(&[(f.x - f.r0, f.z0), (f.x + f.r0, f.z0), (f.x + f.r1, f.z1), (f.x - f.r1, f.z1)], grey(150), true);
    }
    for b in &tree.braces {
        let r = b.radius;
        fill(&[(b.a.x - r, b.a.z), (b.a.x + r, b.a.z), (b.b.x + r, b.b.z), (b.b.x - r, b.b.z)], grey(170), true);
    }
    let light = glam::DVec3::new(-0.4, -1.0, 0.7).normalize();
    let mut triangles: Vec<_> = plan.placed.mesh.corners().collect();
    triangles.sort_by(|a, b| (b[0].y + b[1].y + b[2].y).total_cmp(&(a[0].y + a[1].y + a[2].y)));
    for [a, b, c] in triangles {
        let n = (b - a).cross(c - a);
        if n.y >= 0.0 || n.length() == 0.0 {
            continue; // facing away from the viewer
        }
        let shade = 0.35 + 0.65 * n.normalize().dot(light).max(0.0);
        let color = Color::from_rgba((0.16 * shade) as f32, (0.70 * shade) as f32, (0.70 * shade) as f32, 1.0)
            .unwrap_or(Color::BLACK);
        fill(&[(a.x, a.z), (b.x, b.z), (c.x, c.z)], color, false);
    }
    encode(&pixmap)
}

fn grey(v: u8) -> Color {
    Color::from_rgba8(v, v, v, 255)
}

fn encode(pixmap: &Pixmap) -> Result<Vec<u8>, SlaError> {
    pixmap.encode_png().map_err(|e| SlaError::Preview(e.to_string()))
}
