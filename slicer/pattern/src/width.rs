//! How wide a connector must be on a given machine.
use dualtile_profiles::{Material, Printer};

/// The narrowest connector a machine makes reliably, from its profile:
///
/// * FDM: two extrusion widths, so a connector is at least two perimeters;
/// * SLA: the printer's own minimum feature;
/// * laser: the sheet material's minimum bridge width, when a sheet is given.
///
/// Never below the profile's `[fabrication] connector_width_mm` and
/// `min_feature_mm`, which the profile author may have set higher on purpose.
pub fn connector_width_for(printer: &Printer, material: Option<&Material>) -> f64 {
    let fabrication = printer.fabrication();
    let own = fabrication.connector_width_mm.max(fabrication.min_feature_mm);
    let machine = match printer {
        Printer::Fdm(fdm) => 2.0 * fdm.extruder.extrusion_width_mm,
        Printer::Sla(_) => fabrication.min_feature_mm,
        Printer::Laser(_) => match material {
            Some(Material::Sheet(sheet)) => sheet.min_bridge_width_mm,
            _ => fabrication.min_feature_mm,
        },
    };
    own.max(machine)
}

#[cfg(test)]
mod tests {
    use dualtile_profiles::ProfileSet;

    use super::*;

    #[test]
    fn each_kind_of_machine_takes_its_own_minimum() {
        let set = ProfileSet::builtin().unwrap();
        let printer = |name: &str| set.printer(name).unwrap().profile.clone();
        let material = |name: &str| set.material(name).unwrap().profile.clone();

        let mk3s = printer("prusa-mk3s");
        let Printer::Fdm(fdm) = &mk3s else { panic!("prusa-mk3s is FDM") };
        let w = connector_width_for(&mk3s, None);
        assert!(w >= 2.0 * fdm.extruder.extrusion_width_mm - 1e-12);
        assert!(w >= fdm.fabrication.connector_width_mm);

        let sl1s = printer("prusa-sl1s");
        assert_eq!(connector_width_for(&sl1s, None), sl1s.fabrication().connector_width_mm.max(0.4));

        let laser = printer("generic-co2-40w");
        let plywood = material("plywood-3mm");
        let Material::Sheet(sheet) = &plywood else { panic!("plywood is a sheet") };
        let on_plywood = connector_width_for(&laser, Some(&plywood));
        assert!(on_plywood >= sheet.min_bridge_width_mm);
        // A wider bridge requirement than the profile's own connector wins.
        let mut thick = sheet.clone();
        thick.min_bridge_width_mm = 4.5;
        assert_eq!(connector_width_for(&laser, Some(&Material::Sheet(thick))), 4.5);
    }
}
