//! 3MF: a zip package whose `3D/3dmodel.model` holds the mesh in the 3MF core
//! XML schema (counter-clockwise triangles, in the model's `unit`).
//!
//! The reader builds what the `<build>` section asks for: every `<item>`'s
//! object, with the item's `transform`, and objects made of `<component>`s
//! resolved recursively with each component's `transform` (3MF core spec,
//! chapter 3: a 3×4 matrix written as 12 numbers `m00 m01 m02 m10 … m32`,
//! applied to row vectors, `[x y z 1] · M`). All items land in one mesh, in
//! millimetres. A mirroring transform (negative determinant) has its
//! triangles reversed so normals still point out. Objects in other package
//! parts (the production extension's `p:path`) are refused by name.
use std::fmt::Write as _;
use std::io::{Read as _, Write as _};

use std::collections::HashMap;

use glam::DAffine3;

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

    package(&model)
}

/// A 3MF package around a model part's XML text.
fn package(model: &str) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    // Deflate's fastest level: a shell's model XML is tens of MB, and level 6 spent seconds on it for a file
    // only about a fifth smaller.
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(1));
    // Writing into memory cannot fail but for allocation, which aborts anyway.
    for (name, body) in [("[Content_Types].xml", CONTENT_TYPES), ("_rels/.rels", RELS), (MODEL_PATH, model)] {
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

/// Millimetres per model unit (3MF core spec, `ST_Unit`).
fn unit_scale(unit: &str) -> Option<f64> {
    Some(match unit {
        "micron" => 1.0e-3,
        "millimeter" => 1.0,
        "centimeter" => 10.0,
        "inch" => 25.4,
        "foot" => 304.8,
        "meter" => 1000.0,
        _ => return None,
    })
}

/// Components deeper than this are taken for a cycle (the spec forbids them).
const MAX_COMPONENT_DEPTH: usize = 64;

/// Most triangles the build may expand to (components repeat objects).
const MAX_TRIANGLES: usize = 50_000_000;

/// One `<object>`: its own mesh (indices local to it) and/or its components.
#[derive(Default)]
struct Object {
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    components: Vec<(u64, DAffine3)>,
}

fn parse_model(xml: &str) -> Result<Mesh, MeshError> {
    let bad = |m: String| MeshError::malformed("3MF", m);
    let doc = roxmltree::Document::parse(xml).map_err(|e| bad(format!("XML: {e}")))?;
    let model = doc.root_element();
    if model.tag_name().name() != "model" {
        return Err(bad(format!("the root element is <{}>, not <model>", model.tag_name().name())));
    }
    let unit = model.attribute("unit").unwrap_or("millimeter");
    let scale = unit_scale(unit).ok_or_else(|| bad(format!("unknown unit `{unit}`")))?;

    let mut objects: HashMap<u64, Object> = HashMap::new();
    if let Some(resources) = child(model, "resources") {
        for node in children(resources, "object") {
            let id = number_attribute::<u64>(node, "id", "object")?;
            let mut object = Object::default();
            if let Some(mesh) = child(node, "mesh") {
                if let Some(vertices) = child(mesh, "vertices") {
                    for v in children(vertices, "vertex") {
                        let c = ["x", "y", "z"].map(|k| number_attribute::<f64>(v, k, "vertex"));
                        let [x, y, z] = c;
                        object.vertices.push(Vec3::new(x?, y?, z?));
                    }
                }
                if let Some(triangles) = child(mesh, "triangles") {
                    for t in children(triangles, "triangle") {
                        let mut tri = [0u32; 3];
                        for (slot, key) in tri.iter_mut().zip(["v1", "v2", "v3"]) {
                            *slot = number_attribute::<u32>(t, key, "triangle")?;
                        }
                        if let Some(&v) = tri.iter().find(|&&v| v as usize >= object.vertices.len()) {
                            return Err(bad(format!(
                                "object {id}: a triangle refers to vertex {v}, but the object has {}",
                                object.vertices.len()
                            )));
                        }
                        object.triangles.push(tri);
                    }
                }
            }
            if let Some(components) = child(node, "components") {
                for c in children(components, "component") {
                    refuse_external(c)?;
                    let target = number_attribute::<u64>(c, "objectid", "component")?;
                    object.components.push((target, transform_attribute(c)?));
                }
            }
            if objects.insert(id, object).is_some() {
                return Err(bad(format!("two objects have id {id}")));
            }
        }
    }
    let build = child(model, "build").ok_or_else(|| bad("no <build> element: nothing to print".into()))?;
    let mut items = Vec::new();
    for item in children(build, "item") {
        refuse_external(item)?;
        let id = number_attribute::<u64>(item, "objectid", "item")?;
        items.push((id, DAffine3::from_scale(Vec3::splat(scale)) * transform_attribute(item)?));
    }
    // Items and components may instance an object many times over: count first, then build.
    let mut memo = HashMap::new();
    let mut total = 0usize;
    for &(id, _) in &items {
        total = total.saturating_add(expanded_triangles(&objects, id, 0, &mut memo)?);
    }
    if total > MAX_TRIANGLES {
        return Err(bad(format!("the build expands to more than {MAX_TRIANGLES} triangles")));
    }
    let mut out = Object { vertices: Vec::new(), triangles: Vec::with_capacity(total), components: Vec::new() };
    for (id, transform) in items {
        flatten(&objects, id, transform, &mut out);
    }
    let mut mesh = Mesh::new(out.vertices, out.triangles)?;
    mesh.weld(0.0);
    Ok(mesh)
}

fn child<'a, 'input>(node: roxmltree::Node<'a, 'input>, name: &str) -> Option<roxmltree::Node<'a, 'input>> {
    node.children().find(|c| c.is_element() && c.tag_name().name() == name)
}

fn children<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    name: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'input>> {
    node.children().filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// How many triangles object `id` expands to with its components, checking
/// that every referred object exists and that components do not cycle.
fn expanded_triangles(
    objects: &HashMap<u64, Object>,
    id: u64,
    depth: usize,
    memo: &mut HashMap<u64, usize>,
) -> Result<usize, MeshError> {
    let bad = |m: String| MeshError::malformed("3MF", m);
    if let Some(&n) = memo.get(&id) {
        return Ok(n);
    }
    if depth > MAX_COMPONENT_DEPTH {
        return Err(bad(format!(
            "components nest deeper than {MAX_COMPONENT_DEPTH} levels (a cycle through object {id}?)"
        )));
    }
    let object = objects.get(&id).ok_or_else(|| bad(format!("object {id} is referred to but not defined")))?;
    let mut n = object.triangles.len();
    for &(child, _) in &object.components {
        n = n.saturating_add(expanded_triangles(objects, child, depth + 1, memo)?);
    }
    memo.insert(id, n);
    Ok(n)
}

/// Appends object `id` under `transform`, its components recursively
/// (checked by [`expanded_triangles`] first).
fn flatten(objects: &HashMap<u64, Object>, id: u64, transform: DAffine3, out: &mut Object) {
    let Some(object) = objects.get(&id) else { return };
    let base = out.vertices.len() as u32;
    out.vertices.extend(object.vertices.iter().map(|&v| transform.transform_point3(v)));
    let mirrored = transform.matrix3.determinant() < 0.0;
    out.triangles.extend(object.triangles.iter().map(|t| {
        let t = t.map(|v| v + base);
        if mirrored { [t[0], t[2], t[1]] } else { t }
    }));
    for &(child, local) in &object.components {
        flatten(objects, child, transform * local, out);
    }
}

/// The element's `transform` (identity when absent). 3MF writes the matrix
/// row by row with points as row vectors, so its 12 numbers are, in order,
/// the images of the x, y and z axes and the translation: exactly glam's
/// column-major layout.
fn transform_attribute(node: roxmltree::Node<'_, '_>) -> Result<DAffine3, MeshError> {
    let Some(text) = node.attribute("transform") else { return Ok(DAffine3::IDENTITY) };
    let bad = |m: String| MeshError::malformed("3MF", m);
    let numbers: Vec<f64> = text
        .split_whitespace()
        .map(|w| w.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| bad(format!("transform=\"{text}\" holds something that is not a number")))?;
    let m: [f64; 12] = numbers
        .try_into()
        .map_err(|n: Vec<f64>| bad(format!("transform=\"{text}\" has {} numbers, not 12", n.len())))?;
    Ok(DAffine3::from_cols_array(&m))
}

fn number_attribute<T: std::str::FromStr>(
    node: roxmltree::Node<'_, '_>,
    key: &str,
    what: &str,
) -> Result<T, MeshError> {
    let bad = |m: String| MeshError::malformed("3MF", m);
    let value = node.attribute(key).ok_or_else(|| bad(format!("{what} without `{key}`")))?;
    value.trim().parse().map_err(|_| bad(format!("{what} {key}=\"{value}\" is not a valid number")))
}

/// Items and components that point into another model part need the
/// production extension, which this reader does not follow.
fn refuse_external(node: roxmltree::Node<'_, '_>) -> Result<(), MeshError> {
    match node.attributes().find(|a| a.name() == "path") {
        Some(path) => Err(MeshError::malformed(
            "3MF",
            format!(
                "<{}> refers to another model part ({}); only single-part packages are read",
                node.tag_name().name(),
                path.value()
            ),
        )),
        None => Ok(()),
    }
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

    const CORE: &str = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02";

    /// A unit cube with one corner at the origin, as an `<object>`.
    fn cube_object(id: u32) -> String {
        let cube = crate::shapes::cuboid(Vec3::ZERO, Vec3::ONE);
        let mut xml = format!("<object id=\"{id}\" type=\"model\"><mesh><vertices>");
        for v in &cube.vertices {
            let _ = write!(xml, "<vertex x=\"{}\" y=\"{}\" z=\"{}\"/>", v.x, v.y, v.z);
        }
        xml.push_str("</vertices><triangles>");
        for t in &cube.triangles {
            let _ = write!(xml, "<triangle v1=\"{}\" v2=\"{}\" v3=\"{}\"/>", t[0], t[1], t[2]);
        }
        xml.push_str("</triangles></mesh></object>");
        xml
    }

    fn model(unit: &str, resources: &str, build: &str) -> Vec<u8> {
        package(&format!(
            "<?xml version=\"1.0\"?><model unit=\"{unit}\" xmlns=\"{CORE}\"><resources>{resources}</resources><build>{build}</build></model>"
        ))
    }

    fn bounds(mesh: &Mesh) -> (Vec3, Vec3) {
        let b = mesh.bounds().unwrap();
        (b.min, b.max)
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-9
    }

    #[test]
    fn an_item_transform_moves_the_object() {
        let bytes =
            model("millimeter", &cube_object(1), r#"<item objectid="1" transform="1 0 0 0 1 0 0 0 1 10 20 30"/>"#);
        let mesh = read(&bytes).unwrap();
        let (lo, hi) = bounds(&mesh);
        assert!(close(lo, Vec3::new(10.0, 20.0, 30.0)) && close(hi, Vec3::new(11.0, 21.0, 31.0)), "{lo} {hi}");
    }

    #[test]
    fn component_transforms_apply_before_the_item_transform() {
        // The component turns the cube 90° about z (x goes to y) and scales it
        // by 2 in every axis; the item then moves the result by (10, 0, 0).
        // Applied the other way round the cube would land near (0, 10, 0).
        let resources = format!(
            r#"{}<object id="2" type="model"><components><component objectid="1" transform="0 2 0 -2 0 0 0 0 2 0 0 0"/></components></object>"#,
            cube_object(1)
        );
        let bytes = model("millimeter", &resources, r#"<item objectid="2" transform="1 0 0 0 1 0 0 0 1 10 0 0"/>"#);
        let mesh = read(&bytes).unwrap();
        let (lo, hi) = bounds(&mesh);
        assert!(close(lo, Vec3::new(8.0, 0.0, 0.0)) && close(hi, Vec3::new(10.0, 2.0, 2.0)), "{lo} {hi}");
        assert!((mesh.volume() - 8.0).abs() < 1e-9, "{}", mesh.volume());
    }

    #[test]
    fn nested_components_compose_and_every_item_is_built() {
        // Object 3 holds object 2 lifted by 5 mm; object 2 holds the cube
        // twice, once as is and once moved 3 mm along x and stretched ×3 in z.
        let resources = format!(
            r#"{}<object id="2"><components><component objectid="1"/><component objectid="1" transform="1 0 0 0 1 0 0 0 3 3 0 0"/></components></object><object id="3"><components><component objectid="2" transform="1 0 0 0 1 0 0 0 1 0 0 5"/></components></object>"#,
            cube_object(1)
        );
        let build = r#"<item objectid="3"/><item objectid="1" transform="1 0 0 0 1 0 0 0 1 -20 0 0"/>"#;
        let mesh = read(&model("millimeter", &resources, build)).unwrap();
        assert_eq!(mesh.triangles.len(), 3 * 12);
        assert!((mesh.volume() - (1.0 + 3.0 + 1.0)).abs() < 1e-9, "{}", mesh.volume());
        let (lo, hi) = bounds(&mesh);
        assert!(close(lo, Vec3::new(-20.0, 0.0, 0.0)) && close(hi, Vec3::new(4.0, 1.0, 8.0)), "{lo} {hi}");
    }

    #[test]
    fn a_mirroring_transform_keeps_normals_outward() {
        let bytes =
            model("millimeter", &cube_object(1), r#"<item objectid="1" transform="-1 0 0 0 1 0 0 0 1 0 0 0"/>"#);
        let mesh = read(&bytes).unwrap();
        assert!((mesh.volume() - 1.0).abs() < 1e-9, "volume {} (negative: inside out)", mesh.volume());
        assert!(close(bounds(&mesh).0, Vec3::new(-1.0, 0.0, 0.0)));
    }

    #[test]
    fn units_are_converted_to_millimetres() {
        let mesh = read(&model("inch", &cube_object(1), r#"<item objectid="1" transform="1 0 0 0 1 0 0 0 1 1 0 0"/>"#))
            .unwrap();
        let (lo, hi) = bounds(&mesh);
        assert!(close(lo, Vec3::new(25.4, 0.0, 0.0)) && close(hi, Vec3::new(50.8, 25.4, 25.4)), "{lo} {hi}");
    }

    #[test]
    fn attributes_in_either_quote_and_prefixed_tags() {
        let xml = format!(
            "<m:model xmlns:m='{CORE}'><m:resources><m:object id='7'><m:mesh><m:vertices>\
             <m:vertex x='1' y=\"2\" z = '3'/><m:vertex x='0' y='0' z='0'/><m:vertex x='1' y='0' z='0'/>\
             </m:vertices><m:triangles><m:triangle v1='0' v2='1' v3='2'/></m:triangles></m:mesh></m:object>\
             </m:resources><m:build><m:item objectid='7'/></m:build></m:model>"
        );
        let mesh = parse_model(&xml).unwrap();
        assert_eq!(mesh.vertices[0], Vec3::new(1.0, 2.0, 3.0));
    }

    #[test]
    fn broken_builds_are_errors_that_say_what_is_wrong() {
        let cube = cube_object(1);
        let cases = [
            (model("millimeter", &cube, r#"<item objectid="9"/>"#), "object 9"),
            (model("millimeter", &cube, r#"<item objectid="1" transform="1 0 0 0 1 0 0 0 1 0 0"/>"#), "11 numbers"),
            (model("millimeter", &cube, r#"<item objectid="1" transform="1 0 0 0 1 0 0 0 1 0 0 x"/>"#), "not a number"),
            (model("parsec", &cube, r#"<item objectid="1"/>"#), "unknown unit"),
            (
                model(
                    "millimeter",
                    r#"<object id="1"><components><component objectid="2"/></components></object><object id="2"><components><component objectid="1"/></components></object>"#,
                    r#"<item objectid="1"/>"#,
                ),
                "cycle",
            ),
            (model("millimeter", &cube, r#"<item objectid="1" path="/3D/other.model"/>"#), "another model part"),
            (package(&format!("<model xmlns=\"{CORE}\"><resources>{cube}</resources></model>")), "no <build>"),
            (package("<model><resources>"), "XML"),
        ];
        for (bytes, expected) in cases {
            let error = read(&bytes).unwrap_err().to_string();
            assert!(error.contains(expected), "expected `{expected}` in: {error}");
        }
    }

    #[test]
    fn instancing_is_bounded() {
        // Each level instances the one below ten times: 10^8 cubes.
        let mut resources = cube_object(1);
        for id in 2..=9 {
            let _ = write!(resources, r#"<object id="{id}"><components>"#);
            for _ in 0..10 {
                let _ = write!(resources, r#"<component objectid="{}"/>"#, id - 1);
            }
            resources.push_str("</components></object>");
        }
        let error = read(&model("millimeter", &resources, r#"<item objectid="9"/>"#)).unwrap_err().to_string();
        assert!(error.contains("more than"), "{error}");
    }

    #[test]
    fn not_a_zip_is_an_error() {
        assert!(read(b"hello").is_err());
    }
}
