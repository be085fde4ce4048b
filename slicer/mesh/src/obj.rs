//! Wavefront OBJ through tobj; polygons are triangulated, materials ignored.
use crate::{Mesh, MeshError, Vec3};

pub fn read(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let options = tobj::LoadOptions { triangulate: true, single_index: false, ..tobj::LoadOptions::default() };
    let mut reader = std::io::Cursor::new(bytes);
    // Materials do not shape a print; never touch the file system for them.
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| MeshError::malformed("OBJ", e.to_string()))?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for model in models {
        let m = model.mesh;
        let base = vertices.len();
        vertices.extend(m.positions.chunks_exact(3).map(|p| Vec3::new(p[0].into(), p[1].into(), p[2].into())));
        let count = vertices.len() - base;
        for (index, t) in m.indices.chunks_exact(3).enumerate() {
            if let Some(&vertex) = t.iter().find(|&&v| v as usize >= count) {
                return Err(MeshError::BadIndex { index, vertex: vertex as usize, count });
            }
            let offset = |v: u32| (v as usize + base) as u32;
            triangles.push([offset(t[0]), offset(t[1]), offset(t[2])]);
        }
    }
    let mut mesh = Mesh::new(vertices, triangles)?;
    mesh.weld(0.0);
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quad_faces_are_triangulated() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        let mesh = read(text.as_bytes()).unwrap();
        assert_eq!(mesh.triangles.len(), 2);
        assert!((mesh.surface_area() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn out_of_range_face_is_an_error() {
        assert!(read(b"v 0 0 0\nv 1 0 0\nf 1 2 9\n").is_err());
    }
}
