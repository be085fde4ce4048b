//! A flat region extruded into a closed triangle mesh: both caps from one
//! constrained Delaunay triangulation (spade), walls from the rings.
//!
//! The caps use exactly the rings' vertices, so cap and wall edges coincide and
//! the mesh is closed without welding. Which triangles are material is decided
//! by the rings' orientation, not by point-in-polygon tests: every ring runs
//! with the material on its left (outer rings counter-clockwise, holes
//! clockwise), so the triangle left of each ring edge is material, and so is
//! everything reachable from it without crossing a ring.
use dualtile_geom::{PolygonWithHoles, Region};
use dualtile_mesh::{Mesh, Vec3};
use spade::handles::{FixedFaceHandle, FixedVertexHandle, InnerTag};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

/// Why a region could not be extruded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ExtrudeError {
    #[error("the region is empty")]
    Empty,
    #[error("triangulation failed: {0}")]
    Triangulation(String),
}

/// The region from z = 0 to z = `height`, every part a separate closed body.
pub fn extrude(region: &Region, height: f64) -> Result<Mesh, ExtrudeError> {
    if region.is_empty() {
        return Err(ExtrudeError::Empty);
    }
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for part in &region.parts {
        extrude_part(part, height, &mut vertices, &mut triangles)?;
    }
    Mesh::new(vertices, triangles).map_err(|e| ExtrudeError::Triangulation(e.to_string()))
}

fn extrude_part(
    part: &PolygonWithHoles,
    height: f64,
    vertices: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
) -> Result<(), ExtrudeError> {
    let mut points = Vec::new();
    let mut edges = Vec::new();
    for ring in part.rings() {
        let start = points.len();
        let n = ring.len();
        points.extend(ring.points().iter().map(|p| Point2::new(p.x, p.y)));
        edges.extend((0..n).map(|i| [start + i, start + (i + 1) % n]));
    }
    let n = points.len();
    let mut conflicts = 0usize;
    let cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::try_bulk_load_cdt(points.clone(), edges.clone(), |_| {
        conflicts += 1;
    })
    .map_err(|e| ExtrudeError::Triangulation(format!("{e:?}")))?;
    if conflicts > 0 {
        return Err(ExtrudeError::Triangulation(format!("{conflicts} ring edges cross another")));
    }
    if cdt.num_vertices() != n {
        return Err(ExtrudeError::Triangulation(format!("{} ring vertices coincide", n - cdt.num_vertices())));
    }
    let material = material_faces(&cdt, &edges)?;

    let base = vertices.len() as u32;
    let index = |v: usize| base + v as u32;
    let top = |v: usize| base + (n + v) as u32;
    vertices.extend(points.iter().map(|p| Vec3::new(p.x, p.y, 0.0)));
    vertices.extend(points.iter().map(|p| Vec3::new(p.x, p.y, height)));
    for face in material {
        let [a, b, c] = cdt.face(face).vertices().map(|v| v.fix().index());
        triangles.push([top(a), top(b), top(c)]);
        triangles.push([index(a), index(c), index(b)]);
    }
    // Material on the left of a→b: the outward normal points right, which
    // (a0, b0, b1) and (a0, b1, a1) give for counter-clockwise-from-outside walls.
    for &[a, b] in &edges {
        triangles.push([index(a), index(b), top(b)]);
        triangles.push([index(a), top(b), top(a)]);
    }
    Ok(())
}

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

fn material_faces(cdt: &Cdt, edges: &[[usize; 2]]) -> Result<Vec<FixedFaceHandle<InnerTag>>, ExtrudeError> {
    let mut seen = vec![false; cdt.num_all_faces()];
    let mut stack = Vec::new();
    for &[a, b] in edges {
        let edge = cdt
            .get_edge_from_neighbors(FixedVertexHandle::from_index(a), FixedVertexHandle::from_index(b))
            .ok_or_else(|| ExtrudeError::Triangulation(format!("ring edge {a}→{b} was split")))?;
        let face = edge.face().as_inner().ok_or_else(|| {
            ExtrudeError::Triangulation("a ring has the outside on its left: wrong orientation".into())
        })?;
        stack.push(face.fix());
    }
    let mut out = Vec::new();
    while let Some(face) = stack.pop() {
        if std::mem::replace(&mut seen[face.index()], true) {
            continue;
        }
        out.push(face);
        for edge in cdt.face(face).adjacent_edges() {
            if edge.is_constraint_edge() {
                continue;
            }
            match edge.rev().face().as_inner() {
                Some(next) if !seen[next.fix().index()] => stack.push(next.fix()),
                Some(_) => {}
                None => {
                    return Err(ExtrudeError::Triangulation("the material leaks to the outside of the rings".into()));
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use dualtile_geom::{Point, Polygon};

    use super::*;

    fn square(x0: f64, y0: f64, s: f64) -> Region {
        Region::from_polygon(&Polygon::from_points_unchecked(vec![
            Point::new(x0, y0),
            Point::new(x0 + s, y0),
            Point::new(x0 + s, y0 + s),
            Point::new(x0, y0 + s),
        ]))
    }

    #[test]
    fn a_square_with_a_hole_becomes_a_closed_ring_of_the_right_volume() {
        let ring = square(0.0, 0.0, 10.0).difference(&square(3.0, 3.0, 4.0));
        let mesh = extrude(&ring, 2.0).unwrap();
        assert!(mesh.topology().is_closed_manifold(), "{:?}", mesh.topology());
        assert!((mesh.volume() - 84.0 * 2.0).abs() < 1e-9, "{}", mesh.volume());
        // 8 ring vertices, top and bottom.
        assert_eq!(mesh.vertices.len(), 16);
    }

    #[test]
    fn empty_regions_are_an_error() {
        assert_eq!(extrude(&Region::empty(), 1.0).unwrap_err(), ExtrudeError::Empty);
    }
}
