//! The reader answers any input with lines or errors, never a panic; and
//! what the writer formats, the reader reads back to the same numbers.
use dualtile_gcode::{parse, parse_line, writer::number};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse(&text);
    }

    #[test]
    fn gcode_like_lines(line in "[GMTNXYZEFSP*;() .0-9a-z\\-]{0,40}") {
        let _ = parse_line(&line);
    }

    #[test]
    fn written_numbers_read_back(x in -1000.0f64..1000.0, e in -10.0f64..10.0) {
        let line = format!("G1 X{} E{}", number(x, 3), number(e, 5));
        let c = parse_line(&line).unwrap().command.unwrap();
        prop_assert!((c.get('X').unwrap() - x).abs() <= 0.0005 + 1e-12);
        prop_assert!((c.get('E').unwrap() - e).abs() <= 0.000_005 + 1e-12);
    }
}
