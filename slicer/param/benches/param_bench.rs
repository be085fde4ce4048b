//! Time to flatten closed spheres (seam search, Tutte, ARAP, report) and a disk patch.
//!
//! `cargo bench -p dualtile-param` runs every case; `cargo bench -p dualtile-param -- sphere` only those whose name
//! contains `sphere`. Target: the 20k-face sphere well under 2 s in release.
use std::time::Instant;

use dualtile_mesh::{Mesh, Vec3};
use dualtile_param::{ParamOptions, parametrise};

fn icosphere(radius: f64, levels: usize) -> Mesh {
    let s = dualtile_fem::generate::icosphere(radius, levels);
    Mesh::new(s.positions.into_iter().map(Vec3::from_array).collect(), s.triangles).unwrap()
}

type Maker = Box<dyn Fn() -> Mesh>;

fn main() {
    let filter: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let cases: Vec<(&str, Maker)> = vec![
        ("sphere-5k", Box::new(|| icosphere(50.0, 4))),
        ("sphere-20k", Box::new(|| icosphere(50.0, 5))),
        ("uv-sphere-20k", Box::new(|| dualtile_mesh::shapes::uv_sphere(Vec3::ZERO, 50.0, 100, 101))),
        (
            "hemisphere-20k",
            Box::new(|| {
                let mut m = dualtile_mesh::shapes::uv_sphere(Vec3::ZERO, 50.0, 100, 101);
                let keep: Vec<[u32; 3]> = m
                    .triangles
                    .iter()
                    .copied()
                    .filter(|t| t.iter().all(|&v| m.vertices[v as usize].z <= 1e-9))
                    .collect();
                m.triangles = keep;
                m
            }),
        ),
    ];
    for (name, make) in cases {
        if !filter.is_empty() && !filter.iter().any(|f| name.contains(f.as_str())) {
            continue;
        }
        let mesh = make();
        let runs = 3;
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..runs {
            let t = Instant::now();
            let p = parametrise(&mesh, &ParamOptions::default()).expect("the benchmark meshes flatten");
            best = best.min(t.elapsed().as_secs_f64());
            last = Some(p);
        }
        let p = last.unwrap();
        let s = p.summary;
        println!(
            "{name:>16}: {:>6} faces, best of {runs} {:>7.3} s; seam {} edges; angle mean {:.2}° p95 {:.2}°; \
             area ratio p05 {:.3} p95 {:.3}; stretch p95 {:.3}; bijective {}",
            mesh.triangles.len(),
            best,
            p.seam.len(),
            s.angle_mean_deg,
            s.angle_p95_deg,
            s.area_ratio_p05,
            s.area_ratio_p95,
            s.stretch_p95,
            p.is_bijective()
        );
    }
}
