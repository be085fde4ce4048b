//! The uv layout as SVG: triangles shaded by angle distortion, the outline in blue.
use std::fmt::Write;

use crate::Parametrisation;

/// Angle distortion drawn fully red.
const RED_AT_DEG: f64 = 30.0;

pub(crate) fn render(p: &Parametrisation) -> String {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in &p.uv {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
    let margin = 0.02 * size;
    // SVG's y axis points down: flip so the layout reads as in uv.
    let at = |q: [f64; 2]| (q[0] - lo[0] + margin, hi[1] - q[1] + margin);
    let (w, h) = (hi[0] - lo[0] + 2.0 * margin, hi[1] - lo[1] + 2.0 * margin);
    let stroke = size / 2000.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w:.3} {h:.3}" width="{:.0}mm" height="{:.0}mm">"#,
        w.max(1.0),
        h.max(1.0)
    );
    let _ = writeln!(
        s,
        "<title>uv layout: {} triangles, angle distortion mean {:.2}°, p95 {:.2}°, max {:.2}°; area ratio p05 {:.3}, p95 {:.3}</title>",
        p.summary.faces,
        p.summary.angle_mean_deg,
        p.summary.angle_p95_deg,
        p.summary.angle_max_deg,
        p.summary.area_ratio_p05,
        p.summary.area_ratio_p95
    );
    let _ = writeln!(s, r##"<g stroke="#555" stroke-width="{stroke:.4}" stroke-linejoin="round">"##);
    for (t, d) in p.mesh.triangles.iter().zip(&p.distortion) {
        let level = (d.angle_distortion_deg / RED_AT_DEG).clamp(0.0, 1.0);
        let gb = (255.0 * (1.0 - level)).round() as u8;
        let pts: Vec<String> = t
            .iter()
            .map(|&v| {
                let (x, y) = at(p.uv[v as usize]);
                format!("{x:.4},{y:.4}")
            })
            .collect();
        let _ = writeln!(s, r##"<polygon points="{}" fill="#ff{gb:02x}{gb:02x}"/>"##, pts.join(" "));
    }
    s.push_str("</g>\n");
    let outline: Vec<String> = p
        .boundary
        .iter()
        .map(|&v| {
            let (x, y) = at(p.uv[v as usize]);
            format!("{x:.4},{y:.4}")
        })
        .collect();
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="none" stroke="#1f5fd0" stroke-width="{:.4}"/>"##,
        outline.join(" "),
        4.0 * stroke
    );
    s.push_str("</svg>\n");
    s
}
