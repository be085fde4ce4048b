//! The shipped jobs on their defaults show the pattern: the main job's panel has at least a dozen through-holes
//! (the genus of the STL it writes) and the sheet job's hollow piece holds at least a dozen hollow tiles.
use dualtile_mesh::Mesh;
use dualtile_pipeline::{Cancel, Control, DesignSpec, Inputs, JobSpec, StageOptions, TargetKind, targets};
use dualtile_profiles::{Material, Printer, ProfileSet};
use dualtile_tiling::{TileKind, Tiling};

fn job(name: &str) -> DesignSpec {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../jobs").join(name);
    match dualtile_pipeline::spec::parse(&std::fs::read_to_string(&path).unwrap()).unwrap() {
        JobSpec::Design(d) => d,
        other @ JobSpec::Print(_) => panic!("{name} is not a design job: {other:?}"),
    }
}

/// The job's own tiling stage: the same spec run as a `tiling` target, read back from the tiling.json it writes.
fn tiling_of(spec: &DesignSpec, profiles: &ProfileSet, dir: &std::path::Path) -> Tiling {
    let mut tiling_job = spec.clone();
    tiling_job.target.kind = TargetKind::Tiling;
    tiling_job.target.size_mm = None;
    tiling_job.target.tiles = None;
    tiling_job.print = false;
    tiling_job.options.remove("pattern");
    let inputs = Inputs { files: dir, profiles };
    dualtile_pipeline::run(&tiling_job, &inputs, dir, Control::new(&|_| {}, &Cancel::never())).unwrap();
    Tiling::read(&dir.join("tiling.json")).unwrap()
}

fn root(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// The genus of a closed mesh, checking it is one closed, consistently oriented body.
fn genus_of_one_body(mesh: &Mesh) -> i64 {
    let topology = mesh.topology();
    assert!(topology.is_closed_manifold(), "{topology:?}");
    let mut parent: Vec<usize> = (0..mesh.vertices.len()).collect();
    for t in &mesh.triangles {
        let a = root(&mut parent, t[0] as usize);
        for &v in &t[1..] {
            let r = root(&mut parent, v as usize);
            parent[r] = a;
        }
    }
    let bodies = (0..parent.len()).filter(|&v| root(&mut parent, v) == v).count();
    assert_eq!(bodies, 1, "one body");
    let chi = mesh.vertices.len() as i64 - topology.edges as i64 + mesh.triangles.len() as i64;
    assert_eq!(chi % 2, 0);
    (2 - chi) / 2
}

#[test]
fn the_main_job_on_its_defaults_makes_a_panel_with_a_dozen_holes() {
    let spec = job("camel-dog.toml");
    assert_eq!(spec.target.kind, TargetKind::Panel);
    let profiles = ProfileSet::builtin().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let tiling = tiling_of(&spec, &profiles, dir.path());
    let printer = &profiles.printer(&spec.profile).unwrap().profile;
    let material = &profiles.material(&spec.material).unwrap().profile;
    let options = StageOptions::from_spec(&spec).unwrap();
    let panel = targets::make_panel(&spec, &tiling, printer, material, &options, || Ok(())).unwrap();
    panel.write(dir.path()).unwrap();
    let genus = genus_of_one_body(&Mesh::read(&dir.path().join("panel.stl")).unwrap());
    assert_eq!(genus, panel.holes.len() as i64, "one through-hole per hole");
    assert!(genus >= 12, "the main job's panel has {genus} holes");
}

#[test]
fn the_sheet_job_on_its_defaults_is_two_pieces_with_a_dozen_hollow_tiles() {
    let spec = job("camel-dog-laser.toml");
    assert_eq!(spec.target.kind, TargetKind::Laser);
    let profiles = ProfileSet::builtin().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let tiling = tiling_of(&spec, &profiles, dir.path());
    let (Printer::Laser(cutter), Material::Sheet(sheet)) =
        (&profiles.printer(&spec.profile).unwrap().profile, &profiles.material(&spec.material).unwrap().profile)
    else {
        panic!("the sheet job is for a laser and a sheet")
    };
    let options = StageOptions::from_spec(&spec).unwrap();
    let job = targets::make_sheet(&spec, &tiling, cutter, sheet, &options, Cancel::never()).unwrap();
    assert_eq!(job.solid_piece.parts.len() + job.hollow_piece.parts.len(), 2);
    // Hollow tiles whose centroid (inside the tile) lies in the hollow piece, counted over the placed tiling.
    let [a, b] = tiling.lattice();
    let mut hollow_tiles = 0;
    for i in -40..=40 {
        for j in -40..=40 {
            for (kind, poly) in tiling.period_polygons() {
                if kind != TileKind::Hollow {
                    continue;
                }
                let placed = poly.translated(a * f64::from(i) + b * f64::from(j)).transformed(job.placement);
                let c = placed.centroid();
                if placed.contains(c) && job.hollow_piece.contains(c) {
                    hollow_tiles += 1;
                }
            }
        }
    }
    assert!(hollow_tiles >= 12, "the sheet shows {hollow_tiles} hollow tiles");
}
