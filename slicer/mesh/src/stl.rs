//! STL, binary and ASCII.
//!
//! A file is binary when its length matches the triangle count in its header
//! (84 + 50 n bytes); many binary files start with `solid` too, so the word
//! alone decides nothing. Anything else that starts with `solid` is read as
//! ASCII.
use crate::{Mesh, MeshError, Vec3};

const HEADER: usize = 80;
const RECORD: usize = 50;

pub fn read(bytes: &[u8]) -> Result<Mesh, MeshError> {
    if let Some(count) = binary_count(bytes) {
        if HEADER + 4 + count * RECORD == bytes.len() {
            return read_binary(bytes, count);
        }
    }
    let head = bytes.iter().position(|b| !b.is_ascii_whitespace()).map_or(&[][..], |i| &bytes[i..]);
    if head.len() >= 5 && head[..5].eq_ignore_ascii_case(b"solid") {
        return read_ascii(bytes);
    }
    match binary_count(bytes) {
        Some(count) => Err(MeshError::malformed(
            "STL",
            format!(
                "binary header announces {count} triangles ({} bytes) but the file has {} bytes",
                HEADER + 4 + count * RECORD,
                bytes.len()
            ),
        )),
        None => Err(MeshError::malformed("STL", "shorter than a binary STL header and not ASCII STL")),
    }
}

fn binary_count(bytes: &[u8]) -> Option<usize> {
    let raw: [u8; 4] = bytes.get(HEADER..HEADER + 4)?.try_into().ok()?;
    Some(u32::from_le_bytes(raw) as usize)
}

fn read_binary(bytes: &[u8], count: usize) -> Result<Mesh, MeshError> {
    let mut soup = Vec::with_capacity(count);
    for record in bytes[HEADER + 4..].chunks_exact(RECORD) {
        let f = |i: usize| f32::from_le_bytes([record[i], record[i + 1], record[i + 2], record[i + 3]]) as f64;
        let v = |k: usize| Vec3::new(f(12 + 12 * k), f(16 + 12 * k), f(20 + 12 * k));
        soup.push([v(0), v(1), v(2)]);
    }
    Mesh::from_soup(&soup)
}

fn read_ascii(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let text = String::from_utf8_lossy(bytes);
    let mut soup = Vec::new();
    let mut corners: Vec<Vec3> = Vec::with_capacity(3);
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next().map(str::to_ascii_lowercase).as_deref() {
            Some("vertex") => {
                let mut c = [0.0; 3];
                for slot in &mut c {
                    let word = words.next().ok_or_else(|| {
                        MeshError::malformed("STL", format!("line {}: vertex needs three coordinates", number + 1))
                    })?;
                    *slot = word.parse().map_err(|_| {
                        MeshError::malformed("STL", format!("line {}: `{word}` is not a number", number + 1))
                    })?;
                }
                if corners.len() == 3 {
                    return Err(MeshError::malformed(
                        "STL",
                        format!("line {}: a facet has more than three vertices", number + 1),
                    ));
                }
                corners.push(Vec3::from_array(c));
            }
            Some("endloop") => {
                let [a, b, c] = corners[..] else {
                    return Err(MeshError::malformed(
                        "STL",
                        format!("line {}: a facet has {} vertices, not three", number + 1, corners.len()),
                    ));
                };
                soup.push([a, b, c]);
                corners.clear();
            }
            _ => {}
        }
    }
    if !corners.is_empty() {
        return Err(MeshError::malformed("STL", "the last facet is not closed by `endloop`"));
    }
    Mesh::from_soup(&soup)
}

pub fn write_binary(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + 4 + mesh.triangles.len() * RECORD);
    let mut header = [b' '; HEADER];
    let label = b"binary STL written by dualtile";
    header[..label.len()].copy_from_slice(label);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for [a, b, c] in mesh.corners() {
        let n = (b - a).cross(c - a).normalize_or_zero();
        for v in [n, a, b, c] {
            for x in v.to_array() {
                out.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA_ASCII: &str = "solid t
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 1 0
  vertex 1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 0 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 1
  vertex 0 1 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 1 0 0
  vertex 0 1 0
  vertex 0 0 1
 endloop
endfacet
endsolid t
";

    #[test]
    fn ascii_tetrahedron_welds_to_four_vertices() {
        let mesh = read(TETRA_ASCII.as_bytes()).unwrap();
        assert_eq!(mesh.vertices.len(), 4);
        assert_eq!(mesh.triangles.len(), 4);
        assert!((mesh.volume() - 1.0 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn binary_round_trip_keeps_volume() {
        let mesh = read(TETRA_ASCII.as_bytes()).unwrap();
        let bytes = write_binary(&mesh);
        assert_eq!(bytes.len(), 84 + 4 * 50);
        let back = read(&bytes).unwrap();
        assert_eq!(back.triangles.len(), 4);
        assert!((back.volume() - mesh.volume()).abs() < 1e-7);
    }

    #[test]
    fn binary_file_whose_header_says_solid_is_read_as_binary() {
        let mesh = read(TETRA_ASCII.as_bytes()).unwrap();
        let mut bytes = write_binary(&mesh);
        bytes[..5].copy_from_slice(b"solid");
        assert_eq!(read(&bytes).unwrap().triangles.len(), 4);
    }

    #[test]
    fn truncated_binary_names_the_sizes() {
        let mesh = read(TETRA_ASCII.as_bytes()).unwrap();
        let bytes = write_binary(&mesh);
        let error = read(&bytes[..bytes.len() - 7]).unwrap_err().to_string();
        assert!(error.contains("announces 4 triangles"), "{error}");
    }

    #[test]
    fn bad_ascii_number_names_the_line() {
        let text = TETRA_ASCII.replace("vertex 0 1 0", "vertex 0 x 0");
        let error = read(text.as_bytes()).unwrap_err().to_string();
        assert!(error.contains("line 5") && error.contains("`x`"), "{error}");
    }
}
