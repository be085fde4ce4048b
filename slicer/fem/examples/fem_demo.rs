//! Writes the stage's files for two synthetic cases, to look at and to open in ParaView or meshio:
//! `cargo run -p dualtile-fem --example fem_demo -- OUT_DIR` makes `OUT_DIR/cantilever/` (one check) and
//! `OUT_DIR/strip/` (the thickening loop on a weak connector).
use std::path::PathBuf;

use dualtile_fem::enhance::{Iteration, Phase};
use dualtile_fem::generate::{NeckedStrip, box_mesh};
use dualtile_fem::output::{FemJson, write_all};
use dualtile_fem::{Elastic, EnhanceOptions, FemOptions, LoadCase, analyse, enhance};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "fem-demo".to_owned()));
    let m = Elastic::pla();

    let case = LoadCase::parse(&["x<=0"], &["force=0,0,-20@x>=100"])?;
    let a = analyse(&box_mesh([0.0; 3], [100.0, 10.0, 5.0], [20, 2, 2]), &case, &m, &FemOptions::default())?;
    let json = FemJson {
        report: a.report.clone(),
        material: m,
        load_case: case,
        iterations: vec![Iteration::from_analysis(0, Phase::Initial, 0, &a)],
        stop: None,
        notes: Vec::new(),
    };
    write_all(&out.join("cantilever"), &a, &json)?;
    println!("cantilever: max von Mises {:.2} MPa, {} dofs", a.report.max_von_mises_mpa, a.report.dofs);

    let design = NeckedStrip { nx: 32, ny: 6, ..NeckedStrip::default() };
    let case = LoadCase::parse(&["x<=0"], &["force=0,0,-0.6@x>=92"])?;
    let e = enhance(&design, &case, &m, &EnhanceOptions::default())?;
    let json = FemJson {
        report: e.analysis.report.clone(),
        material: m,
        load_case: case,
        iterations: e.iterations.clone(),
        stop: Some(e.stop.to_string()),
        notes: e.notes.clone(),
    };
    write_all(&out.join("strip"), &e.analysis, &json)?;
    for it in &e.iterations {
        println!("strip {:>2} {:?}: {:.1} mm³, {:.2} MPa", it.index, it.phase, it.volume_mm3, it.max_von_mises_mpa);
    }
    println!("strip: {}", e.stop);
    Ok(())
}
