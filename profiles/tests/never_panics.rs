//! The profile loader is a parser of user files: arbitrary input must give
//! errors, never a panic.
use dualtile_profiles::{ProfileSet, Source};
use proptest::prelude::*;

const MK3S: &str = include_str!("../printers/prusa-mk3s.toml");

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_text_is_an_error_or_a_profile(text in "\\PC{0,400}") {
        let _ = ProfileSet::from_sources(&[Source::new("printers/x.toml", text)]);
    }

    #[test]
    fn damaged_real_profiles_never_panic(cut in 0usize..MK3S.len(), junk in "[ -~\n]{0,20}") {
        // Splice junk into a real profile at a random byte (on a char boundary).
        let cut = (0..=cut).rev().find(|i| MK3S.is_char_boundary(*i)).unwrap_or(0);
        let text = format!("{}{junk}{}", &MK3S[..cut], &MK3S[cut..]);
        let result = ProfileSet::from_sources(&[Source::new("printers/x.toml", text)]);
        if let Err(errors) = result {
            prop_assert!(!errors.0.is_empty());
            for error in errors.0 {
                prop_assert!(error.to_string().starts_with("printers/x.toml: "));
            }
        }
    }

    #[test]
    fn any_number_in_any_field_is_checked_not_trusted(value in prop::num::f64::ANY) {
        let line = format!("nozzle_diameter_mm = {value:?}");
        let text = MK3S.replacen("nozzle_diameter_mm = 0.4", &line, 1);
        let result = ProfileSet::from_sources(&[Source::new("printers/x.toml", text)]);
        let valid = value.is_finite() && (0.05..=3.0).contains(&value) && value >= 0.2 / 0.8;
        prop_assert_eq!(result.is_ok(), valid && (0.6 * value..=2.5 * value).contains(&0.45), "{}", value);
    }
}
