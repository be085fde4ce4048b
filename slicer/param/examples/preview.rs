//! Flattens a few models and writes each uv layout as SVG, coloured by angle distortion.
//!
//! `cargo run --release -p dualtile-param --example preview -- OUT_DIR`
use std::time::Instant;

use dualtile_mesh::{Mesh, Vec3, shapes};
use dualtile_param::{ParamOptions, parametrise};

fn icosphere(radius: f64, levels: usize) -> Mesh {
    let s = dualtile_fem::generate::icosphere(radius, levels);
    Mesh::new(s.positions.into_iter().map(Vec3::from_array).collect(), s.triangles).unwrap()
}

fn main() {
    let out = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "param-preview".into()));
    std::fs::create_dir_all(&out).expect("the output directory can be made");
    let models: Vec<(&str, Mesh)> = vec![
        ("icosphere", icosphere(50.0, 3)),
        ("uv-sphere", shapes::uv_sphere(Vec3::ZERO, 50.0, 24, 32)),
        ("cylinder", shapes::cylinder(Vec3::ZERO, 20.0, 60.0, 32)),
        ("uv-sphere-fine", shapes::uv_sphere(Vec3::ZERO, 50.0, 100, 101)),
        ("icosphere-20k", icosphere(50.0, 5)),
    ];
    for (name, mesh) in models {
        let t = Instant::now();
        match parametrise(&mesh, &ParamOptions::default()) {
            Ok(p) => {
                let path = out.join(format!("{name}.svg"));
                std::fs::write(&path, p.svg()).expect("the SVG can be written");
                println!(
                    "{name}: {} faces in {:.3} s, seam {} edges, {} ARAP iterations, bijective {}; {:?} -> {}",
                    mesh.triangles.len(),
                    t.elapsed().as_secs_f64(),
                    p.seam.len(),
                    p.arap_iterations,
                    p.is_bijective(),
                    p.summary,
                    path.display()
                );
            }
            Err(e) => println!("{name}: error: {e}"),
        }
    }
}
