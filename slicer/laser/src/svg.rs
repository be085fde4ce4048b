//! cut.svg: millimetre units, y down, one group per operation, hairlines.
//!
//! LightBurn and VisiCut map paths to layers by stroke colour; Inkscape reads
//! `width`/`height` in mm with a matching `viewBox` as 1 user unit = 1 mm.
use std::fmt::Write;

use dualtile_geom::BoundingBox;
use dualtile_profiles::OperationColors;

use crate::paths::{CutPath, Operation};

/// Coordinates are written in micrometres: far below any kerf, and stable text for golden files.
pub fn num(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_owned() } else { s.to_owned() }
}

pub fn colour(colors: &OperationColors, op: Operation) -> &str {
    match op {
        Operation::Cut => &colors.cut,
        Operation::Score => &colors.score,
        Operation::Engrave => &colors.engrave,
    }
}

/// The document for `paths` (in cutting order) covering `extent` (mm, y up).
pub fn write(paths: &[CutPath], extent: BoundingBox, colors: &OperationColors, hairline_mm: f64) -> String {
    let size = extent.size();
    let (w, h) = (num(size.x), num(size.y));
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{w}mm\" height=\"{h}mm\" viewBox=\"0 0 {w} {h}\">"
    );
    for op in Operation::ALL {
        let group: Vec<&CutPath> = paths.iter().filter(|p| p.operation == op).collect();
        if group.is_empty() {
            continue;
        }
        let _ = writeln!(
            out,
            "  <g id=\"{name}\" inkscape:label=\"{name}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"{sw}\" \
             xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" inkscape:groupmode=\"layer\">",
            name = op.name(),
            c = colour(colors, op),
            sw = num(hairline_mm),
        );
        for path in group {
            let mut d = String::new();
            for (i, p) in path.points.iter().enumerate() {
                let (x, y) = (p.x - extent.min.x, extent.max.y - p.y);
                let _ = write!(d, "{}{},{}", if i == 0 { "M" } else { " L" }, num(x), num(y));
            }
            if path.closed {
                d.push_str(" Z");
            }
            let _ = writeln!(out, "    <path d=\"{d}\"/>");
        }
        out.push_str("  </g>\n");
    }
    out.push_str("</svg>\n");
    out
}
