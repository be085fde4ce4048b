//! Surfaces of revolution and their exact, seamless map: built-in primitives for users without a model.
//!
//! A profile `(r(s), z(s))` swept around the z axis is mapped conformally: `u = R·θ`, `v = R·∫ ds / r` with `R`
//! the largest radius. A conformal map keeps every tile's shape (only its size changes, by `r / R`), and it wraps
//! around with period `2πR`, so a pattern with a lattice vector of that length closes with no seam. Where the
//! profile meets the axis (a sphere's poles, a bowl's bottom) the conformal `v` runs off to infinity; below
//! `r = POLE_FLOOR·R` the map switches to plain arc length, and that polar zone is left uncut (see
//! [`crate::cut`]'s stretch limits).
use std::f64::consts::{PI, TAU};

use dualtile_mesh::{Mesh, Vec3};

use crate::ShellError;
use crate::surface::MappedSurface;

/// Radius (as a fraction of the largest) below which the map stops being conformal near the axis.
pub const POLE_FLOOR: f64 = 0.25;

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

/// Sweeps a profile (r, z), r ≥ 0, around the z axis with the conformal map described in the module docs.
pub fn revolve(profile: &[[f64; 2]], edge: f64, boundary_loops: usize) -> MappedSurface {
    let big = profile.iter().map(|p| p[0]).fold(0.0, f64::max);
    let period = TAU * big;
    let segments = ((period / edge).ceil() as usize).max(8);
    // v along the profile.
    let mut v = vec![0.0];
    for w in profile.windows(2) {
        let ds = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
        let r = 0.5 * (w[0][0] + w[1][0]);
        v.push(v.last().copied().unwrap_or(0.0) + big * ds / r.max(POLE_FLOOR * big));
    }
    let mut vertices = Vec::new();
    let mut uv = Vec::new();
    for (j, p) in profile.iter().enumerate() {
        for i in 0..=segments {
            let u = period * i as f64 / segments as f64;
            let theta = TAU * i as f64 / segments as f64;
            // The last column is the first one again in 3D, exactly.
            let (s, c) = if i == segments { (0.0, 1.0) } else { theta.sin_cos() };
            vertices.push(Vec3::new(p[0] * c, p[0] * s, p[1]));
            uv.push([u, v[j]]);
        }
    }
    let cols = segments as u32 + 1;
    let mut triangles = Vec::new();
    for j in 0..profile.len() as u32 - 1 {
        for i in 0..segments as u32 {
            let (a, b, c, d) = (j * cols + i, j * cols + i + 1, (j + 1) * cols + i + 1, (j + 1) * cols + i);
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let seams = vec!["none: the map wraps around the axis with period 2πR".to_owned()];
    MappedSurface { mesh: Mesh { vertices, triangles }, uv, u_period: Some(period), boundary_loops, seams }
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
    fn the_cylinder_map_is_an_isometry_and_the_sphere_map_is_conformal_off_the_poles() {
        let cylinder = Primitive::Cylinder { diameter: 80.0, height: 60.0 }.surface(4.0);
        cylinder.validate().unwrap();
        for s in cylinder.stretch() {
            // Chords of the polygon are a little shorter than the arc.
            assert!(s.sigma_min > 0.99 && s.sigma_max < 1.001, "{s:?}");
        }
        let sphere = Primitive::Sphere { diameter: 100.0 }.surface(3.0);
        sphere.validate().unwrap();
        let stretch = sphere.stretch();
        for (t, s) in stretch.iter().enumerate() {
            let z = sphere.mesh.triangle(t).iter().map(|p| p.z).sum::<f64>() / 3.0;
            let r = (2500.0 - z * z).max(0.0).sqrt();
            if r > 0.4 * 50.0 {
                assert!(s.angle_distortion_deg() < 5.0, "face {t} at z {z}: {s:?}");
                assert!((s.sigma_max - r / 50.0).abs() < 0.05, "face {t} at z {z}: {s:?}");
            }
        }
        let area: f64 = sphere.mesh.surface_area();
        assert!((area - PI * 1e4).abs() / (PI * 1e4) < 0.01, "{area}");
    }
}
