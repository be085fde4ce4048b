//! Writes models/pebble.obj, the small model the README's `dualtile shell --model` example uses: a three-axis
//! ellipsoid (90 × 64 × 52 mm) with a bump on its upper +x side, an icosphere of 5120 faces underneath. Made
//! here, procedurally, so the project ships no third-party model.
//!
//! `cargo run -p dualtile-shell --example pebble -- models/pebble.obj`
use std::fmt::Write as _;

use dualtile_mesh::Vec3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "models/pebble.obj".into());
    let sphere = dualtile_fem::generate::icosphere(1.0, 4);
    let bump = Vec3::new(1.0, 0.3, 0.8).normalize();
    let mut text = String::from("# pebble: made by `cargo run -p dualtile-shell --example pebble` (dualtile), mm\n");
    for p in &sphere.positions {
        let n = Vec3::from_array(*p).normalize();
        let r = 1.0 + 0.18 * (-(n - bump).length_squared() / 0.3).exp();
        let q = Vec3::new(45.0 * n.x, 32.0 * n.y, 26.0 * n.z) * r;
        writeln!(text, "v {:.4} {:.4} {:.4}", q.x, q.y, q.z)?;
    }
    for t in &sphere.triangles {
        writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    std::fs::write(&out, text)?;
    println!("{} faces -> {out}", sphere.triangles.len());
    Ok(())
}
