//! Job specs through the pipeline: files written, read back by their own
//! readers, progress in order, cancellation, and refusals by field.
use std::sync::Mutex;

use dualtile_mesh::{Vec3, shapes};
use dualtile_pipeline::{Cancel, Control, DesignSpec, Inputs, JobSpec, PipelineError, Progress, Stage};
use dualtile_profiles::ProfileSet;

fn design(text: &str) -> DesignSpec {
    match dualtile_pipeline::spec::parse(text).unwrap() {
        JobSpec::Design(d) => d,
        other @ JobSpec::Print(_) => panic!("not a design job: {other:?}"),
    }
}

const TILING: &str = r#"
kind = "design"
name = "camel dog tiling"
shapes = ["camel", "dog"]
profile = "prusa-mk3s"
material = "pla"
[target]
kind = "tiling"
[options.tiling]
rule = "flip1"
"#;

fn no_partial_files(dir: &std::path::Path) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "temporary `{name}` left behind");
    }
}

#[test]
fn a_tiling_job_writes_readable_files_a_report_and_reports_progress_in_order() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let spec = design(TILING);
    let seen = Mutex::new(Vec::<Progress>::new());
    let record = |p: Progress| seen.lock().unwrap().push(p);
    let cancel = Cancel::never();
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let report = dualtile_pipeline::run(&spec, &inputs, out.path(), Control::new(&record, &cancel)).unwrap();

    assert_eq!(report.artifacts, ["fidelity.png", "tiling.json", "tiling.png", "tiling.svg", "report.json"]);
    let tiling = dualtile_tiling::Tiling::read(&out.path().join("tiling.json")).unwrap();
    assert_eq!(tiling.rule, dualtile_tiling::Rule::Flip1, "options.tiling.rule reached the search");
    let summary = report.tiling.as_ref().unwrap();
    assert_eq!((summary.primary.as_str(), summary.secondary.as_str()), ("camel", "dog"));
    assert_eq!(summary.fidelity_hollow, tiling.fidelity.hollow);
    // The spec asks for no λ, so the search balances: the solid pays for
    // the hollow (at λ = 0.5 it stays exact and the hollow ends near 0.41),
    // here under flip1 alone, whose best camel/dog is 0.155 / 0.337.
    let score = (summary.fidelity_solid / 0.15).max(summary.fidelity_hollow / 0.30);
    assert!(summary.fidelity_solid > 0.05 && score < 1.2, "{summary:?}");
    let written: dualtile_pipeline::Report =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap()).unwrap();
    assert_eq!(written.tiling, report.tiling);
    assert!(std::fs::read(out.path().join("tiling.png")).unwrap().starts_with(b"\x89PNG"));
    no_partial_files(out.path());

    let seen = seen.into_inner().unwrap();
    assert!(seen.iter().all(|p| p.stage == Stage::Tiling), "{seen:?}");
    assert_eq!(seen.first().map(|p| p.fraction), Some(0.0));
    assert_eq!(seen.last().map(|p| (p.fraction, p.overall)), Some((1.0, 1.0)));
    assert!(seen.windows(2).all(|w| w[0].overall <= w[1].overall), "{seen:?}");
    assert_eq!(report.stages.len(), 1);
}

#[test]
fn a_cancelled_run_stops_before_its_stage_and_writes_nothing() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let cancel = Cancel::new();
    cancel.cancel();
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let err = dualtile_pipeline::run(&design(TILING), &inputs, out.path(), Control::new(&|_| {}, &cancel)).unwrap_err();
    assert!(matches!(err, PipelineError::Cancelled(Stage::Tiling)), "{err}");
    assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0);
}

#[test]
fn an_uploaded_shape_file_is_read_from_the_jobs_folder() {
    let profiles = ProfileSet::builtin().unwrap();
    let dir = tempfile::tempdir().unwrap();
    // A plus sign: concave, as the method needs, and not in the library.
    let points = [
        [20, 0],
        [40, 0],
        [40, 20],
        [60, 20],
        [60, 40],
        [40, 40],
        [40, 60],
        [20, 60],
        [20, 40],
        [0, 40],
        [0, 20],
        [20, 20],
    ];
    let json = serde_json::json!({"name": "plus", "points": points});
    std::fs::write(dir.path().join("plus.json"), json.to_string()).unwrap();
    let text = TILING.replace(r#"["camel", "dog"]"#, r#"["file:plus.json", "dog"]"#).replace("flip1", "auto");
    let inputs = Inputs { files: dir.path(), profiles: &profiles };
    let out = dir.path().join("out");
    let report =
        dualtile_pipeline::run(&design(&text), &inputs, &out, Control::new(&|_| {}, &Cancel::never())).unwrap();
    assert_eq!(report.tiling.unwrap().primary, "plus");

    let missing = TILING.replace(r#"["camel", "dog"]"#, r#"["file:nope.svg", "dog"]"#);
    let err =
        dualtile_pipeline::run(&design(&missing), &inputs, &out, Control::new(&|_| {}, &Cancel::never())).unwrap_err();
    assert!(matches!(&err, PipelineError::Input { field, .. } if field == "shapes[0]"), "{err}");
    assert!(err.is_input());
}

fn fields(errors: &dualtile_pipeline::SpecErrors) -> Vec<&str> {
    errors.0.iter().map(|e| e.field.as_str()).collect()
}

#[test]
fn bad_specs_are_refused_field_by_field_before_anything_runs() {
    let profiles = ProfileSet::builtin().unwrap();
    let bad_option =
        TILING.replace("rule = \"flip1\"", "rule = \"flip1\"\nrull = 3\n[options.slice]\ninfill_density_percent = 140");
    let errors = dualtile_pipeline::spec::parse(&bad_option).unwrap_err();
    assert_eq!(fields(&errors), ["options.tiling.rull", "options.slice.infill_density_percent"], "{errors}");

    let bad_rule = TILING.replace("flip1", "spiral");
    assert_eq!(fields(&dualtile_pipeline::spec::parse(&bad_rule).unwrap_err()), ["options.tiling.rule"]);

    let unknown_shape = TILING.replace("\"dog\"", "\"unicorn\"");
    let errors = dualtile_pipeline::spec::parse(&unknown_shape).unwrap_err();
    assert_eq!(fields(&errors), ["shapes[1]"]);
    assert!(errors.to_string().contains("unicorn"), "{errors}");

    let reserved = TILING.replace("\"dog\"", "\"file:tiling.json\"");
    assert_eq!(fields(&dualtile_pipeline::spec::parse(&reserved).unwrap_err()), ["shapes[1]"]);

    let printed_tiling = TILING.replace("material = \"pla\"", "material = \"pla\"\nprint = true");
    assert_eq!(fields(&dualtile_pipeline::spec::parse(&printed_tiling).unwrap_err()), ["print"]);

    let wrong_material = design(&TILING.replace("\"pla\"", "\"standard-resin\""));
    assert_eq!(fields(&dualtile_pipeline::validate(&wrong_material, &profiles).unwrap_err()), ["material"]);
    let no_profile = design(&TILING.replace("prusa-mk3s", "prusa-mk9"));
    assert_eq!(fields(&dualtile_pipeline::validate(&no_profile, &profiles).unwrap_err()), ["profile"]);
}

#[test]
fn the_tiling_lambda_is_auto_by_default_a_number_or_refused_by_name() {
    use dualtile_pipeline::StageOptions;
    use dualtile_tiling::SearchOptions;
    let options = |text: &str| StageOptions::from_spec(&design(text)).map(|o| o.tiling);
    let with = |lambda: &str| TILING.replace("rule = \"flip1\"", &format!("lambda = {lambda}"));
    let balanced = SearchOptions::balanced();
    assert_eq!(options(&TILING.replace("rule = \"flip1\"", "")).unwrap(), balanced, "the default balances");
    assert_eq!(options(&with("\"auto\"")).unwrap(), balanced);
    assert!(options(&with("\"auto\"")).unwrap().trades());
    let fixed = options(&with("0.3")).unwrap();
    assert_eq!(fixed, SearchOptions::liu(0.3));
    assert!(!fixed.trades() && fixed.morph.lambda == 0.3);
    assert_eq!(options(&with("1")).unwrap().morph.lambda, 1.0, "an integer is a number too");
    for bad in ["-1", "1.5", "\"sometimes\"", "\"0.3\"", "true"] {
        let errors = dualtile_pipeline::spec::parse(&with(bad)).unwrap_err();
        assert_eq!(fields(&errors), ["options.tiling.lambda"], "{bad}: {errors}");
        let text = errors.to_string();
        assert!(
            text.contains("options.tiling.lambda: ") && text.contains("between 0 and 1 or `auto`"),
            "{bad}: {text}"
        );
    }
    let errors = dualtile_pipeline::spec::parse(&with("\"sometimes\"")).unwrap_err().to_string();
    assert!(errors.contains("sometimes"), "the bad value is quoted back: {errors}");
}

#[test]
fn option_sections_no_stage_reads_are_refused_by_name_and_nothing_runs() {
    // `[options.fem]`, `[options.gcode]` and `[options.laser]` were once
    // accepted and silently ignored; a misspelt stage is refused as well.
    for (section, hint) in
        [("fem", "[fem]"), ("gcode", "profiles"), ("laser", "target.size_mm"), ("tilling", "expected one of")]
    {
        let text = format!("{TILING}[options.{section}]\nsomething = 1\n");
        let errors = dualtile_pipeline::spec::parse(&text).unwrap_err();
        assert_eq!(fields(&errors), [format!("options.{section}").as_str()], "{errors}");
        assert!(errors.to_string().contains(hint), "{section}: {errors}");
    }
    // The same refusal when a spec built in code reaches `run` directly.
    let profiles = ProfileSet::builtin().unwrap();
    let mut spec = design(TILING);
    spec.options.insert("gcode".to_owned(), serde_json::json!({"retract_mm": 1}));
    let out = tempfile::tempdir().unwrap();
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let err = dualtile_pipeline::run(&spec, &inputs, out.path(), Control::new(&|_| {}, &Cancel::never())).unwrap_err();
    assert!(matches!(&err, PipelineError::Spec(e) if fields(e) == ["options.gcode"]), "{err}");
    assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0, "nothing written");
}

/// A small plate: the machine stages of every mesh target.
fn plate() -> dualtile_mesh::Mesh {
    shapes::cuboid(Vec3::new(0.0, 0.0, 0.0), Vec3::new(30.0, 20.0, 1.2))
}

#[test]
fn a_mesh_becomes_gcode_with_its_estimates_on_an_fdm_profile() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let spec =
        design(&TILING.replace("[options.tiling]\nrule = \"flip1\"", "[options.slice]\ninfill_density_percent = 20"));
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let stages = Mutex::new(Vec::new());
    let record = |p: Progress| {
        let mut s = stages.lock().unwrap();
        if s.last() != Some(&p.stage) {
            s.push(p.stage);
        }
    };
    let report =
        dualtile_pipeline::run_mesh(&spec, &plate(), &inputs, out.path(), Control::new(&record, &Cancel::never()))
            .unwrap();
    assert_eq!(stages.into_inner().unwrap(), [Stage::Slice, Stage::Gcode]);
    assert_eq!(report.artifacts, ["print.gcode", "layers.png", "report.json"]);
    let print = report.print.as_ref().unwrap();
    assert_eq!(print.layers, 6, "1.2 mm in 0.2 mm layers");
    for (got, want) in print.size_mm.iter().zip([30.0, 20.0, 1.2]) {
        assert!((got - want).abs() < 1e-6, "{:?}", print.size_mm);
    }
    assert!(print.time_s > 0.0 && print.filament_mm > 0.0 && print.filament_g > 0.0, "{print:?}");
    // The G-code reader and estimator agree with the report.
    let text = std::fs::read_to_string(out.path().join("print.gcode")).unwrap();
    assert!(text.contains(";LAYER_CHANGE"));
    let extruded: f64 = text
        .lines()
        .filter(|l| l.starts_with("G1 ") && !l.contains(";TYPE"))
        .filter_map(|l| l.split_whitespace().find_map(|w| w.strip_prefix('E')).and_then(|e| e.parse::<f64>().ok()))
        .filter(|e| *e > 0.0)
        .sum();
    assert!(extruded > 0.0);
    no_partial_files(out.path());
}

#[test]
fn a_mesh_too_large_for_the_bed_is_the_users_problem() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let huge = shapes::cuboid(Vec3::new(0.0, 0.0, 0.0), Vec3::new(400.0, 20.0, 1.2));
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let err = dualtile_pipeline::run_mesh(
        &design(TILING),
        &huge,
        &inputs,
        out.path(),
        Control::new(&|_| {}, &Cancel::never()),
    )
    .unwrap_err();
    assert!(matches!(err, PipelineError::Input { stage: Stage::Slice, .. }), "{err}");
    assert!(err.to_string().contains("does not fit"), "{err}");
}

#[test]
fn a_mesh_becomes_an_sl1_archive_on_an_sla_profile() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let text = TILING.replace("prusa-mk3s", "prusa-sl1s").replace("\"pla\"", "\"standard-resin\"");
    let text = text.replace("[options.tiling]\nrule = \"flip1\"", "[options.sla]\nsupports = false");
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let small = shapes::cuboid(Vec3::new(0.0, 0.0, 0.0), Vec3::new(8.0, 6.0, 0.5));
    let report = dualtile_pipeline::run_mesh(
        &design(&text),
        &small,
        &inputs,
        out.path(),
        Control::new(&|_| {}, &Cancel::never()),
    )
    .unwrap();
    assert_eq!(report.artifacts, ["part.sl1", "part-preview.png", "report.json"]);
    let sla = report.sla.unwrap();
    assert!(sla.layers >= 10 && sla.resin_ml > 0.0, "{sla:?}");
    assert_eq!(sla.support_points, 0, "options.sla.supports = false reached the stage");
    let archive = std::fs::read(out.path().join("part.sl1")).unwrap();
    assert!(archive.starts_with(b"PK\x03\x04"), "a zip archive");
}

#[test]
fn a_laser_job_writes_the_cut_files_and_reports_two_pieces() {
    let profiles = ProfileSet::builtin().unwrap();
    let out = tempfile::tempdir().unwrap();
    let spec = design(
        r#"
kind = "design"
name = "camel dog sheet"
shapes = ["camel", "dog"]
profile = "generic-co2-40w"
material = "plywood-3mm"
[target]
kind = "laser"
size_mm = [300.0, 200.0]
[options.tiling]
rule = "flip1"
[options.pattern]
scale = 0.5
"#,
    );
    let stages = dualtile_pipeline::plan(&spec, &profiles).unwrap();
    assert_eq!(stages, [Stage::Tiling, Stage::Laser]);
    let inputs = Inputs { files: out.path(), profiles: &profiles };
    let report = dualtile_pipeline::run(&spec, &inputs, out.path(), Control::new(&|_| {}, &Cancel::never())).unwrap();
    for name in ["cut.svg", "cut.dxf", "laser.json", "preview.png", "report.json"] {
        assert!(report.artifacts.iter().any(|a| a == name), "{name} missing from {:?}", report.artifacts);
    }
    let laser = report.laser.as_ref().unwrap();
    assert_eq!(laser.pieces, 2, "{laser:?}");
    // The figures in report.json are the ones laser.json carries.
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("laser.json")).unwrap()).unwrap();
    assert_eq!(written["piece_count"], 2);
    let cut = written["total_cut_length_mm"].as_f64().unwrap();
    assert!((cut - laser.cut_length_mm).abs() < 1e-6 * cut.max(1.0), "{cut} vs {}", laser.cut_length_mm);
    let dxf = std::fs::read_to_string(out.path().join("cut.dxf")).unwrap();
    assert!(dxf.contains("AC1015") && dxf.contains("LWPOLYLINE"));
    no_partial_files(out.path());
    assert!(report.one_line().contains("2 pieces"), "{}", report.one_line());
}

#[test]
fn every_shipped_job_spec_validates() {
    let profiles = ProfileSet::builtin().unwrap();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../jobs");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let spec = design(&std::fs::read_to_string(&path).unwrap());
            dualtile_pipeline::validate(&spec, &profiles).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            seen += 1;
        }
    }
    assert!(seen >= 2, "jobs/ ships the camel/dog panel and sheet");
}
