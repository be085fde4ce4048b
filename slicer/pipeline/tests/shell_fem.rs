//! The shell target and the `[fem]` step: specs refused by field, and a
//! coarse sphere shell made, checked and published as files.
use dualtile_pipeline::{Cancel, Control, DesignSpec, Inputs, JobSpec, Stage};
use dualtile_profiles::ProfileSet;

const SHELL: &str = r#"
kind = "design"
name = "camel dog sphere"
shapes = ["camel", "dog"]
profile = "prusa-mk3s"
material = "pla"
[target]
kind = "shell"
primitive = "sphere:60"
[options.tiling]
rule = "flip1"
[options.shell]
tiles = 12
edge_mm = 5.0
[fem]
fix = ["z<=-27"]   # the sphere is centred on the origin
load = ["force=0,0,-5@z>=27"]
"#;

fn design(text: &str) -> DesignSpec {
    match dualtile_pipeline::spec::parse(text).unwrap() {
        JobSpec::Design(d) => d,
        other @ JobSpec::Print(_) => panic!("not a design job: {other:?}"),
    }
}

fn fields(text: &str) -> Vec<String> {
    dualtile_pipeline::spec::parse(text).unwrap_err().0.into_iter().map(|e| e.field).collect()
}

#[test]
fn fem_and_shell_fields_are_checked_one_by_one() {
    assert_eq!(fields(&SHELL.replace("force=0,0,-5@z>=27", "force=0,0@z>=27")), ["fem.load[0]"]);
    assert_eq!(fields(&SHELL.replace("\"z<=-27\"", "\"z<<-27\"")), ["fem.fix[0]"]);
    assert_eq!(fields(&SHELL.replace("load = [\"force=0,0,-5@z>=27\"]", "load = []")), ["fem.load"]);
    assert_eq!(fields(&SHELL.replace("[fem]", "[fem]\nsafety_factor = -1")), ["fem.safety_factor"]);
    assert_eq!(fields(&SHELL.replace("[fem]", "[fem]\nbogus = 1")), ["fem.bogus"]);
    assert_eq!(fields(&SHELL.replace("sphere:60", "sphere")), ["target.primitive"]);
    assert_eq!(fields(&SHELL.replace("tiles = 12", "tiles = 0")), ["options.shell.tiles"]);
    let tiling = SHELL.replace("kind = \"shell\"\nprimitive = \"sphere:60\"", "kind = \"tiling\"");
    assert_eq!(fields(&tiling), ["fem"]);
    // The older table form gets an answer naming the field.
    let table = SHELL.replace("\"sphere:60\"", "{ shape = \"box\", size_mm = [40.0, 40.0, 10.0] }");
    assert_eq!(fields(&table), ["target.primitive"]);
    let profiles = ProfileSet::builtin().unwrap();
    let model = design(&SHELL.replace("primitive = \"sphere:60\"", "model = \"cat.stl\""));
    dualtile_pipeline::validate(&model, &profiles).unwrap();
    assert_eq!(JobSpec::Design(model).required_files(), ["cat.stl"], "the model is uploaded with the job");
    let traversal = SHELL.replace("primitive = \"sphere:60\"", "model = \"../cat.stl\"");
    assert_eq!(fields(&traversal), ["target.model"]);
    dualtile_pipeline::validate(&design(SHELL), &profiles).unwrap();
    let plan = dualtile_pipeline::plan(&design(SHELL), &profiles).unwrap();
    assert_eq!(plan, [Stage::Tiling, Stage::Shell, Stage::Fem], "not printed: not sliced");
}

#[test]
#[ignore = "tiling, a coarse sphere shell and its FEM check (release mode in CI)"]
fn a_coarse_sphere_shell_is_made_checked_and_published() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let report =
        dualtile_pipeline::run(&design(SHELL), &inputs, out.path(), Control::new(&|_| {}, &Cancel::never())).unwrap();
    for name in
        ["shell.stl", "shell.3mf", "shell.json", "shell.png", "midsurface.json", "fem.json", "fem.vtu", "stress.png"]
    {
        assert!(report.artifacts.iter().any(|a| a == name), "{name} not in {:?}", report.artifacts);
        assert!(out.path().join(name).is_file(), "{name} not published");
    }
    let shell = report.shell.as_ref().unwrap();
    assert!(shell.tiles_cut > 0, "{shell:?}");
    assert!((shell.size_mm[2] - 60.0).abs() < 5.0, "{shell:?}");
    let fem = report.fem.as_ref().unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("fem.json")).unwrap()).unwrap();
    let sf = written["safety_factor"].as_f64().unwrap();
    assert!((sf - fem.safety_factor).abs() <= 1e-12 * sf, "fem.json {sf} vs report {}", fem.safety_factor);
    assert!(fem.max_von_mises_mpa > 0.0 && fem.safety_factor.is_finite(), "{fem:?}");
    let mid = dualtile_fem::MidSurface::read(&out.path().join("midsurface.json")).unwrap();
    assert!(!mid.surface.triangles.is_empty());
    assert!(report.one_line().contains("FEM safety factor"), "{}", report.one_line());
}

#[test]
#[ignore = "tiling and a shell on the shipped pebble model (release mode in CI)"]
fn a_shell_job_on_an_uploaded_model_writes_one_closed_body_with_a_tunnel_per_extra_hole() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let files = out.path().join("uploads");
    std::fs::create_dir(&files).unwrap();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/pebble.obj");
    std::fs::copy(model, files.join("pebble.obj")).unwrap();
    let spec = SHELL
        .replace("primitive = \"sphere:60\"", "model = \"pebble.obj\"")
        .replace("tiles = 12", "tiles = 20")
        .replace(
            "[fem]\nfix = [\"z<=-27\"]   # the sphere is centred on the origin\nload = [\"force=0,0,-5@z>=27\"]\n",
            "",
        );
    assert!(!spec.contains("[fem]"), "the FEM table was removed");
    let published = out.path().join("out");
    std::fs::create_dir(&published).unwrap();
    let inputs = Inputs { files: &files, profiles: &profiles };
    let report =
        dualtile_pipeline::run(&design(&spec), &inputs, &published, Control::new(&|_| {}, &Cancel::never())).unwrap();
    let shell = report.shell.as_ref().unwrap();
    assert!(shell.tiles_cut > 0, "{shell:?}");
    let mesh = dualtile_mesh::Mesh::read(&published.join("shell.stl")).unwrap();
    let body = dualtile_shell::body_report(&mesh);
    assert!(body.is_one_closed_outward_body(), "{body:?}");
    // A closed wall with H holes: one hole makes a cup, each further one a handle.
    assert_eq!(body.genus, shell.tiles_cut as i64 - 1, "{body:?} {shell:?}");
    assert!(report.fem.is_none(), "no [fem] table, no strength check");
}

const PANEL: &str = r#"
kind = "design"
name = "camel dog panel, strengthened"
shapes = ["camel", "dog"]
profile = "prusa-mk3s"
material = "pla"
print = true
[target]
kind = "panel"
size_mm = [60.0, 40.0]
tiles = 6
[options.tiling]
rule = "flip1"
[fem]
fix = ["x<=3"]
load = ["force=0,0,-4@x>=45"]
safety_factor = 40.0
optimize = true
"#;

/// `[fem] optimize` once reported the thickened part's safety factor and then sliced the panel as designed.
#[test]
#[ignore = "a panel through the [fem] optimize loop and the FDM slicer (release mode in CI)"]
fn with_optimize_the_part_the_strength_loop_chose_is_what_gets_sliced() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let report =
        dualtile_pipeline::run(&design(PANEL), &inputs, out.path(), Control::new(&|_| {}, &Cancel::never())).unwrap();
    let fem = report.fem.as_ref().unwrap();
    assert!(fem.iterations > 1, "the loop should have thickened the panel: {fem:?}");
    let sliced = report.sliced.as_ref().unwrap();
    assert!(sliced.optimized && sliced.mesh == "optimized_panel.stl", "{sliced:?}");
    assert!(report.artifacts.iter().any(|a| a == "optimized_panel.stl"), "{:?}", report.artifacts);
    let volume = |name: &str| dualtile_mesh::Mesh::read(&out.path().join(name)).unwrap().volume();
    let (designed, optimized) = (volume("panel.stl"), volume("optimized_panel.stl"));
    // The sliced solid is the one the FEM analysed last (the same prisms over the mid-surface), not the design.
    assert!(
        (sliced.volume_cm3 * 1000.0 - optimized).abs() <= 1e-5 * optimized, // STL stores f32
        "{sliced:?} vs {optimized} mm³"
    );
    assert!(
        (optimized - fem.volume_mm3).abs() <= 1e-3 * fem.volume_mm3,
        "sliced {optimized} vs FEM {} mm³",
        fem.volume_mm3
    );
    assert!(optimized > 1.05 * designed, "optimised {optimized} mm³, designed {designed} mm³");
    // And the G-code is of it: the slicer saw the thickened top.
    let print = report.print.as_ref().unwrap();
    let mesh = dualtile_mesh::Mesh::read(&out.path().join("optimized_panel.stl")).unwrap();
    let top = mesh.vertices.iter().map(|v| v.z).fold(0.0, f64::max);
    assert!(top > 1.2 + 0.1, "the panel's thickest point {top} mm");
    assert!((print.size_mm[2] - top).abs() < 0.25, "printed height {} vs part {top}", print.size_mm[2]);
    assert!(report.one_line().contains("the optimised part optimized_panel.stl"), "{}", report.one_line());
}
