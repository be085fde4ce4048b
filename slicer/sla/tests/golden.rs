//! Golden files for the archive's two ini files (a 10 mm cube on a window of
//! the SL1S, fixed timestamp): any change to keys or formatting shows here.
use std::io::{Cursor, Read};

use dualtile_mesh::{Vec3, shapes};
use dualtile_profiles::{Material, ProfileSet};
use dualtile_sla::archive::{ArchiveMeta, write_sl1};
use dualtile_sla::{SlaOptions, plan, render};

#[test]
fn config_and_prusaslicer_ini_of_a_supported_cube() {
    let set = ProfileSet::builtin().unwrap();
    let mut printer = set.sla_printer("prusa-sl1s").unwrap().clone();
    printer.display.pixels_x = 400;
    printer.display.pixels_y = 480;
    printer.display.width_mm = 20.4;
    printer.display.height_mm = 24.48;
    let Material::Resin(resin) = set.material("standard-resin").unwrap().profile.clone() else { panic!() };
    let cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(6.0));
    let planned = plan(&cube, &printer, &SlaOptions::default()).unwrap();
    let layers = render(&planned).unwrap();
    let mut out = Cursor::new(Vec::new());
    let meta = ArchiveMeta::new("cube", "prusa-sl1s", "standard-resin").with_timestamp("2026-12-12 at 17:00:00 UTC");
    write_sl1(&mut out, &planned, &layers, &printer, &resin, &meta).unwrap();
    let mut zip = zip::ZipArchive::new(Cursor::new(out.into_inner())).unwrap();
    let mut text = |name: &str| {
        let mut s = String::new();
        zip.by_name(name).unwrap().read_to_string(&mut s).unwrap();
        s
    };
    insta::assert_snapshot!("config_ini", text("config.ini"));
    insta::assert_snapshot!("prusaslicer_ini", text("prusaslicer.ini"));
}
