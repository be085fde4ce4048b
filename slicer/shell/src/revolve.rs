//! Surfaces of revolution and their exact, seamless map: built-in primitives for users without a model.
//!
//! A profile `(r(s), z(s))` swept around the z axis is mapped conformally: `u = R·θ`, `v = R·∫ ds / r` with `R`
//! the largest radius. A conformal map keeps every tile's shape (only its size changes, by `r / R`), and it wraps
//! around with period `2πR`, so a pattern with a lattice vector of that length closes with no seam.
//!
//! Where the profile meets the axis (a sphere's poles, a bowl's or a vase's bottom) this band map shrinks tiles
//! to nothing. There the surface gets a second chart, a *cap*: the band's map composed with the complex
//! exponential, `ρ·e^{±iθ} = R·exp(±(v − v_join)/R)·e^{±iθ}`, a conformal disk (stereographic projection on a
//! sphere) that meets the band at the same scale on the join row. The join row is chosen where the worse of the
//! two charts' stretch (σ or 1/σ) is best: on a sphere at ±30° latitude, every tile between 0.87 and 1.15 times
//! its size in the plane. The cap disks lie apart from the band in the plane, so the one periodic pattern falls on
//! all three; holes keep clear of the joins (the cut's margin), and the cut zips each join shut
//! ([`crate::from_model::zip_chart_seams`]).
use std::f64::consts::{PI, TAU};

use dualtile_mesh::{Mesh, Vec3};

use crate::ShellError;
use crate::surface::MappedSurface;

/// A built-in primitive, sizes in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// A closed sphere of this diameter.
    Sphere { diameter: f64 },
    /// An open cylinder (a lampshade): diameter and height, both ends open.
    Cylinder { diameter: f64, height: f64 },
    /// A spherical cap open at the top: rim diameter and depth (a hemisphere when depth = diameter / 2).
    Bowl { diameter: f64, depth: f64 },
    /// A vase: a rounded flat bottom, a bulging wall and an open mouth; largest diameter and height.
    Vase { diameter: f64, height: f64 },
}

impl Primitive {
    /// Parses `sphere:100`, `cylinder:80x120`, `bowl:100` or `bowl:100x30`, `vase:80x150`.
    pub fn parse(spec: &str) -> Result<Self, ShellError> {
        let bad = |why: &str| ShellError::Primitive(format!("`{spec}`: {why}"));
        let (name, sizes) = spec
            .split_once(':')
            .ok_or_else(|| bad("expected NAME:SIZE, e.g. sphere:100, cylinder:80x120, bowl:100, vase:80x150"))?;
        let numbers: Vec<f64> = sizes
            .split(['x', 'X'])
            .map(|s| s.trim().parse::<f64>().ok().filter(|v| v.is_finite() && *v > 0.0))
            .collect::<Option<_>>()
            .ok_or_else(|| bad("sizes must be positive numbers in mm separated by `x`"))?;
        if let Some(v) = numbers.iter().find(|v| !(1.0..=2000.0).contains(*v)) {
            return Err(bad(&format!("{v} mm is outside 1..2000 mm")));
        }
        let primitive = match (name.trim().to_ascii_lowercase().as_str(), numbers.as_slice()) {
            ("sphere", [d]) => Self::Sphere { diameter: *d },
            ("cylinder" | "lampshade", [d, h]) => Self::Cylinder { diameter: *d, height: *h },
            ("bowl", [d]) => Self::Bowl { diameter: *d, depth: d / 2.0 },
            ("bowl", [d, h]) if *h <= d / 2.0 => Self::Bowl { diameter: *d, depth: *h },
            ("bowl", [_, _]) => return Err(bad("a bowl's depth can be at most half its diameter")),
            ("vase", [d, h]) => Self::Vase { diameter: *d, height: *h },
            ("sphere", _) => return Err(bad("a sphere takes one size: its diameter")),
            ("cylinder" | "lampshade" | "vase", _) => return Err(bad("takes two sizes: DIAMETERxHEIGHT")),
            ("bowl", _) => return Err(bad("a bowl takes DIAMETER or DIAMETERxDEPTH")),
            (other, _) => return Err(bad(&format!("unknown primitive `{other}`: sphere, cylinder, bowl or vase"))),
        };
        Ok(primitive)
    }

    /// The profile, sampled every `step` mm or finer, from the bottom up (so the surface's normal points out).
    pub fn profile(&self, step: f64) -> Vec<[f64; 2]> {
        match *self {
            Self::Sphere { diameter } => arc(diameter / 2.0, [0.0, 0.0], -PI / 2.0, PI / 2.0, step),
            Self::Cylinder { diameter, height } => line([diameter / 2.0, 0.0], [diameter / 2.0, height], step),
            Self::Bowl { diameter, depth } => {
                let radius = (diameter * diameter / 4.0 + depth * depth) / (2.0 * depth);
                let rim = (diameter / 2.0 / radius).asin();
                let end = if depth > radius { PI - rim } else { rim } - PI / 2.0;
                arc(radius, [0.0, radius], -PI / 2.0, end, step)
            }
            Self::Vase { diameter, height } => vase_profile(diameter, height, step),
        }
    }

    /// Boundary loops of the uncut surface.
    pub fn boundary_loops(&self) -> usize {
        match self {
            Self::Sphere { .. } => 0,
            Self::Cylinder { .. } => 2,
            Self::Bowl { .. } | Self::Vase { .. } => 1,
        }
    }

    /// The mapped surface with faces about `edge` mm across.
    pub fn surface(&self, edge: f64) -> MappedSurface {
        revolve(&self.profile(edge), edge, self.boundary_loops())
    }
}

fn line(a: [f64; 2], b: [f64; 2], step: f64) -> Vec<[f64; 2]> {
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    let n = ((len / step).ceil() as usize).max(1);
    (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
        })
        .collect()
}

fn arc(radius: f64, center: [f64; 2], from: f64, to: f64, step: f64) -> Vec<[f64; 2]> {
    let n = ((radius * (to - from).abs() / step).ceil() as usize).max(2);
    let mut points: Vec<[f64; 2]> = (0..=n)
        .map(|i| {
            let a = from + (to - from) * i as f64 / n as f64;
            [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
        })
        .collect();
    // The ends on the axis are exactly on it.
    for p in &mut points {
        if p[0].abs() < 1e-9 * radius {
            p[0] = 0.0;
        }
    }
    points
}

/// A flat bottom, a fillet tangent to a wall that bulges to the full diameter half-way up and narrows again to
/// about half of it at the mouth.
fn vase_profile(diameter: f64, height: f64, step: f64) -> Vec<[f64; 2]> {
    let big = diameter / 2.0;
    let fillet = (0.15 * big).min(0.1 * height);
    let radius = |t: f64| big * (0.7 + 0.3 * (PI * (1.5 * t - 0.25)).sin());
    let slope = |t: f64| big * 0.3 * 1.5 * PI * (PI * (1.5 * t - 0.25)).cos(); // dr/dt
    // The wall starts where the fillet ends, at the fillet's height; the fillet turns from the bottom's horizontal
    // to the wall's tangent there (dz/dt is about the wall's height).
    let wall_height = height - fillet;
    let tangent_angle = wall_height.atan2(slope(0.0));
    let a = tangent_angle - PI / 2.0;
    let (r0, z0) = (radius(0.0), fillet * (1.0 + a.sin()));
    let center = [r0 - fillet * a.cos(), fillet];
    let mut points = line([0.0, 0.0], [center[0], 0.0], step);
    points.pop();
    points.extend(arc(fillet, center, -PI / 2.0, a, step));
    let n = ((height / step).ceil() as usize * 2).max(8);
    for i in 1..=n {
        let t = i as f64 / n as f64;
        points.push([radius(t), z0 + (height - z0) * t]);
    }
    points
}

/// How a cap is joined to the band: the profile row where the cap's chart ends and the band's begins.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CapSplit {
    /// Profile row of the join (the cap holds the rows from the axis to it, the band the rows from it on).
    row: usize,
    /// Smallest of σ and 1/σ over the cap and at the join (1 for an isometry).
    quality: f64,
}

/// Sweeps a profile (r, z), r ≥ 0, around the z axis with the map described in the module docs: a wrapping
/// conformal band, and a conformal disk chart for each end of the profile on the axis.
pub fn revolve(profile: &[[f64; 2]], edge: f64, boundary_loops: usize) -> MappedSurface {
    let big = profile.iter().map(|p| p[0]).fold(0.0, f64::max);
    let period = TAU * big;
    let segments = ((period / edge).ceil() as usize).max(8);
    let last = profile.len() - 1;
    // Conformal v along the profile from row 0 (finite on every segment off the axis).
    let mut v = vec![0.0];
    for w in profile.windows(2) {
        v.push(v.last().copied().unwrap_or(0.0) + big * conformal_step(w[0], w[1]));
    }
    let bottom = (profile.len() > 2 && profile[0][0] == 0.0).then(|| best_split(profile, &v, big, false));
    let mut top = (profile.len() > 2 && profile[last][0] == 0.0).then(|| best_split(profile, &v, big, true));
    if let (Some(b), Some(t)) = (bottom, top)
        && b.row >= t.row
    {
        // A profile too short for a band between two caps: one cap to the other's join.
        top = Some(CapSplit { row: b.row, quality: t.quality });
    }
    let band = (bottom.map_or(0, |c| c.row), top.map_or(last, |c| c.row));
    let point = |j: usize, i: usize| {
        let theta = TAU * i as f64 / segments as f64;
        // The last column is the first one again in 3D, exactly.
        let (s, c) = if i == segments { (0.0, 1.0) } else { theta.sin_cos() };
        Vec3::new(profile[j][0] * c, profile[j][0] * s, profile[j][1])
    };
    let mut vertices = Vec::new();
    let mut uv = Vec::new();
    let mut triangles = Vec::new();
    // The band: rows band.0..=band.1, columns 0..=segments (u = 0 and u = period are the same points in 3D).
    for (j, &vj) in v.iter().enumerate().take(band.1 + 1).skip(band.0) {
        for i in 0..=segments {
            vertices.push(point(j, i));
            uv.push([period * i as f64 / segments as f64, vj]);
        }
    }
    let cols = segments as u32 + 1;
    for j in 0..(band.1 - band.0) as u32 {
        for i in 0..segments as u32 {
            let (a, b, c, d) = (j * cols + i, j * cols + i + 1, (j + 1) * cols + i + 1, (j + 1) * cols + i);
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let (v_lo, v_hi) = (v[band.0], v[band.1]);
    let mut seams = vec!["none around: the band wraps around the axis with period 2πR".to_owned()];
    for (split, is_top) in [(bottom, false), (top, true)] {
        let Some(split) = split else { continue };
        // The cap's disk, clear of the band in the plane (the charts only meet in 3D, along the join row).
        let center = if is_top { [0.5 * period, v_hi + 2.0 * big] } else { [0.5 * period, v_lo - 2.0 * big] };
        let rows: Vec<usize> = if is_top { (split.row..=last).collect() } else { (0..=split.row).collect() };
        let mut index = Vec::with_capacity(rows.len());
        for &j in &rows {
            if j == 0 || j == last {
                index.push(vec![vertices.len() as u32; segments]);
                vertices.push(Vec3::new(0.0, 0.0, profile[j][1]));
                uv.push(center);
                continue;
            }
            // ρ = R·exp(±(v − v_join)/R): the band's map composed with the complex exponential, so the cap is
            // conformal and meets the band at the same scale.
            let rho = big * ((v[j] - v[split.row]) / big * if is_top { -1.0 } else { 1.0 }).exp();
            let mut ring = Vec::with_capacity(segments);
            for i in 0..segments {
                let theta = TAU * i as f64 / segments as f64;
                // The bottom cap turns the other way round so that both keep the band's orientation.
                let angle = if is_top { theta } else { -theta };
                ring.push(vertices.len() as u32);
                vertices.push(point(j, i));
                uv.push([center[0] + rho * angle.cos(), center[1] + rho * angle.sin()]);
            }
            index.push(ring);
        }
        for k in 0..rows.len() - 1 {
            for i in 0..segments {
                let n = (i + 1) % segments;
                let (a, b, c, d) = (index[k][i], index[k][n], index[k + 1][n], index[k + 1][i]);
                for t in [[a, b, c], [a, c, d]] {
                    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                        triangles.push(t);
                    }
                }
            }
        }
        seams.push(format!(
            "{} cap: a conformal disk chart joined to the band at z = {:.1} mm (r = {:.1} mm); holes keep clear \
             of the join, which is zipped shut after the cut",
            if is_top { "top" } else { "bottom" },
            profile[split.row][1],
            profile[split.row][0],
        ));
    }
    MappedSurface { mesh: Mesh { vertices, triangles }, uv, u_period: Some(period), boundary_loops, seams }
}

/// ∫ ds / r over one profile segment (r linear along it); a segment ending on the axis counts as one from its
/// other end (its cap row is the pole, placed directly).
fn conformal_step(a: [f64; 2], b: [f64; 2]) -> f64 {
    let ds = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    let (lo, hi) = (a[0].min(b[0]), a[0].max(b[0]));
    if lo <= 0.0 {
        return ds / hi.max(f64::MIN_POSITIVE);
    }
    if hi - lo < 1e-9 * hi {
        return ds / hi;
    }
    ds * (hi / lo).ln() / (hi - lo)
}

/// The join row for the cap at the profile's start (or end, `top`): the one where the worse of the cap's and the
/// join's stretch (σ or 1/σ, whichever is smaller) is best. The band's stretch there is `r / R`.
fn best_split(profile: &[[f64; 2]], v: &[f64], big: f64, top: bool) -> CapSplit {
    let last = profile.len() - 1;
    let mut best = CapSplit { row: if top { last - 1 } else { 1 }, quality: 0.0 };
    let candidates: Vec<usize> = if top { (1..last).rev().collect() } else { (1..last).collect() };
    for k in candidates {
        let mut quality = profile[k][0] / big;
        let rows: Vec<usize> = if top { (k..last).collect() } else { (1..=k).collect() };
        for j in rows {
            let rho = big * ((v[j] - v[k]) / big * if top { -1.0 } else { 1.0 }).exp();
            let sigma = profile[j][0] / rho;
            quality = quality.min(sigma).min(1.0 / sigma);
        }
        if quality > best.quality {
            best = CapSplit { row: k, quality };
        }
        if profile[k][0] >= big {
            break;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_parse_with_sizes_and_bad_specs_are_named() {
        assert_eq!(Primitive::parse("sphere:100").unwrap(), Primitive::Sphere { diameter: 100.0 });
        assert_eq!(Primitive::parse("cylinder:80x120").unwrap(), Primitive::Cylinder { diameter: 80.0, height: 120.0 });
        assert_eq!(Primitive::parse("bowl:100").unwrap(), Primitive::Bowl { diameter: 100.0, depth: 50.0 });
        for bad in ["sphere", "sphere:-3", "cube:10", "cylinder:80", "bowl:100x80", "sphere:1e9", "vase:axb"] {
            let err = Primitive::parse(bad).unwrap_err().to_string();
            assert!(err.contains(bad), "{err}");
        }
    }

    #[test]
    fn the_cylinder_map_is_an_isometry_and_the_sphere_map_is_conformal_everywhere() {
        let cylinder = Primitive::Cylinder { diameter: 80.0, height: 60.0 }.surface(4.0);
        cylinder.validate().unwrap();
        for s in cylinder.stretch() {
            // Chords of the polygon are a little shorter than the arc.
            assert!(s.sigma_min > 0.99 && s.sigma_max < 1.001, "{s:?}");
        }
        let (rims, seams) = cylinder.outline_edges();
        assert!(seams.is_empty() && !rims.is_empty(), "a lampshade has its two rims and no chart seam");
        let sphere = Primitive::Sphere { diameter: 100.0 }.surface(3.0);
        sphere.validate().unwrap();
        for (t, s) in sphere.stretch().iter().enumerate() {
            let z = sphere.mesh.triangle(t).iter().map(|p| p.z).sum::<f64>() / 3.0;
            // Faces are flat, so the fan round a pole is a little less conformal than the rest.
            assert!(s.angle_distortion_deg() < 6.0, "face {t} at z {z}: {s:?}");
            assert!(s.sigma_min > 0.8 && s.sigma_max < 1.2, "face {t} at z {z}: {s:?}");
        }
        // Two joins, each a ring of edges open on both charts; no rim.
        let (rims, seams) = sphere.outline_edges();
        assert!(rims.is_empty(), "{rims:?}");
        let segments = (TAU * 50.0 / 3.0).ceil() as usize;
        assert_eq!(seams.len(), 4 * segments);
        let area: f64 = sphere.mesh.surface_area();
        assert!((area - PI * 1e4).abs() / (PI * 1e4) < 0.01, "{area}");
    }

    #[test]
    fn caps_go_where_the_profile_meets_the_axis() {
        for (spec, caps) in [("sphere:60", 2), ("bowl:70", 1), ("vase:60x70", 1), ("cylinder:60x40", 0)] {
            let surface = Primitive::parse(spec).unwrap().surface(4.0);
            surface.validate().unwrap();
            assert_eq!(surface.seams.len(), 1 + caps, "{spec}: {:?}", surface.seams);
            // Every chart seam edge has its twin: the joins close in 3D.
            let (_, seams) = surface.outline_edges();
            assert_eq!(seams.len() % 2, 0, "{spec}");
            assert_eq!(seams.is_empty(), caps == 0, "{spec}");
        }
    }
}
