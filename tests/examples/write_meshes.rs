//! Writes the procedural test meshes as STL files into a folder, for trying
//! the CLI or another slicer on them: `cargo run -p dualtile-tests --example write_meshes -- DIR`.
use dualtile_mesh::{Vec3, shapes};

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| ".".into());
    std::fs::create_dir_all(&dir).expect("create the folder");
    let meshes = [
        ("cube", shapes::cuboid(Vec3::ZERO, Vec3::splat(20.0))),
        ("cylinder", shapes::cylinder(Vec3::ZERO, 10.0, 20.0, 96)),
        ("tee", shapes::t_shape(6.0, 30.0, 15.0, 5.0, 10.0)),
        ("shell-30", shapes::sphere_shell(Vec3::ZERO, 15.0, 1.2, 48, 96)),
        ("shell-100", shapes::sphere_shell(Vec3::ZERO, 50.0, 1.2, 112, 224)),
    ];
    for (name, mesh) in meshes {
        let path = format!("{dir}/{name}.stl");
        std::fs::write(&path, mesh.to_binary_stl()).expect("write");
        println!("{path}: {} triangles", mesh.triangles.len());
    }
}
