//! The dashboard's preview: the tiling and, for a panel, the pattern and
//! panel pictures, without the slicer; and the partner ranking.
use dualtile_pipeline::{Cancel, Control, Inputs, JobSpec, Progress, Stage};

fn spec(text: &str) -> dualtile_pipeline::DesignSpec {
    match dualtile_pipeline::spec::parse(text).unwrap() {
        JobSpec::Design(d) => d,
        JobSpec::Print(_) => panic!("not a design"),
    }
}

#[test]
fn a_panel_preview_draws_the_tiling_and_the_panel_and_slices_nothing() {
    let spec = spec(
        r#"{"kind": "design", "name": "p", "shapes": ["camel", "dog"], "profile": "prusa-mk3s", "material": "pla",
            "print": true, "target": {"kind": "panel", "size_mm": [150, 100]}, "options": {"pattern": {"scale": 0.5}}}"#,
    );
    let profiles = dualtile_profiles::ProfileSet::builtin().unwrap();
    let files = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let stages = std::sync::Mutex::new(Vec::new());
    let progress = |p: Progress| stages.lock().unwrap().push(p.stage);
    let cancel = Cancel::new();
    let inputs = Inputs { files: files.path(), profiles: &profiles };
    let report =
        dualtile_pipeline::preview::preview(&spec, &inputs, out.path(), Control::new(&progress, &cancel)).unwrap();
    for name in ["tiling.png", "panel.png"] {
        assert!(report.artifacts.iter().any(|a| a == name), "{name} missing: {:?}", report.artifacts);
        let bytes = std::fs::read(out.path().join(name)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{name} is not a PNG");
    }
    assert!(!out.path().join("print.gcode").exists(), "a preview sliced the panel");
    assert!(report.print.is_none());
    let t = report.tiling.unwrap();
    assert!((t.primary.as_str(), t.secondary.as_str()) == ("camel", "dog"));
    assert!(t.fidelity_solid.is_finite() && t.fidelity_hollow.is_finite());
    let seen = stages.into_inner().unwrap();
    assert!(!seen.contains(&Stage::Slice) && seen.contains(&Stage::Panel), "{seen:?}");
}

#[test]
fn a_preview_refuses_a_bad_spec_with_its_field() {
    let spec = spec(
        r#"{"kind": "design", "name": "p", "shapes": ["camel", "dog"], "profile": "generic-co2-40w", "material": "pla",
            "target": {"kind": "panel"}}"#,
    );
    let profiles = dualtile_profiles::ProfileSet::builtin().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cancel = Cancel::new();
    let quiet = |_: Progress| {};
    let inputs = Inputs { files: dir.path(), profiles: &profiles };
    let err =
        dualtile_pipeline::preview::preview(&spec, &inputs, dir.path(), Control::new(&quiet, &cancel)).unwrap_err();
    let dualtile_pipeline::PipelineError::Spec(errors) = err else { panic!("{err}") };
    assert_eq!(errors.0[0].field, "profile", "{errors}");
}

#[test]
fn every_library_shape_has_an_outline_for_its_thumbnail() {
    let outlines = dualtile_pipeline::preview::library_outlines();
    assert_eq!(outlines.len(), dualtile_tiling::library::names().len());
    assert!(outlines.iter().all(|o| o.points.len() >= 3));
}
