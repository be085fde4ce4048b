//! A surface with a 2D map: the input every later step of this crate works on.
//!
//! The map sends each mesh vertex to a point of the parameter plane (mm). Triangles are counter-clockwise in the
//! plane and counter-clockwise seen from outside in 3D, so the plane's orientation is the surface's. When
//! `u_period` is set the map wraps: the vertices on `u = 0` and `u = u_period` are the same points in 3D (a surface
//! of revolution unrolled), and a pattern laid over the plane must repeat with that period to close without a seam.
use dualtile_mesh::{Mesh, Vec3};
use serde::Serialize;

use crate::ShellError;

/// Edges as pairs of vertex indices.
pub type EdgeList = Vec<(u32, u32)>;

/// A triangle mesh with one parameter-plane point per vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct MappedSurface {
    pub mesh: Mesh,
    pub uv: Vec<[f64; 2]>,
    /// The map's period along u (mm), if the surface closes on itself around u.
    pub u_period: Option<f64>,
    /// Boundary loops of the 3D surface before any cut (an open cylinder has 2, a sphere 0, a bowl 1).
    pub boundary_loops: usize,
    /// Where the map's seams run, in words, for the report ("none": a revolution wraps without one).
    pub seams: Vec<String>,
}

/// How one face of the map stretches the surface: the singular values of the map's Jacobian from the parameter
/// plane to 3D (`sigma_max ≥ sigma_min`, 1 and 1 for an isometry).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FaceStretch {
    pub sigma_min: f64,
    pub sigma_max: f64,
}

impl FaceStretch {
    /// 3D area over parameter area.
    pub fn area_ratio(&self) -> f64 {
        self.sigma_min * self.sigma_max
    }

    /// How far a right angle in the plane can open or close on the surface (degrees).
    pub fn angle_distortion_deg(&self) -> f64 {
        let r = self.sigma_max / self.sigma_min.max(f64::MIN_POSITIVE);
        // A right angle between the singular directions' bisectors maps to 2·atan(1/r) at worst.
        (90.0 - 2.0 * (1.0 / r).atan().to_degrees()).abs()
    }
}

impl MappedSurface {
    /// Checks sizes, finiteness and orientation of the map.
    pub fn validate(&self) -> Result<(), ShellError> {
        if self.uv.len() != self.mesh.vertices.len() {
            return Err(ShellError::Surface(format!(
                "{} map points for {} vertices",
                self.uv.len(),
                self.mesh.vertices.len()
            )));
        }
        if self.mesh.triangles.is_empty() {
            return Err(ShellError::Surface("the surface has no triangles".into()));
        }
        if let Some(i) = self.uv.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err(ShellError::Surface(format!("map point {i} is not finite")));
        }
        if let Some(p) = self.u_period.filter(|p| !(p.is_finite() && *p > 0.0)) {
            return Err(ShellError::Surface(format!("u period {p} is not a positive length")));
        }
        let flipped = (0..self.mesh.triangles.len()).filter(|&t| self.uv_signed_area(t) < 0.0).count();
        if flipped > 0 {
            return Err(ShellError::Surface(format!(
                "{flipped} of {} faces are flipped in the map (it folds over)",
                self.mesh.triangles.len()
            )));
        }
        Ok(())
    }

    /// The map's open edges that are real edges of the surface, as vertex pairs: the *rims* (the 3D surface's
    /// own boundary) and the *seams* (edges whose twin, the same two points in 3D the other way round, is open too:
    /// a closed model's cut seam, or where two charts of a surface of revolution meet). A wrapping map's columns at
    /// `u = 0` and `u = u_period` are neither (the map closes there), nor are edges with no length in 3D (a pole
    /// row).
    pub fn outline_edges(&self) -> (EdgeList, EdgeList) {
        let open = crate::thicken::open_edges(&self.mesh);
        let scale = self.mesh.bounds().map_or(1.0, |b| b.size().max_element().max(1.0));
        let key = |v: u32| self.mesh.vertices[v as usize].to_array().map(f64::to_bits);
        let ends: std::collections::HashSet<([u64; 3], [u64; 3])> =
            open.iter().map(|&(a, b)| (key(a), key(b))).collect();
        let on_wrap = |v: u32| {
            self.u_period.is_some_and(|period| {
                let u = self.uv[v as usize][0];
                u.abs() <= 1e-9 * period || (u - period).abs() <= 1e-9 * period
            })
        };
        let (mut rims, mut seams) = (Vec::new(), Vec::new());
        for (a, b) in open {
            let length = self.mesh.vertices[a as usize].distance(self.mesh.vertices[b as usize]);
            if length <= 1e-9 * scale || (on_wrap(a) && on_wrap(b)) {
                continue;
            }
            if ends.contains(&(key(b), key(a))) { seams.push((a, b)) } else { rims.push((a, b)) }
        }
        (rims, seams)
    }

    pub fn uv_triangle(&self, t: usize) -> [glam::DVec2; 3] {
        self.mesh.triangles[t].map(|v| glam::DVec2::from_array(self.uv[v as usize]))
    }

    pub fn uv_signed_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.uv_triangle(t);
        0.5 * (b - a).perp_dot(c - a)
    }

    /// Stretch of every face (see [`FaceStretch`]); degenerate faces in the plane get `sigma = 0`.
    pub fn stretch(&self) -> Vec<FaceStretch> {
        (0..self.mesh.triangles.len()).map(|t| self.face_stretch(t)).collect()
    }

    fn face_stretch(&self, t: usize) -> FaceStretch {
        let [p0, p1, p2] = self.mesh.triangle(t);
        let [q0, q1, q2] = self.uv_triangle(t);
        let (e1, e2) = (q1 - q0, q2 - q0);
        let det = e1.perp_dot(e2);
        if det.abs() < 1e-300 {
            return FaceStretch { sigma_min: 0.0, sigma_max: 0.0 };
        }
        // J = [p1-p0, p2-p0] · [e1 e2]^-1 (3×2); its singular values from the 2×2 Gram matrix JᵀJ.
        let (d1, d2) = (p1 - p0, p2 - p0);
        let inv = [[e2.y / det, -e2.x / det], [-e1.y / det, e1.x / det]];
        let ju: Vec3 = d1 * inv[0][0] + d2 * inv[1][0];
        let jv: Vec3 = d1 * inv[0][1] + d2 * inv[1][1];
        let (a, b, c) = (ju.dot(ju), ju.dot(jv), jv.dot(jv));
        let mean = 0.5 * (a + c);
        let spread = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        FaceStretch { sigma_min: (mean - spread).max(0.0).sqrt(), sigma_max: (mean + spread).sqrt() }
    }
}

/// Finds the face of a map under a point of the parameter plane, and the point's barycentric coordinates in it:
/// a uniform grid of face boxes, then the face where the point is most inside.
#[derive(Debug)]
pub struct Locator<'a> {
    surface: &'a MappedSurface,
    origin: glam::DVec2,
    cell: f64,
    cols: usize,
    rows: usize,
    buckets: Vec<Vec<u32>>,
}

impl<'a> Locator<'a> {
    pub fn new(surface: &'a MappedSurface) -> Self {
        let (mut lo, mut hi) = (glam::DVec2::splat(f64::INFINITY), glam::DVec2::splat(f64::NEG_INFINITY));
        for p in &surface.uv {
            lo = lo.min(glam::DVec2::from_array(*p));
            hi = hi.max(glam::DVec2::from_array(*p));
        }
        let n = surface.mesh.triangles.len().max(1) as f64;
        let size = (hi - lo).max(glam::DVec2::splat(1e-9));
        // About two faces per cell.
        let cell = (size.x * size.y / n * 2.0).sqrt().max(1e-9);
        let cols = ((size.x / cell).ceil() as usize).clamp(1, 4096);
        let rows = ((size.y / cell).ceil() as usize).clamp(1, 4096);
        let mut locator = Self { surface, origin: lo, cell, cols, rows, buckets: vec![Vec::new(); cols * rows] };
        for t in 0..surface.mesh.triangles.len() {
            let tri = surface.uv_triangle(t);
            let (a, b) = tri.iter().fold((tri[0], tri[0]), |(a, b), p| (a.min(*p), b.max(*p)));
            let (c0, r0) = locator.cell_of(a);
            let (c1, r1) = locator.cell_of(b);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    locator.buckets[r * cols + c].push(t as u32);
                }
            }
        }
        locator
    }

    fn cell_of(&self, p: glam::DVec2) -> (usize, usize) {
        let q = (p - self.origin) / self.cell;
        ((q.x.max(0.0) as usize).min(self.cols - 1), (q.y.max(0.0) as usize).min(self.rows - 1))
    }

    /// The face containing `p` (within `slack` in barycentric terms) and the barycentric coordinates, clamped to
    /// the face. `None` when no face is near.
    pub fn locate(&self, p: glam::DVec2, slack: f64) -> Option<(usize, [f64; 3])> {
        let (c, r) = self.cell_of(p);
        let mut best: Option<(usize, [f64; 3], f64)> = None;
        for &t in &self.buckets[r * self.cols + c] {
            let [a, b, cc] = self.surface.uv_triangle(t as usize);
            let det = (b - a).perp_dot(cc - a);
            if det.abs() < 1e-300 {
                continue;
            }
            let l1 = (p - a).perp_dot(cc - a) / det;
            let l2 = (b - a).perp_dot(p - a) / det;
            let bary = [1.0 - l1 - l2, l1, l2];
            let worst = bary.iter().copied().fold(f64::INFINITY, f64::min);
            if best.as_ref().is_none_or(|b| worst > b.2) {
                best = Some((t as usize, bary, worst));
            }
        }
        let (t, bary, worst) = best?;
        if worst < -slack {
            return None;
        }
        let clamped = bary.map(|x| x.max(0.0));
        let sum: f64 = clamped.iter().sum();
        Some((t, clamped.map(|x| x / sum)))
    }

    /// The 3D point over `p`.
    pub fn map(&self, p: glam::DVec2, slack: f64) -> Option<Vec3> {
        let (t, bary) = self.locate(p, slack)?;
        let [a, b, c] = self.surface.mesh.triangle(t);
        Some(a * bary[0] + b * bary[1] + c * bary[2])
    }
}
