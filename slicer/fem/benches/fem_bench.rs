//! DOFs and assembly / factorisation / solve times for meshes of about 10k, 50k and 200k tetrahedra.
//!
//! `cargo bench -p dualtile-fem` runs every case; `cargo bench -p dualtile-fem -- shell` only those whose name
//! contains `shell`. Shell cases are what the pipeline runs (a curved wall, two layers through it); the solid box
//! is the worst case for fill-in.
use std::time::Instant;

use dualtile_fem::generate::{box_mesh, half_cylinder};
use dualtile_fem::{Elastic, ElementOrder, FemOptions, LoadCase, ShellOptions, TetMesh, analyse, extrude_shell};

type Maker = Box<dyn Fn() -> (TetMesh, LoadCase)>;

/// A half-cylinder shell (r 30 mm, 120 mm long, wall 1.2 mm) of about `tets` tetrahedra in `layers` layers, two
/// grid cells along x for one around.
fn shell(tets: usize, layers: usize) -> TetMesh {
    let nt = ((tets as f64 / (12 * layers) as f64).sqrt().round() as usize).max(1);
    let nx = ((tets as f64 / (6 * layers * nt) as f64).round() as usize).max(1);
    let s = half_cylinder(30.0, 120.0, nx, nt);
    extrude_shell(&s, &vec![1.2; s.positions.len()], &ShellOptions::with_layers(layers)).unwrap().mesh
}

fn main() {
    let filter: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let cases: Vec<(&str, ElementOrder, Maker)> = vec![
        // The pipeline's default: quadratic, one layer through the wall.
        ("shell-10k", ElementOrder::Quadratic, Box::new(|| (shell(10_000, 1), shell_case()))),
        ("shell-50k", ElementOrder::Quadratic, Box::new(|| (shell(50_000, 1), shell_case()))),
        ("shell-200k", ElementOrder::Quadratic, Box::new(|| (shell(200_000, 1), shell_case()))),
        // The previous default, two quadratic layers: the same tetrahedron count costs twice the flops ...
        ("shell-50k-2l", ElementOrder::Quadratic, Box::new(|| (shell(50_000, 2), shell_case()))),
        // ... and this is its mid-surface with one layer: the same shell, half the tetrahedra.
        ("shell-25k", ElementOrder::Quadratic, Box::new(|| (shell(25_000, 1), shell_case()))),
        // Linear elements need two layers and still lock in bending (see vM_MPa against the quadratic rows).
        ("shell-10k-2l", ElementOrder::Linear, Box::new(|| (shell(10_000, 2), shell_case()))),
        ("shell-50k-2l", ElementOrder::Linear, Box::new(|| (shell(50_000, 2), shell_case()))),
        ("shell-200k-2l", ElementOrder::Linear, Box::new(|| (shell(200_000, 2), shell_case()))),
        (
            "solid-10k",
            ElementOrder::Linear,
            Box::new(|| (box_mesh([0.0; 3], [60.0, 20.0, 20.0], [36, 7, 7]), solid_case())),
        ),
        (
            "solid-50k",
            ElementOrder::Linear,
            Box::new(|| (box_mesh([0.0; 3], [60.0, 20.0, 20.0], [60, 12, 12]), solid_case())),
        ),
        (
            "solid-200k",
            ElementOrder::Linear,
            Box::new(|| (box_mesh([0.0; 3], [60.0, 20.0, 20.0], [96, 19, 19]), solid_case())),
        ),
        (
            "solid-10k",
            ElementOrder::Quadratic,
            Box::new(|| (box_mesh([0.0; 3], [60.0, 20.0, 20.0], [36, 7, 7]), solid_case())),
        ),
    ];
    println!(
        "{:<13} {:<9} {:>7} {:>7} {:>8} {:>9} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>7} {:>4} {:>5}",
        "case",
        "order",
        "tets",
        "nodes",
        "dofs",
        "nnz(K)",
        "nnz(L)",
        "mesh_s",
        "asm_s",
        "symb_s",
        "num_s",
        "total_s",
        "vM_MPa",
        "GFlop",
        "cg",
        "sep"
    );
    for (name, order, make) in &cases {
        let label = format!("{name}-{order:?}").to_lowercase();
        if !filter.is_empty() && !filter.iter().any(|f| label.contains(f.as_str())) {
            continue;
        }
        let t = Instant::now();
        let (mesh, case) = make();
        let mesh_s = t.elapsed().as_secs_f64();
        let mut o = FemOptions::default();
        o.order = *order;
        // DUALTILE_FEM_SOLVER=ORDERING,PRECISION (scalar_amd|node_amd, double|mixed) to compare variants.
        if let Ok(v) = std::env::var("DUALTILE_FEM_SOLVER") {
            let (ordering, precision) = v.split_once(',').expect("DUALTILE_FEM_SOLVER=ORDERING,PRECISION");
            o.solver.ordering = serde_json::from_str(&format!("\"{ordering}\"")).expect("ordering");
            o.solver.precision = serde_json::from_str(&format!("\"{precision}\"")).expect("precision");
        }
        // DUALTILE_FEM_SPLIT_MIN_DOFS=N moves the two-domain threshold (a huge N turns it off).
        if let Ok(v) = std::env::var("DUALTILE_FEM_SPLIT_MIN_DOFS") {
            o.solver.split_min_dofs = v.parse().expect("DUALTILE_FEM_SPLIT_MIN_DOFS=N");
        }
        let a = analyse(&mesh, &case, &Elastic::pla(), &o).expect("bench case solves");
        let s = a.report.stats;
        println!(
            "{:<13} {:<9} {:>7} {:>7} {:>8} {:>9} {:>10} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>9.3} {:>7.2} {:>4} {:>5}",
            name,
            format!("{order:?}").to_lowercase(),
            s.elements,
            s.nodes,
            s.dofs,
            s.nnz,
            s.factor_nnz,
            mesh_s,
            s.assembly_s,
            s.symbolic_s,
            s.numeric_s,
            s.total_s,
            a.report.max_von_mises_mpa,
            s.factor_flops * 1e-9,
            s.iterations,
            s.separator_dofs
        );
    }
}

fn shell_case() -> LoadCase {
    LoadCase::parse(&["z<=0.7"], &["pressure=0.01"]).unwrap()
}

fn solid_case() -> LoadCase {
    LoadCase::parse(&["x<=0"], &["force=0,0,-100@x>=60"]).unwrap()
}
