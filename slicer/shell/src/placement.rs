//! Where the tiling goes in the parameter plane: a similarity (scale and rotation) chosen from a target tile
//! count or period, and, on a wrapping map, snapped so that a lattice vector spans the period exactly.
use dualtile_geom::{DAffine2, Point};
use serde::Serialize;

use crate::ShellError;

/// How big the tiling is laid over the surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Scale {
    /// About this many hollow tiles cut through the surface.
    Tiles(usize),
    /// The first lattice vector this long (mm) where the map does not stretch.
    PeriodMm(f64),
}

/// The chosen similarity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Placement {
    pub scale: f64,
    pub rotation_deg: f64,
    /// The lattice combination `m·a + n·b` laid along the wrap (zeros when the map does not wrap).
    pub wrap: [i64; 2],
    /// Times the pattern's period repeats around the wrap (`gcd(m, n)`).
    pub repeats_around: i64,
}

impl Placement {
    /// The whole similarity: the tiling's coordinates to the plane's.
    pub fn transform(&self) -> DAffine2 {
        self.rest_transform() * DAffine2::from_scale(Point::splat(self.scale))
    }

    /// The placement without its scale, for a pattern already fabricated at `scale` (whose connector widths must
    /// not be scaled again).
    pub fn rest_transform(&self) -> DAffine2 {
        DAffine2::from_angle(self.rotation_deg.to_radians())
    }
}

/// Candidate placements, best first, for a wrapping map of period `u_period`: each lattice vector `m·a + n·b`
/// turned onto the u axis, with the scale that makes it exactly `u_period` long, within a factor `spread` of
/// `target_scale`. Ranked by closeness of scale, then by how little the tiling turns.
pub fn wrapping_candidates(
    lattice: [Point; 2],
    u_period: f64,
    target_scale: f64,
    spread: f64,
) -> Result<Vec<Placement>, ShellError> {
    let [a, b] = lattice;
    let wanted = u_period / target_scale;
    let shortest = a.length().min(b.length());
    let reach = (wanted * spread / shortest).ceil() as i64 + 2;
    if reach > 2000 {
        return Err(ShellError::Placement(format!(
            "the tiling is too small for this surface: {:.0} periods around would be needed",
            wanted / shortest
        )));
    }
    let mut out = Vec::new();
    for m in -reach..=reach {
        for n in -reach..=reach {
            // One of ±w is enough: take the one pointing to +u after the smaller turn.
            if m < 0 || (m == 0 && n <= 0) {
                continue;
            }
            let w = a * m as f64 + b * n as f64;
            let len = w.length();
            if len < 1e-9 || len < wanted / spread || len > wanted * spread {
                continue;
            }
            let mut angle = -w.y.atan2(w.x);
            let mut sign = 1;
            // Prefer the smaller of the two turns taking ±w onto +u.
            if angle.abs() > std::f64::consts::FRAC_PI_2 {
                angle -= std::f64::consts::PI * angle.signum();
                sign = -1;
            }
            out.push(Placement {
                scale: u_period / len,
                rotation_deg: angle.to_degrees(),
                wrap: [m * sign, n * sign],
                repeats_around: gcd(m.abs(), n.abs()),
            });
        }
    }
    out.sort_by(|p, q| {
        let key = |p: &Placement| ((p.scale / target_scale).ln().abs(), p.rotation_deg.abs());
        let (kp, kq) = (key(p), key(q));
        kp.0.total_cmp(&kq.0).then(kp.1.total_cmp(&kq.1))
    });
    if out.is_empty() {
        return Err(ShellError::Placement("no lattice vector fits around the surface at this scale".into()));
    }
    Ok(out)
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 { a.max(1) } else { gcd(b, a % b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrapping_candidate_maps_its_lattice_vector_onto_the_period_exactly() {
        let lattice = [Point::new(-37.0, -72.0), Point::new(58.9, -13.1)];
        let period = std::f64::consts::TAU * 40.0;
        let candidates = wrapping_candidates(lattice, period, 0.3, 1.3).unwrap();
        assert!(candidates.len() > 3);
        for p in candidates.iter().take(10) {
            let w = lattice[0] * p.wrap[0] as f64 + lattice[1] * p.wrap[1] as f64;
            let mapped = p.transform().transform_vector2(w);
            assert!((mapped.x - period).abs() < 1e-9 && mapped.y.abs() < 1e-9, "{p:?} -> {mapped}");
            assert!(p.rotation_deg.abs() <= 90.0);
        }
        let first = candidates[0].scale / 0.3;
        assert!((first.ln()).abs() <= (candidates[5].scale / 0.3).ln().abs());
    }
}
