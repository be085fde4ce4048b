//! Writes the procedural test meshes as STL files, for trying the CLI:
//! `cargo run -p dualtile-sla --example make_meshes -- DIR`.
use dualtile_mesh::{Vec3, shapes};

fn main() -> std::io::Result<()> {
    let dir = std::env::args().nth(1).unwrap_or_else(|| ".".to_owned());
    let meshes = [
        ("cube", shapes::cuboid(Vec3::ZERO, Vec3::splat(10.0))),
        ("t", shapes::t_shape(4.0, 20.0, 6.0, 3.0, 6.0)),
        ("sphere-shell", shapes::sphere_shell(Vec3::ZERO, 37.5, 1.2, 96, 192)),
    ];
    for (name, mesh) in meshes {
        std::fs::write(format!("{dir}/{name}.stl"), mesh.to_binary_stl())?;
    }
    Ok(())
}
