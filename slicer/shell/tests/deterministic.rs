//! The same input gives byte-identical files: nothing written may depend on hash-map iteration order (which
//! changes with every map's random seed, so two runs in one process already differ if it leaks).
mod support;

use std::collections::BTreeMap;

use dualtile_fem::generate::icosphere;
use dualtile_mesh::{Mesh, Vec3};
use dualtile_shell::{Primitive, Shell, make_model_shell, make_shell, map_model, model_param_options, repair};
use support::{coarse, tiling};

/// Every file [`Shell::write`] writes, by name.
fn written(shell: &Shell) -> BTreeMap<String, Vec<u8>> {
    let dir = tempfile::tempdir().unwrap();
    shell.write(dir.path(), 60).unwrap();
    std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
        })
        .collect()
}

fn assert_same(a: &BTreeMap<String, Vec<u8>>, b: &BTreeMap<String, Vec<u8>>) {
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    assert!(a.contains_key("shell.stl") && a.contains_key("shell.json"), "{:?}", a.keys());
    for (name, bytes) in a {
        if name == "shell.json" {
            assert_eq!(untimed(bytes), untimed(&b[name]), "shell.json differs between two runs on the same input");
        } else {
            assert!(bytes == &b[name], "{name} differs between two runs on the same input");
        }
    }
}

/// shell.json without its one timing field (how long a model's flattening took, which no run can repeat).
fn untimed(bytes: &[u8]) -> serde_json::Value {
    let mut json: serde_json::Value = serde_json::from_slice(bytes).unwrap();
    if let Some(model) = json.get_mut("model").and_then(serde_json::Value::as_object_mut) {
        assert!(model.remove("parametrise_s").is_some_and(|s| s.as_f64().is_some_and(|s| s >= 0.0)));
    }
    json
}

#[test]
fn a_sphere_shell_is_written_byte_for_byte_the_same_twice() {
    // A sphere: a wrapping map (seam closing) and two poles (fans), both places where a set's order could leak.
    let (surface, tiling, options) = (Primitive::parse("sphere:60").unwrap().surface(4.0), tiling(), coarse(25));
    let first = make_shell(&surface, &tiling, &options).unwrap();
    let second = make_shell(&surface, &tiling, &options).unwrap();
    assert!(first.report.tiles_cut > 0);
    assert!(first.mesh.triangles == second.mesh.triangles, "the triangle order differs between two runs");
    assert_same(&written(&first), &written(&second));
}

#[test]
fn a_model_shell_is_written_byte_for_byte_the_same_twice() {
    // A closed ellipsoid model: loaded, repaired, cut open along a seam, flattened, cut and zipped shut again.
    let run = || {
        let s = icosphere(1.0, 3);
        let vertices = s.positions.into_iter().map(|p| Vec3::from_array(p) * Vec3::new(45.0, 32.0, 26.0)).collect();
        let (mesh, report) = repair(Mesh::new(vertices, s.triangles).unwrap()).unwrap();
        let model = map_model(&mesh, Some(report), &model_param_options(), 1.2).unwrap();
        make_model_shell(&model, &tiling(), &coarse(15)).unwrap()
    };
    let (first, second) = (run(), run());
    assert!(first.report.tiles_cut > 0);
    assert_same(&written(&first), &written(&second));
}
