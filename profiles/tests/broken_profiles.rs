//! Every kind of broken profile gets a message naming its file and field.
use dualtile_profiles::{ProfileSet, Source};

const MK3S: &str = include_str!("../printers/prusa-mk3s.toml");

/// Loads `text` as `profiles/printers/x.toml` and returns the error lines.
fn errors_of(sources: &[(&str, &str)]) -> Vec<String> {
    let sources: Vec<Source> = sources.iter().map(|(path, text)| Source::new(*path, *text)).collect();
    match ProfileSet::from_sources(&sources) {
        Ok(_) => panic!("profiles loaded although broken"),
        Err(errors) => errors.0.iter().map(ToString::to_string).collect(),
    }
}

fn single_error(text: &str) -> String {
    let errors = errors_of(&[("profiles/printers/x.toml", text)]);
    assert_eq!(errors.len(), 1, "expected one error, got {errors:#?}");
    errors.into_iter().next().unwrap()
}

fn edit(from: &str, to: &str) -> String {
    assert!(MK3S.contains(from), "fixture does not contain {from:?}");
    MK3S.replacen(from, to, 1)
}

#[test]
fn shipped_profiles_load() {
    let set = ProfileSet::builtin().expect("shipped profiles are valid");
    assert!(set.fdm_printer("prusa-mk3s").is_ok());
    assert!(set.fdm_printer("creality-ender3").is_ok());
    assert!(set.sla_printer("prusa-sl1s").is_ok());
    assert!(set.laser_cutter("generic-co2-40w").is_ok());
    for material in ["pla", "petg", "standard-resin", "plywood-3mm", "acrylic-3mm"] {
        assert!(set.material(material).is_ok(), "{material} missing");
    }
    let pla = set.material("pla").unwrap().profile.mechanical().unwrap().clone();
    assert_eq!(pla.yield_strength_mpa, 20.0);
}

#[test]
fn the_unmodified_fixture_is_valid() {
    let sources = [Source::new("profiles/printers/x.toml", MK3S)];
    ProfileSet::from_sources(&sources).expect("fixture is a valid profile");
}

#[test]
fn negative_value_names_file_field_and_value() {
    let message = single_error(&edit("nozzle_diameter_mm = 0.4", "nozzle_diameter_mm = -0.4"));
    assert_eq!(message, "profiles/printers/x.toml: extruder.nozzle_diameter_mm: must be > 0, got -0.4");
}

#[test]
fn out_of_range_value_gives_the_range() {
    let message = single_error(&edit("infill_density_percent = 15.0", "infill_density_percent = 150.0"));
    assert_eq!(message, "profiles/printers/x.toml: print.infill_density_percent: must be between 0 and 100, got 150");
}

#[test]
fn unknown_key_is_refused_with_the_known_ones() {
    let message = single_error(&edit("heated = true", "heated = true\ncolour = \"red\""));
    assert!(message.starts_with("profiles/printers/x.toml: bed.colour: unknown field; expected one of: "), "{message}");
    assert!(message.contains("size_x_mm"), "{message}");
}

#[test]
fn field_in_another_unit_points_at_ours() {
    let message = single_error(&edit("nozzle_diameter_mm = 0.4", "nozzle_diameter_in = 0.016"));
    assert_eq!(
        message,
        "profiles/printers/x.toml: extruder.nozzle_diameter_in: unknown field; did you mean `nozzle_diameter_mm`? \
         (the unit is part of the field name: mm)"
    );
}

#[test]
fn unit_written_into_the_value_is_refused() {
    let message = single_error(&edit("nozzle_diameter_mm = 0.4", "nozzle_diameter_mm = \"0.4 mm\""));
    assert!(
        message.starts_with(
            "profiles/printers/x.toml: extruder.nozzle_diameter_mm: expected a plain number in mm (the unit is in the field name), got string"
        ),
        "{message}"
    );
}

#[test]
fn missing_field_is_named() {
    let message = single_error(&edit("baud_rate = 115200\n", ""));
    assert_eq!(message, "profiles/printers/x.toml: firmware.baud_rate: missing: this field is required");
}

#[test]
fn missing_kind_is_named() {
    let message = single_error(&edit("kind = \"fdm\"\n", ""));
    assert!(message.starts_with("profiles/printers/x.toml: kind: missing"), "{message}");
}

#[test]
fn unknown_kind_lists_the_kinds() {
    let message = single_error(&edit("kind = \"fdm\"", "kind = \"cnc\""));
    assert!(message.contains("kind: unknown kind `cnc`; expected one of: fdm, sla, laser"), "{message}");
}

#[test]
fn bad_inherits_names_the_missing_parent() {
    let message = single_error("inherits = \"no-such-printer\"\n[extruder]\nnozzle_diameter_mm = 0.6\n");
    assert!(
        message.starts_with("profiles/printers/x.toml: inherits: no profile named `no-such-printer` to inherit from"),
        "{message}"
    );
}

#[test]
fn inherits_cycle_is_reported_once_with_the_chain() {
    let errors = errors_of(&[
        ("profiles/printers/a.toml", "inherits = \"b\"\n"),
        ("profiles/printers/b.toml", "inherits = \"c\"\n"),
        ("profiles/printers/c.toml", "inherits = \"a\"\n"),
    ]);
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert!(errors[0].contains(": inherits: inheritance cycle: "), "{}", errors[0]);
    for name in ["a", "b", "c"] {
        assert!(errors[0].contains(name), "{}", errors[0]);
    }
}

#[test]
fn self_inheritance_is_a_cycle() {
    let message = single_error("inherits = \"x\"\n");
    assert_eq!(message, "profiles/printers/x.toml: inherits: inheritance cycle: x -> x");
}

#[test]
fn variant_overrides_only_what_it_says() {
    let variant = "inherits = \"base\"\ndisplay_name = \"Variant\"\n[extruder]\nnozzle_diameter_mm = 0.6\nextrusion_width_mm = 0.68\n";
    let sources = [Source::new("printers/base.toml", MK3S), Source::new("printers/variant.toml", variant)];
    let set = ProfileSet::from_sources(&sources).unwrap();
    let base = set.fdm_printer("base").unwrap();
    let variant = set.fdm_printer("variant").unwrap();
    assert_eq!(variant.extruder.nozzle_diameter_mm, 0.6);
    assert_eq!(variant.display_name, "Variant");
    assert_eq!(variant.bed, base.bed);
    assert_eq!(base.extruder.nozzle_diameter_mm, 0.4);
}

#[test]
fn inherited_bad_value_blames_the_file_that_set_it() {
    let broken_base = edit("max_height_mm = 210.0", "max_height_mm = -5.0");
    let errors = errors_of(&[
        ("printers/base.toml", &broken_base),
        ("printers/variant.toml", "inherits = \"base\"\n[extruder]\nnozzle_diameter_mm = 0.4\n"),
    ]);
    assert!(!errors.is_empty());
    for error in &errors {
        assert!(error.starts_with("printers/base.toml: bed.max_height_mm: must be > 0"), "{error}");
    }
}

#[test]
fn a_value_set_by_the_variant_blames_the_variant() {
    let errors = errors_of(&[
        ("printers/base.toml", MK3S),
        ("printers/variant.toml", "inherits = \"base\"\n[bed]\nsize_x_mm = 0.0\n"),
    ]);
    assert_eq!(errors, vec!["printers/variant.toml: bed.size_x_mm: must be > 0, got 0".to_owned()]);
}

#[test]
fn invalid_toml_gives_the_line() {
    let message = single_error(&edit("heated = true", "heated = = true"));
    assert!(message.starts_with("profiles/printers/x.toml: not valid TOML (line "), "{message}");
}

#[test]
fn unknown_gcode_placeholder_is_refused() {
    let message = single_error(&edit("M190 S{first_layer_bed_temperature_c}", "M190 S{bed_temp}"));
    assert!(
        message.starts_with("profiles/printers/x.toml: gcode.start: unknown placeholder `{bed_temp}`"),
        "{message}"
    );
}

#[test]
fn cancel_gcode_must_turn_the_heaters_off() {
    let text = MK3S.replacen("M104 S0 ; nozzle heater off\nM140 S0 ; bed heater off\nM107 ; fan off\nG91", "G91", 1);
    let message = single_error(&text);
    assert!(message.starts_with("profiles/printers/x.toml: gcode.cancel: must turn the heaters off"), "{message}");
}

#[test]
fn several_problems_are_all_reported() {
    let text = edit("nozzle_diameter_mm = 0.4", "nozzle_diameter_mm = -0.4").replacen(
        "travel_mm_s = 180.0",
        "travel_mm_s = 0.0",
        1,
    );
    let errors = errors_of(&[("profiles/printers/x.toml", &text)]);
    assert_eq!(errors.len(), 2, "{errors:#?}");
}

#[test]
fn laser_material_must_exist_as_a_sheet() {
    let laser = include_str!("../printers/generic-co2-40w.toml");
    let errors = errors_of(&[
        ("printers/laser.toml", laser),
        ("materials/plywood-3mm.toml", include_str!("../materials/plywood-3mm.toml")),
        ("materials/acrylic-3mm.toml", include_str!("../materials/pla.toml")),
    ]);
    assert_eq!(
        errors,
        vec!["printers/laser.toml: materials.acrylic-3mm: `acrylic-3mm` is a filament profile, not a sheet".to_owned()]
    );
}

#[test]
fn duplicate_names_are_refused() {
    let errors = errors_of(&[("a/x.toml", MK3S), ("b/x.toml", MK3S)]);
    assert_eq!(errors.len(), 1);
    assert!(errors[0].starts_with("b/x.toml: profile name `x` is already used by a/x.toml"), "{}", errors[0]);
}

#[test]
fn lookups_say_what_exists() {
    let set = ProfileSet::builtin().unwrap();
    let error = set.fdm_printer("prusa-sl1s").unwrap_err().to_string();
    assert!(error.contains("no fdm profile named `prusa-sl1s`"), "{error}");
    assert!(error.contains("prusa-mk3s"), "{error}");
}

#[test]
fn a_user_folder_replaces_shipped_profiles_and_may_inherit_from_them() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("my-mk3s.toml"),
        "inherits = \"prusa-mk3s\"\n[print]\ninfill_density_percent = 40.0\n",
    )
    .unwrap();
    let set = ProfileSet::load_over_builtin(dir.path()).unwrap();
    assert_eq!(set.fdm_printer("my-mk3s").unwrap().print.infill_density_percent, 40.0);
    assert!(set.fdm_printer("creality-ender3").is_ok());
}
