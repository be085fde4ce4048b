//! G-code read back with the project's own reader into extrusion runs per
//! layer, for checks that trust nothing but the written file.
use dualtile_gcode::parse;
use dualtile_geom::{Join, Point, Polygon, Region};
use dualtile_slice::Role;

/// Consecutive extruding moves of one role between travels.
#[derive(Debug, Clone)]
pub struct Run {
    pub role: Role,
    pub points: Vec<Point>,
    /// Filament pushed along the run, mm.
    pub e_mm: f64,
}

#[derive(Debug, Clone, Default)]
pub struct ReadLayer {
    pub z: f64,
    pub height: f64,
    pub runs: Vec<Run>,
}

/// What the file says, layer by layer.
#[derive(Debug, Clone, Default)]
pub struct ReadBack {
    pub layers: Vec<ReadLayer>,
    /// Net filament over the whole file (retractions cancel), mm.
    pub filament_mm: f64,
    pub errors: Vec<String>,
}

impl ReadBack {
    pub fn parse(text: &str) -> Self {
        let mut out = Self::default();
        let (mut x, mut y, mut e_abs) = (0.0, 0.0, 0.0);
        let (mut relative_e, mut role) = (false, None::<Role>);
        let mut current: Option<Run> = None;
        for (number, line) in parse(text).into_iter().enumerate() {
            let line = match line {
                Ok(l) => l,
                Err((n, e)) => {
                    out.errors.push(format!("line {n}: {e}"));
                    continue;
                }
            };
            let _ = number;
            if let Some(comment) = &line.comment {
                if comment == "LAYER_CHANGE" {
                    flush(&mut out, &mut current);
                    out.layers.push(ReadLayer::default());
                } else if let Some(z) = comment.strip_prefix("Z:") {
                    if let Some(l) = out.layers.last_mut() {
                        l.z = z.parse().unwrap_or(f64::NAN);
                    }
                } else if let Some(h) = comment.strip_prefix("HEIGHT:") {
                    if let Some(l) = out.layers.last_mut() {
                        l.height = h.parse().unwrap_or(f64::NAN);
                    }
                } else if let Some(t) = comment.strip_prefix("TYPE:") {
                    flush(&mut out, &mut current);
                    role = Role::from_annotation(t);
                }
            }
            let Some(c) = line.command else { continue };
            match (c.letter, c.code) {
                ('M', 83) => relative_e = true,
                ('M', 82) => relative_e = false,
                ('G', 92) => {
                    if let Some(e) = c.get('E') {
                        e_abs = e;
                    }
                }
                ('G', 0 | 1) => {
                    let (nx, ny) = (c.get('X').unwrap_or(x), c.get('Y').unwrap_or(y));
                    let de = match c.get('E') {
                        Some(e) if relative_e => e,
                        Some(e) => {
                            let d = e - e_abs;
                            e_abs = e;
                            d
                        }
                        None => 0.0,
                    };
                    out.filament_mm += de;
                    let moved = nx != x || ny != y;
                    if moved && de > 0.0 {
                        let run = current.get_or_insert_with(|| Run {
                            role: role.unwrap_or(Role::Perimeter),
                            points: vec![Point::new(x, y)],
                            e_mm: 0.0,
                        });
                        run.points.push(Point::new(nx, ny));
                        run.e_mm += de;
                    } else if moved {
                        flush(&mut out, &mut current);
                    }
                    (x, y) = (nx, ny);
                }
                _ => {}
            }
        }
        flush(&mut out, &mut current);
        out
    }

    /// Filament of runs with the given roles, mm.
    pub fn filament_of(&self, keep: impl Fn(Role) -> bool) -> f64 {
        self.layers.iter().flat_map(|l| &l.runs).filter(|r| keep(r.role)).map(|r| r.e_mm).sum()
    }
}

fn flush(out: &mut ReadBack, current: &mut Option<Run>) {
    if let Some(run) = current.take() {
        if let Some(layer) = out.layers.last_mut() {
            layer.runs.push(run);
        }
    }
}

/// Points every `step` mm along a polyline, ends included.
pub fn samples(points: &[Point], step: f64) -> Vec<Point> {
    let mut out = Vec::new();
    for w in points.windows(2) {
        let n = (w[0].distance(w[1]) / step).ceil().max(1.0) as usize;
        for k in 0..n {
            out.push(w[0].lerp(w[1], k as f64 / n as f64));
        }
    }
    if let Some(last) = points.last() {
        out.push(*last);
    }
    out
}

/// What a layer's extrusions can carry above them, from the file alone: the
/// area inside its external perimeters and around its other lines (with
/// `support_roles`, only support lines count, with a band as wide as the
/// support's line gap), grown by `reach`.
pub fn footprint(layer: &ReadLayer, support_only: bool, support_gap: f64, reach: f64) -> Region {
    let loops: Vec<Polygon> = if support_only {
        Vec::new()
    } else {
        layer
            .runs
            .iter()
            .filter(|r| r.role == Role::ExternalPerimeter || r.role == Role::GapFill)
            .filter_map(|r| Polygon::new(r.points.clone()).ok())
            .collect()
    };
    let model = Region::from_even_odd(&loops);
    let mut bands: Vec<Polygon> = Vec::new();
    for run in layer.runs.iter().filter(|r| r.role != Role::ExternalPerimeter && (!support_only || r.role.is_support()))
    {
        let half = if run.role.is_support() { support_gap / 2.0 } else { 0.25 };
        for w in run.points.windows(2) {
            let d = w[1] - w[0];
            if d.length() < 1e-6 {
                continue;
            }
            let n = d.normalize().perp() * half;
            let t = d.normalize() * half;
            if let Ok(p) = Polygon::new(vec![w[0] - t - n, w[1] + t - n, w[1] + t + n, w[0] - t + n]) {
                bands.push(p);
            }
        }
    }
    model.union(&Region::union_of(&bands)).offset(reach, Join::default())
}
