//! Putting a mesh on the bed: centred (or where asked), lowest point at z = 0,
//! and refused with both sizes named when it does not fit.
use dualtile_geom::Point;
use dualtile_mesh::{Mesh, Vec3};
use dualtile_profiles::Bed;

use crate::SliceError;

/// The mesh moved so that its XY bounding-box centre is at `center` (the bed
/// centre when `None`) and its lowest point at z = 0.
pub fn place_on_bed(mesh: &Mesh, bed: &Bed, center: Option<Point>) -> Result<Mesh, SliceError> {
    let bounds = mesh.bounds().ok_or(SliceError::EmptyMesh)?;
    let size = bounds.size();
    let target = center.unwrap_or(Point::new(bed.size_x_mm / 2.0, bed.size_y_mm / 2.0));
    let c = bounds.center();
    let placed = mesh.translated(Vec3::new(target.x - c.x, target.y - c.y, -bounds.min.z));
    let fail = |detail: String| SliceError::DoesNotFit {
        x: size.x,
        y: size.y,
        z: size.z,
        bed_x: bed.size_x_mm,
        bed_y: bed.size_y_mm,
        bed_z: bed.max_height_mm,
        detail,
    };
    if size.x > bed.size_x_mm || size.y > bed.size_y_mm || size.z > bed.max_height_mm {
        return Err(fail(String::new()));
    }
    let (lo, hi) = (target - Point::new(size.x, size.y) / 2.0, target + Point::new(size.x, size.y) / 2.0);
    if lo.x < 0.0 || lo.y < 0.0 || hi.x > bed.size_x_mm || hi.y > bed.size_y_mm {
        return Err(fail(format!(
            "; centred at ({:.1}, {:.1}) it would span x {:.1}…{:.1}, y {:.1}…{:.1}",
            target.x, target.y, lo.x, hi.x, lo.y, hi.y
        )));
    }
    Ok(placed)
}
