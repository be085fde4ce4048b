//! Putting the part on the platform: orientation, elevation, centring.
use dualtile_geom::Point;
use dualtile_mesh::{Mesh, Vec3};
use glam::{DMat3, DQuat};

/// How the part is turned before printing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Orient {
    /// As the user modelled it (default).
    #[default]
    Keep,
    /// The candidate orientation with the least area needing support.
    Auto,
}

/// The part after placement.
#[derive(Debug, Clone)]
pub struct Placed {
    pub mesh: Mesh,
    /// The rotation applied before translating (identity for [`Orient::Keep`]).
    pub rotation: DMat3,
    pub bottom_z: f64,
    pub top_z: f64,
    /// Footprint size (x, y) in mm.
    pub footprint: Point,
}

/// Downward-facing area that needs support, as projected on the platform:
/// faces tilted more than the critical angle from horizontal hold themselves.
pub fn supported_area(mesh: &Mesh, critical_angle_deg: f64) -> f64 {
    let limit = critical_angle_deg.to_radians().cos();
    mesh.corners()
        .map(|[a, b, c]| {
            let n = (b - a).cross(c - a);
            let area2 = n.length();
            if area2 <= 0.0 || n.z / area2 > -limit { 0.0 } else { -n.z / 2.0 }
        })
        .sum()
}

/// Candidate rotations for [`Orient::Auto`]: each turns one of 26 directions
/// (the faces, edges and corners of a cube) to point down.
fn candidates() -> Vec<DMat3> {
    let mut out = vec![DMat3::IDENTITY];
    for x in -1i32..=1 {
        for y in -1i32..=1 {
            for z in -1i32..=1 {
                if (x, y, z) == (0, 0, 0) || (x, y, z) == (0, 0, -1) {
                    continue;
                }
                let dir = Vec3::new(f64::from(x), f64::from(y), f64::from(z)).normalize();
                out.push(DMat3::from_quat(DQuat::from_rotation_arc(dir, Vec3::NEG_Z)));
            }
        }
    }
    out
}

fn rotated(mesh: &Mesh, rotation: DMat3) -> Mesh {
    Mesh { vertices: mesh.vertices.iter().map(|&v| rotation * v).collect(), triangles: mesh.triangles.clone() }
}

/// Chooses the rotation: the given one, or the fitting candidate with the
/// least supported area (ties: the lower part). `fits` says whether a
/// rotated part's (footprint, height) fits the printer.
pub fn choose_rotation(
    mesh: &Mesh,
    orient: Orient,
    critical_angle_deg: f64,
    fits: impl Fn(Point, f64) -> bool,
) -> DMat3 {
    match orient {
        Orient::Keep => DMat3::IDENTITY,
        Orient::Auto => {
            let mut best: Option<(f64, f64, DMat3)> = None;
            for rotation in candidates() {
                let turned = rotated(mesh, rotation);
                let Some(b) = turned.bounds() else { continue };
                let size = b.size();
                if !fits(Point::new(size.x, size.y), size.z) {
                    continue;
                }
                let score = supported_area(&turned, critical_angle_deg);
                let better = best.is_none_or(|(s, hgt, _)| score < s - 1e-9 || (score <= s + 1e-9 && size.z < hgt));
                if better {
                    best = Some((score, size.z, rotation));
                }
            }
            best.map_or(DMat3::IDENTITY, |(_, _, r)| r)
        }
    }
}

/// Turns the part, centres its footprint on the platform centre and lifts its
/// lowest point to `bottom_z`.
pub fn place(mesh: &Mesh, rotation: DMat3, bottom_z: f64) -> Option<Placed> {
    let turned = rotated(mesh, rotation);
    let b = turned.bounds()?;
    let c = b.center();
    let offset = Vec3::new(-c.x, -c.y, bottom_z - b.min.z);
    let mesh = turned.translated(offset);
    let size = b.size();
    Some(Placed { mesh, rotation, bottom_z, top_z: bottom_z + size.z, footprint: Point::new(size.x, size.y) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_mesh::shapes;

    #[test]
    fn placing_centres_and_lifts() {
        let cube = shapes::cuboid(Vec3::new(10.0, 20.0, 30.0), Vec3::new(14.0, 22.0, 31.0));
        let placed = place(&cube, DMat3::IDENTITY, 6.0).unwrap();
        let b = placed.mesh.bounds().unwrap();
        assert!((b.min - Vec3::new(-2.0, -1.0, 6.0)).length() < 1e-12);
        assert!((placed.top_z - 7.0).abs() < 1e-12);
    }

    #[test]
    fn a_flat_bottom_is_all_supported_area_and_a_wall_none() {
        let cube = shapes::cuboid(Vec3::ZERO, Vec3::new(4.0, 5.0, 6.0));
        assert!((supported_area(&cube, 45.0) - 20.0).abs() < 1e-9);
    }

    #[test]
    fn auto_orientation_lays_a_t_on_its_flat_back() {
        // Standing on its stem, the stem's foot and the bar's underside need support.
        let t = shapes::t_shape(4.0, 20.0, 10.0, 3.0, 2.0);
        let keep = supported_area(&t, 45.0);
        let r = choose_rotation(&t, Orient::Auto, 45.0, |_, _| true);
        let best = supported_area(&rotated(&t, r), 45.0);
        assert!(best < keep, "auto {best} vs kept {keep}");
        // Lying on the bar's end leaves only the end (3 × 2) and one stem side (10 × 2) facing down.
        assert!(best <= 26.0 + 1e-6, "{best}");
        assert_eq!(choose_rotation(&t, Orient::Keep, 45.0, |_, _| true), DMat3::IDENTITY);
    }

    #[test]
    fn auto_orientation_only_picks_what_fits() {
        let slab = shapes::cuboid(Vec3::ZERO, Vec3::new(50.0, 50.0, 2.0));
        // Lying flat (least support) is refused: it must stand up.
        let r = choose_rotation(&slab, Orient::Auto, 45.0, |footprint, _| footprint.min_element() < 10.0);
        let b = rotated(&slab, r).bounds().unwrap();
        assert!(b.size().x.min(b.size().y) < 10.0);
    }
}
