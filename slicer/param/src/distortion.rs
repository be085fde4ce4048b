//! How far a flattening is from an isometry, per triangle and over the whole surface.
//!
//! For triangle t, J_t is the 2×2 Jacobian of the linear map from the triangle in its own 3D plane to its uv
//! image, with singular values σ₁ ≥ σ₂ (σ₂ negative for a flipped triangle):
//! * `area_ratio` = σ₁σ₂ = uv area / 3D area (1 = area kept; negative = flipped);
//! * `angle_distortion_deg` = 2·asin((σ₁ − |σ₂|)/(σ₁ + |σ₂|)) in degrees: the largest change of any angle between
//!   two directions in the triangle (0 for a similarity, 90° in the limit of a collapse);
//! * stretch = max(σ₁, 1/|σ₂|): the worst length scaling either way, which the seam search minimises.
use dualtile_mesh::Mesh;
use serde::{Deserialize, Serialize};

/// Distortion of one triangle; see the module documentation for the definitions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FaceDistortion {
    /// uv area / 3D area (negative if the triangle is flipped).
    pub area_ratio: f64,
    /// Largest change of an angle, degrees.
    pub angle_distortion_deg: f64,
    /// σ₁ ≥ |σ₂| of the Jacobian; σ₂ carries the sign of its determinant.
    pub singular_values: [f64; 2],
}

impl FaceDistortion {
    /// max(σ₁, 1/|σ₂|): how much the worst direction is stretched or shrunk.
    pub fn stretch(&self) -> f64 {
        let [s1, s2] = self.singular_values;
        s1.max(1.0 / s2.abs())
    }
}

/// The distortion of the whole flattening. Percentiles are weighted by 3D area: `p95` is the value that 95 % of
/// the surface is at or below.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DistortionSummary {
    pub faces: usize,
    /// Triangles with a non-positive area ratio (0 for a valid map).
    pub flipped: usize,
    /// Area-weighted mean.
    pub angle_mean_deg: f64,
    pub angle_p50_deg: f64,
    pub angle_p95_deg: f64,
    pub angle_max_deg: f64,
    pub area_ratio_min: f64,
    pub area_ratio_p05: f64,
    pub area_ratio_p50: f64,
    pub area_ratio_p95: f64,
    pub area_ratio_max: f64,
    /// Area-weighted mean of |ln area_ratio| (0 when every triangle keeps its area).
    pub area_log_mean: f64,
    pub stretch_p95: f64,
    pub stretch_max: f64,
}

/// Singular values of [[a, b], [c, d]] as (σ₁, signed σ₂), and nothing else needed.
pub(crate) fn singular_values(j: [f64; 4]) -> [f64; 2] {
    let [a, b, c, d] = j;
    let (e, f, g, h) = (0.5 * (a + d), 0.5 * (a - d), 0.5 * (c + b), 0.5 * (c - b));
    let (q, r) = (e.hypot(h), f.hypot(g));
    [q + r, q - r]
}

pub(crate) fn face(p: [dualtile_mesh::Vec3; 3], u: [[f64; 2]; 3]) -> FaceDistortion {
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let l = e1.length();
    let x2 = e2.dot(e1) / l;
    let y2 = e1.cross(e2).length() / l;
    let (a, b) = ([u[1][0] - u[0][0], u[1][1] - u[0][1]], [u[2][0] - u[0][0], u[2][1] - u[0][1]]);
    // J = [a b] · [[l, x2], [0, y2]]⁻¹
    let det = l * y2;
    let inv = [y2 / det, -x2 / det, 0.0, l / det];
    let j = [
        a[0] * inv[0] + b[0] * inv[2],
        a[0] * inv[1] + b[0] * inv[3],
        a[1] * inv[0] + b[1] * inv[2],
        a[1] * inv[1] + b[1] * inv[3],
    ];
    let [s1, s2] = singular_values(j);
    let k = (s1 - s2.abs()) / (s1 + s2.abs());
    let angle = if k.is_finite() { 2.0 * k.clamp(0.0, 1.0).asin().to_degrees() } else { 180.0 };
    FaceDistortion { area_ratio: s1 * s2, angle_distortion_deg: angle, singular_values: [s1, s2] }
}

pub(crate) fn per_face(mesh: &Mesh, uv: &[[f64; 2]]) -> Vec<FaceDistortion> {
    mesh.triangles.iter().zip(mesh.corners()).map(|(t, p)| face(p, t.map(|v| uv[v as usize]))).collect()
}

/// Signed uv area of all triangles.
pub(crate) fn uv_area(mesh: &Mesh, uv: &[[f64; 2]]) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| uv[v as usize]);
            0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        })
        .sum()
}

/// The value below which `fraction` of the total weight lies.
fn weighted_percentile(values: &mut [(f64, f64)], fraction: f64) -> f64 {
    values.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = values.iter().map(|v| v.1).sum();
    let mut run = 0.0;
    for &(v, w) in values.iter() {
        run += w;
        if run >= fraction * total {
            return v;
        }
    }
    values.last().map_or(0.0, |v| v.0)
}

impl DistortionSummary {
    pub(crate) fn new(mesh: &Mesh, faces: &[FaceDistortion]) -> Self {
        let weights: Vec<f64> = mesh.corners().map(|[a, b, c]| 0.5 * (b - a).cross(c - a).length()).collect();
        let total: f64 = weights.iter().sum();
        let mut angle: Vec<(f64, f64)> =
            faces.iter().zip(&weights).map(|(f, &w)| (f.angle_distortion_deg, w)).collect();
        let mut area: Vec<(f64, f64)> = faces.iter().zip(&weights).map(|(f, &w)| (f.area_ratio, w)).collect();
        let mut stretch: Vec<(f64, f64)> = faces.iter().zip(&weights).map(|(f, &w)| (f.stretch(), w)).collect();
        let max = |v: &[(f64, f64)]| v.iter().map(|x| x.0).fold(f64::NEG_INFINITY, f64::max);
        let min = |v: &[(f64, f64)]| v.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
        Self {
            faces: faces.len(),
            flipped: faces.iter().filter(|f| f.area_ratio <= 0.0).count(),
            angle_mean_deg: angle.iter().map(|(v, w)| v * w).sum::<f64>() / total,
            angle_p50_deg: weighted_percentile(&mut angle, 0.5),
            angle_p95_deg: weighted_percentile(&mut angle, 0.95),
            angle_max_deg: max(&angle),
            area_ratio_min: min(&area),
            area_ratio_p05: weighted_percentile(&mut area, 0.05),
            area_ratio_p50: weighted_percentile(&mut area, 0.5),
            area_ratio_p95: weighted_percentile(&mut area, 0.95),
            area_ratio_max: max(&area),
            area_log_mean: area.iter().map(|(v, w)| v.abs().ln().abs() * w).sum::<f64>() / total,
            stretch_p95: weighted_percentile(&mut stretch, 0.95),
            stretch_max: max(&stretch),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_mesh::Vec3;

    fn tri() -> [Vec3; 3] {
        [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.5, 1.5, 0.0)]
    }

    #[test]
    fn a_rotated_copy_has_no_distortion() {
        let a = 0.4f64;
        let r = |p: Vec3| [a.cos() * p.x - a.sin() * p.y + 3.0, a.sin() * p.x + a.cos() * p.y - 1.0];
        let d = face(tri(), tri().map(r));
        assert!((d.area_ratio - 1.0).abs() < 1e-12);
        assert!(d.angle_distortion_deg.abs() < 1e-6);
    }

    #[test]
    fn uniform_scaling_keeps_angles_and_an_axis_stretch_has_the_textbook_angle() {
        let d = face(tri(), tri().map(|p| [3.0 * p.x, 3.0 * p.y]));
        assert!((d.area_ratio - 9.0).abs() < 1e-12);
        assert!(d.angle_distortion_deg.abs() < 1e-6);
        // Stretch x by 3: σ = (3, 1). Directions at ±60° from the x axis (an angle of 120°) go to ±30° (60°):
        // the largest change, 2·asin((3 − 1)/(3 + 1)) = 60°.
        let d = face(tri(), tri().map(|p| [3.0 * p.x, p.y]));
        assert!((d.area_ratio - 3.0).abs() < 1e-12);
        assert!((d.angle_distortion_deg - 60.0).abs() < 1e-9, "{}", d.angle_distortion_deg);
        assert!((d.stretch() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_mirror_image_has_a_negative_area_ratio() {
        let d = face(tri(), tri().map(|p| [p.x, -p.y]));
        assert!((d.area_ratio + 1.0).abs() < 1e-12);
    }
}
