//! Every command the writer emits is one Klipper accepts, so a file made for
//! a Marlin printer also prints on a Klipper one. The accepted set is
//! Klipper's documented standard G-code (`docs/G-Codes.md`, "G-Code
//! commands") plus `M73`/`M117` from its `display_status` module; Klipper
//! answers anything else with `Unknown command` and skips it, and aborts the
//! print on a parameter that does not parse as a number.
use std::collections::{BTreeMap, BTreeSet};

use dualtile_gcode::{WriterOptions, write};
use dualtile_geom::Point;
use dualtile_profiles::{Material, Printer, ProfileSet};
use dualtile_slice::plan::{LayerPlan, MovePlan, Role, Step};

/// Klipper's standard commands and the parameters its handlers read.
/// `M73 R` (Marlin's remaining minutes) is not read by Klipper's handler,
/// which takes `P` and ignores the rest: accepted, not acted on.
const KLIPPER: &[(&str, &str)] = &[
    ("G0", "XYZEF"),
    ("G1", "XYZEF"),
    ("G4", "P"),
    ("G28", "XYZ"),
    ("M18", ""),
    ("M84", ""),
    ("M400", ""),
    ("M82", ""),
    ("M83", ""),
    ("G90", ""),
    ("G91", ""),
    ("G92", "XYZE"),
    ("M220", "S"),
    ("M221", "S"),
    ("M204", "SPT"),
    ("M105", ""),
    ("M104", "TS"),
    ("M109", "TS"),
    ("M140", "S"),
    ("M190", "S"),
    ("M106", "S"),
    ("M107", ""),
    ("M112", ""),
    ("M114", ""),
    ("M115", ""),
    ("M73", "PR"),
];

/// A plan with every kind of step: fans off, partial and full, travels with
/// and without retraction, extrusions of several roles and speeds.
fn plan(layers: usize) -> MovePlan {
    let layers = (0..layers)
        .map(|index| {
            let z = 0.2 * (index + 1) as f64;
            let o = index as f64 * 0.37;
            LayerPlan {
                index,
                z_mm: z,
                height_mm: 0.2,
                steps: vec![
                    Step::Fan { percent: [0.0, 35.5, 100.0][index % 3] },
                    Step::Travel { to: Point::new(10.0 + o, 10.0), retract: true },
                    Step::Extrude {
                        path: vec![
                            Point::new(10.0 + o, 10.0),
                            Point::new(30.0, 10.0 + o),
                            Point::new(30.0, 30.0),
                            Point::new(10.0 + o, 10.0),
                        ],
                        role: Role::ExternalPerimeter,
                        width_mm: 0.45,
                        speed_mm_s: 25.0,
                    },
                    Step::Travel { to: Point::new(12.0, 12.5), retract: false },
                    Step::Extrude {
                        path: vec![Point::new(12.0, 12.5), Point::new(28.123_456, 27.5)],
                        role: Role::SolidInfill,
                        width_mm: 0.5,
                        speed_mm_s: 80.0,
                    },
                ],
            }
        })
        .collect();
    MovePlan { layers }
}

/// Command word -> parameter letters seen, over the file's commands.
fn commands(text: &str) -> BTreeMap<String, BTreeSet<char>> {
    let mut seen: BTreeMap<String, BTreeSet<char>> = BTreeMap::new();
    for line in text.lines() {
        let command = dualtile_gcode::command_text(line).unwrap_or("");
        let mut words = command.split_whitespace();
        let Some(word) = words.next() else { continue };
        let params = seen.entry(word.to_ascii_uppercase()).or_default();
        for param in words {
            let (letter, value) = param.split_at(1);
            let letter = letter.chars().next().unwrap().to_ascii_uppercase();
            params.insert(letter);
            // A bare letter is a flag (`G28 X`); a value must be a number Klipper's float() reads.
            assert!(
                value.is_empty() || value.parse::<f64>().is_ok_and(f64::is_finite),
                "`{command}`: `{param}` does not parse as a number, which Klipper refuses"
            );
        }
    }
    seen
}

fn rejected(seen: &BTreeMap<String, BTreeSet<char>>) -> Vec<String> {
    let accepted: BTreeMap<&str, &str> = KLIPPER.iter().copied().collect();
    let mut bad = Vec::new();
    for (word, params) in seen {
        match accepted.get(word.as_str()) {
            None => bad.push(format!("{word} (not a Klipper command)")),
            Some(letters) => {
                for p in params.iter().filter(|p| !letters.contains(**p)) {
                    bad.push(format!("{word} {p}… (a parameter Klipper does not read)"));
                }
            }
        }
    }
    bad
}

#[test]
fn the_writers_own_commands_are_all_in_klippers_set_for_every_profile() {
    let set = ProfileSet::builtin().unwrap();
    let Material::Filament(pla) = &set.material("pla").unwrap().profile else { panic!("pla") };
    let mut checked = 0;
    for named in set.printers() {
        let Printer::Fdm(printer) = &named.profile else { continue };
        for relative_e in [true, false] {
            let mut printer = printer.clone();
            // Only what the writer itself adds: the start and end templates are the profile's.
            printer.gcode.start = String::new();
            printer.gcode.end = String::new();
            printer.gcode.relative_e = relative_e;
            let gcode = write(&plan(7), &printer, pla, &WriterOptions::default()).unwrap();
            let seen = commands(&gcode.text);
            assert!(seen.contains_key("G1") && seen.contains_key("M73") && seen.contains_key("M106"), "{seen:?}");
            assert_eq!(rejected(&seen), Vec::<String>::new(), "{}", named.name);
            checked += 1;
        }
    }
    assert!(checked >= 4, "too few FDM profiles checked: {checked}");
}

#[test]
fn a_generic_marlin_profile_makes_files_klipper_takes_whole() {
    let set = ProfileSet::builtin().unwrap();
    let Material::Filament(pla) = &set.material("pla").unwrap().profile else { panic!("pla") };
    let printer = set.fdm_printer("creality-ender3").unwrap();
    let gcode = write(&plan(3), printer, pla, &WriterOptions::default()).unwrap();
    let seen = commands(&gcode.text);
    for word in ["G28", "M190", "M109", "M84"] {
        assert!(seen.contains_key(word), "{word} missing from {seen:?}");
    }
    // `M84 X Y E` keeps Z powered on Marlin; Klipper reads no axes and turns all off. Accepted either way.
    let mut seen = seen;
    seen.entry("M84".into()).or_default().retain(|p| !"XYE".contains(*p));
    assert_eq!(rejected(&seen), Vec::<String>::new());
}

#[test]
fn the_check_itself_refuses_what_klipper_refuses() {
    let seen = commands("G1 X1 F600\nG80 ; mesh levelling\nM106 P1 S255\nG29.1\n");
    let bad = rejected(&seen);
    assert!(bad.iter().any(|b| b.starts_with("G80 ")), "{bad:?}");
    assert!(bad.iter().any(|b| b.starts_with("G29.1 ")), "{bad:?}");
    assert!(bad.iter().any(|b| b.starts_with("M106 P")), "{bad:?}");
    assert!(!bad.iter().any(|b| b.starts_with("G1 ")), "{bad:?}");
    let unparsable = std::panic::catch_unwind(|| commands("G1 X1.2.3\n"));
    assert!(unparsable.is_err(), "a parameter that is not a number is caught");
}
