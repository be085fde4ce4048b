//! Bad requests get a typed error that says what is wrong.
mod common;

use dualtile_laser::{LaserError, LaserOptions};

#[test]
fn sheet_too_small_for_one_period() {
    let t = common::tiling("camel-dog");
    let err = common::plan(&t, "plywood-3mm", &LaserOptions::default().with_sheet(60.0, 40.0)).unwrap_err();
    assert!(matches!(err, LaserError::SheetTooSmall { .. }), "{err}");
    assert!(err.to_string().contains("too small for one period"), "{err}");
}

#[test]
fn unknown_material() {
    let t = common::tiling("camel-dog");
    let set = dualtile_profiles::ProfileSet::builtin().unwrap();
    let cutter = set.laser_cutter(common::CUTTER).unwrap();
    let dualtile_profiles::Material::Sheet(sheet) = &set.material("plywood-3mm").unwrap().profile else { panic!() };
    let err = dualtile_laser::LaserJob::plan(&t, cutter, "balsa-1mm", sheet, &LaserOptions::default()).unwrap_err();
    let LaserError::UnknownMaterial { material, available } = &err else { panic!("{err}") };
    assert_eq!(material, "balsa-1mm");
    assert!(available.contains(&"plywood-3mm".to_owned()));
    assert!(err.to_string().contains("acrylic-3mm"), "{err}");
}

#[test]
fn kerf_not_below_bridge_width() {
    let t = common::tiling("camel-dog");
    // Plywood's minimum bridge is 2 mm.
    let err =
        common::plan(&t, "plywood-3mm", &LaserOptions::default().with_scale(0.5).with_kerf(Some(2.0))).unwrap_err();
    assert_eq!(err, LaserError::KerfTooWide { kerf: 2.0, bridge: 2.0 });
    let err =
        common::plan(&t, "plywood-3mm", &LaserOptions::default().with_scale(0.5).with_kerf(Some(-0.1))).unwrap_err();
    assert!(matches!(err, LaserError::BadOption { field: "kerf", .. }), "{err}");
}

#[test]
fn bridge_below_material_minimum_and_sheet_beyond_bed() {
    let t = common::tiling("camel-dog");
    let opts = LaserOptions::default().with_scale(0.5).with_bridge_width(Some(1.0));
    let err = common::plan(&t, "plywood-3mm", &opts).unwrap_err();
    assert_eq!(err, LaserError::BridgeBelowMaterialMinimum { bridge: 1.0, min: 2.0 });
    let err = common::plan(&t, "plywood-3mm", &LaserOptions::default().with_sheet(400.0, 200.0)).unwrap_err();
    assert!(matches!(err, LaserError::SheetLargerThanBed { .. }), "{err}");
}
