//! Job specs, checked completely. The spec's types, its decoding and the
//! checks that need no stage live in `dualtile-spec` (so the job queue does
//! not compile the geometry stack) and are re-exported here; this module
//! adds what only the stages can judge: library shape names, a primitive's
//! text, the stages' own options, FEM supports and loads, and the names of
//! the files a job writes. The checks at submission (the daemon) and at run
//! time (`dualtile run`) are this same code.
pub use dualtile_spec::*;

/// Decode and check a spec completely (every field and stage option, but
/// not the profiles: see [`crate::validate`]); every problem is reported at
/// once. TOML or JSON as [`JobSpec::decode`] tells them apart.
pub fn parse(text: &str) -> Result<JobSpec, SpecErrors> {
    checked(JobSpec::decode(text)?)
}

/// [`parse`] of a decoded JSON value.
pub fn from_value(value: serde_json::Value) -> Result<JobSpec, SpecErrors> {
    checked(JobSpec::decode_value(value)?)
}

/// The spec's own checks and the stages' checks together.
pub fn check(spec: &JobSpec) -> Result<(), SpecErrors> {
    let mut errors = spec.validate().err().map_or_else(Vec::new, |e| e.0);
    if let JobSpec::Design(d) = spec {
        check_stages(d, &mut errors);
    }
    if errors.is_empty() { Ok(()) } else { Err(SpecErrors(errors)) }
}

fn checked(spec: JobSpec) -> Result<JobSpec, SpecErrors> {
    check(&spec)?;
    Ok(spec)
}

/// What the stages check of a design spec, appended to `errors`.
pub fn check_stages(spec: &DesignSpec, errors: &mut Vec<FieldError>) {
    let library = dualtile_tiling::library::names();
    for (i, shape) in spec.shapes.iter().enumerate() {
        let field = format!("shapes[{i}]");
        if let Some(file) = shape.strip_prefix("file:") {
            if file_name_problem(file).is_none() && crate::RESERVED_NAMES.contains(&file) {
                errors.push(FieldError::new(field, format!("`{file}` is the name of a file the job writes")));
            }
        } else if is_valid_name(shape) && !library.contains(&shape.as_str()) {
            errors.push(FieldError::new(
                field,
                format!(
                    "no library shape `{shape}` (library: {}); an uploaded file is `file:NAME`",
                    library.join(", ")
                ),
            ));
        }
    }
    let target = &spec.target;
    if target.kind == TargetKind::Shell
        && target.model.is_none()
        && let Some(primitive) = &target.primitive
        && let Ok(text) = primitive.text()
        && let Err(e) = dualtile_shell::Primitive::parse(&text)
    {
        errors.push(FieldError::new("target.primitive", e.to_string()));
    }
    if matches!(target.kind, TargetKind::Panel | TargetKind::Laser)
        && let Some(n) = target.tiles
    {
        let max = dualtile_pattern::MAX_TILES;
        if n as usize > max {
            errors.push(FieldError::new("target.tiles", format!("must be 1 to {max}, got {n}")));
        }
    }
    if let Some(fem) = &spec.fem {
        for (i, text) in fem.fix.iter().enumerate() {
            if let Err(e) = dualtile_fem::Support::parse(text) {
                errors.push(FieldError::new(format!("fem.fix[{i}]"), e.to_string()));
            }
        }
        for (i, text) in fem.load.iter().enumerate() {
            if let Err(e) = dualtile_fem::Load::parse(text) {
                errors.push(FieldError::new(format!("fem.load[{i}]"), e.to_string()));
            }
        }
    }
    if let Err(mut e) = crate::options::StageOptions::from_spec(spec) {
        errors.append(&mut e.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAMEL_DOG: &str = r#"
kind = "design"
name = "camel and dog panel"
shapes = ["camel", "dog"]
profile = "prusa-mk3s"
material = "pla"
print = true
[target]
kind = "panel"
size_mm = [150.0, 150.0]
[options.tiling]
rule = "rotation"
"#;

    #[test]
    fn tile_counts_are_checked_and_exclude_a_scale() {
        let with = |extra: &str| CAMEL_DOG.replace("[target]\n", &format!("[target]\n{extra}\n"));
        let fields = |text: &str| -> Vec<(String, String)> {
            parse(text).map_or_else(|e| e.0.into_iter().map(|f| (f.field, f.message)).collect(), |_| vec![])
        };
        assert_eq!(fields(&with("tiles = 24")), vec![]);
        for bad in ["tiles = -3", "tiles = 0", "tiles = 20001", "tiles = \"many\""] {
            let errors = fields(&with(bad));
            assert_eq!(errors.len(), 1, "{bad}: {errors:?}");
            assert_eq!(errors[0].0, "target.tiles", "{bad}: {errors:?}");
        }
        let both = fields(&format!("{}\n[options.pattern]\nscale = 0.5\n", with("tiles = 24")));
        assert_eq!(both.len(), 1, "{both:?}");
        assert!(both[0].0 == "target.tiles" && both[0].1.contains("options.pattern.scale"), "{both:?}");
        let shell =
            fields(&CAMEL_DOG.replace("kind = \"panel\"", "kind = \"shell\"\nprimitive = \"sphere:100\"\ntiles = 5"));
        assert!(shell.iter().any(|(f, _)| f == "target.tiles"), "{shell:?}");
        let border = fields(&format!("{CAMEL_DOG}\n[options.pattern]\nborder_islands = \"sometimes\"\n"));
        assert_eq!(border.len(), 1, "{border:?}");
        assert_eq!(border[0].0, "options.pattern.border_islands");
    }

    #[test]
    fn the_stages_checks_come_on_top_of_the_spec_crates_and_all_at_once() {
        let text = r#"{"kind": "design", "name": "", "shapes": ["Camel", "unicorn"],
            "target": {"kind": "shell", "primitive": "cube:3"}, "profile": "prusa-mk3s", "material": "pla",
            "fem": {"fix": ["q<=2"], "load": ["gravity"]}}"#;
        let own: Vec<_> = JobSpec::parse(text).unwrap_err().0.into_iter().map(|e| e.field).collect();
        assert_eq!(own, ["name", "shapes[0]"], "the spec crate alone judges no library, primitive or support");
        let all: Vec<_> = parse(text).unwrap_err().0.into_iter().map(|e| e.field).collect();
        assert_eq!(all, ["name", "shapes[0]", "shapes[1]", "target.primitive", "fem.fix[0]"]);
        assert_eq!(from_value(serde_json::from_str(text).unwrap()).unwrap_err(), parse(text).unwrap_err());
    }
}
