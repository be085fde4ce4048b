//! Readers must answer arbitrary bytes with a value or an error, never a panic.
use dualtile_mesh::{Format, Mesh};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn any_bytes_in_any_format(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        for format in [Format::Stl, Format::Obj, Format::ThreeMf] {
            let _ = Mesh::parse(format, &bytes);
        }
    }

    #[test]
    fn stl_like_text(lines in proptest::collection::vec(
        prop_oneof![
            Just("solid x".to_owned()), Just("facet normal 0 0 1".to_owned()), Just("outer loop".to_owned()),
            Just("endloop".to_owned()), Just("endfacet".to_owned()), Just("endsolid".to_owned()),
            (any::<f32>(), any::<f32>(), any::<f32>()).prop_map(|(a, b, c)| format!("vertex {a} {b} {c}")),
            "[ -~]{0,20}",
        ], 0..40)) {
        let _ = Mesh::parse(Format::Stl, lines.join("\n").as_bytes());
    }

    #[test]
    fn obj_like_text(lines in proptest::collection::vec(
        prop_oneof![
            (any::<f32>(), any::<f32>(), any::<f32>()).prop_map(|(a, b, c)| format!("v {a} {b} {c}")),
            (any::<i32>(), any::<i32>(), any::<i32>()).prop_map(|(a, b, c)| format!("f {a} {b} {c}")),
            (0i32..6, 0i32..6, 0i32..6, 0i32..6).prop_map(|(a, b, c, d)| format!("f {a}/1 {b}//2 {c} {d}")),
            "[ -~]{0,20}",
        ], 0..40)) {
        let _ = Mesh::parse(Format::Obj, lines.join("\n").as_bytes());
    }

    #[test]
    fn corrupted_binary_stl_and_3mf(flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..20), cut in any::<usize>()) {
        let mesh = Mesh::new(
            vec![glam::DVec3::ZERO, glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        ).unwrap();
        for (format, mut bytes) in [(Format::Stl, mesh.to_binary_stl()), (Format::ThreeMf, mesh.to_3mf())] {
            for &(at, value) in &flips {
                let n = bytes.len();
                bytes[at % n] = value;
            }
            let cut = cut % (bytes.len() + 1);
            let _ = Mesh::parse(format, &bytes[..cut]);
            let _ = Mesh::parse(format, &bytes);
        }
    }
}
