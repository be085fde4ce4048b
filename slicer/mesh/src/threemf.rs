//! 3MF: a zip package whose `3D/3dmodel.model` holds the mesh in the 3MF core
//! XML schema (millimetres, counter-clockwise triangles).
//!
//! The reader takes the vertex and triangle elements of every object and
//! ignores build transforms and components; that covers what slicers and
//! CAD tools export for single parts.
use std::fmt::Write as _;
use std::io::{Read as _, Write as _};

use crate::{Mesh, MeshError, Vec3};

const MODEL_PATH: &str = "3D/3dmodel.model";

const CONTENT_TYPES: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
</Types>
"#;

const RELS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
"#;

pub fn write(mesh: &Mesh) -> Vec<u8> {
    let mut model = String::with_capacity(64 * (mesh.vertices.len() + mesh.triangles.len()) + 512);
    model.push_str(concat!(
        r#"<?xml version="1.0" encoding="UTF-8"?>"#,
        "\n",
        r#"<model unit="millimeter" xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">"#,
        "\n <resources>\n  <object id=\"1\" type=\"model\">\n   <mesh>\n    <vertices>\n"
    ));
    for v in &mesh.vertices {
        let _ = writeln!(model, "     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>", v.x, v.y, v.z);
    }
    model.push_str("    </vertices>\n    <triangles>\n");
    for t in &mesh.triangles {
        let _ = writeln!(model, "     <triangle v1=\"{}\" v2=\"{}\" v3=\"{}\"/>", t[0], t[1], t[2]);
    }
    model.push_str("    </triangles>\n   </mesh>\n  </object>\n </resources>\n <build>\n  <item objectid=\"1\"/>\n </build>\n</model>\n");

    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    // Writing into memory cannot fail but for allocation, which aborts anyway.
    for (name, body) in [("[Content_Types].xml", CONTENT_TYPES), ("_rels/.rels", RELS), (MODEL_PATH, model.as_str())] {
        zip.start_file(name, options).expect("in-memory zip");
        zip.write_all(body.as_bytes()).expect("in-memory zip");
    }
    zip.finish().expect("in-memory zip").into_inner()
}

/// The model part is the largest: refuse packages that would inflate beyond this.
const MAX_MODEL_BYTES: u64 = 2 << 30;

pub fn read(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let bad = |m: String| MeshError::malformed("3MF", m);
    let mut archive =
        zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|e| bad(format!("not a zip package: {e}")))?;
    let name = (0..archive.len())
        .filter_map(|i| archive.name_for_index(i).map(str::to_owned))
        .find(|n| n.trim_start_matches('/').eq_ignore_ascii_case(MODEL_PATH))
        .or_else(|| {
            (0..archive.len())
                .filter_map(|i| archive.name_for_index(i).map(str::to_owned))
                .find(|n| n.to_ascii_lowercase().ends_with(".model"))
        })
        .ok_or_else(|| bad(format!("no {MODEL_PATH} in the package")))?;
    let file = archive.by_name(&name).map_err(|e| bad(format!("{name}: {e}")))?;
    let mut xml = Vec::new();
    file.take(MAX_MODEL_BYTES).read_to_end(&mut xml).map_err(|e| bad(format!("{name}: {e}")))?;
    parse_model(&String::from_utf8_lossy(&xml))
}

fn parse_model(xml: &str) -> Result<Mesh, MeshError> {
    let bad = |m: String| MeshError::malformed("3MF", m);
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    // Objects number their vertices from zero each; offset them into one list.
    let mut object_base = 0usize;
    let mut rest = xml;
    while let Some(open) = rest.find('<') {
        let after = &rest[open + 1..];
        let close = after.find('>').ok_or_else(|| bad("an element is not closed by `>`".into()))?;
        let element = &after[..close];
        rest = &after[close + 1..];
        let tag = element.split(|c: char| c.is_whitespace() || c == '/').next().unwrap_or("");
        let tag = tag.rsplit(':').next().unwrap_or(tag);
        match tag {
            "object" => object_base = vertices.len(),
            "vertex" => {
                let mut c = [0.0; 3];
                for (slot, key) in c.iter_mut().zip(["x", "y", "z"]) {
                    let value = attribute(element, key).ok_or_else(|| bad(format!("vertex without `{key}`")))?;
                    *slot = value.parse().map_err(|_| bad(format!("vertex {key}=\"{value}\" is not a number")))?;
                }
                vertices.push(Vec3::from_array(c));
            }
            "triangle" => {
                let mut t = [0u32; 3];
                for (slot, key) in t.iter_mut().zip(["v1", "v2", "v3"]) {
                    let value = attribute(element, key).ok_or_else(|| bad(format!("triangle without `{key}`")))?;
                    let index: usize =
                        value.parse().map_err(|_| bad(format!("triangle {key}=\"{value}\" is not an index")))?;
                    *slot = u32::try_from(index + object_base).map_err(|_| bad("too many vertices".into()))?;
                }
                triangles.push(t);
            }
            _ => {}
        }
    }
    let mut mesh = Mesh::new(vertices, triangles)?;
    mesh.weld(0.0);
    Ok(mesh)
}

/// The value of `key="…"` (or single quotes) in an element's text.
fn attribute<'a>(element: &'a str, key: &str) -> Option<&'a str> {
    let mut search = element;
    while let Some(at) = search.find(key) {
        let before_ok = at == 0 || search[..at].ends_with(char::is_whitespace);
        let after = search[at + key.len()..].trim_start();
        if before_ok {
            if let Some(value) = after.strip_prefix('=') {
                let value = value.trim_start();
                let quote = value.chars().next()?;
                if quote == '"' || quote == '\'' {
                    let body = &value[1..];
                    return body.find(quote).map(|end| &body[..end]);
                }
            }
        }
        search = &search[at + key.len()..];
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z], vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
            .unwrap()
    }

    #[test]
    fn round_trip_keeps_the_mesh() {
        let mesh = tetra();
        let back = read(&write(&mesh)).unwrap();
        assert_eq!((back.vertices.len(), back.triangles.len()), (4, 4));
        let key = |m: &Mesh| {
            let mut c: Vec<[[u64; 3]; 3]> = m.corners().map(|t| t.map(|v| v.to_array().map(f64::to_bits))).collect();
            c.sort_unstable();
            c
        };
        assert_eq!(key(&back), key(&mesh));
        assert!((back.volume() - 1.0 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn attributes_in_either_quote_and_prefixed_tags() {
        let xml = "<m:vertex x='1' y=\"2\" z = '3'/><m:vertex x='0' y='0' z='0'/><m:vertex x='1' y='0' z='0'/>\
                   <m:triangle v1='0' v2='1' v3='2'/>";
        let mesh = parse_model(xml).unwrap();
        assert_eq!(mesh.vertices[0], Vec3::new(1.0, 2.0, 3.0));
    }

    #[test]
    fn not_a_zip_is_an_error() {
        assert!(read(b"hello").is_err());
    }
}
