//! Shared fixtures: shipped profiles and tilings made by `dualtile tile`.
//! To remake them after a change to the tiling search, for each pair `P-S` of [`PAIRS`]:
//! `dualtile tile --primary P --secondary S --out DIR` and copy `DIR/tiling.json` to `tests/fixtures/P-S.json`.
#![allow(dead_code)]
use std::path::PathBuf;

use dualtile_laser::{LaserJob, LaserOptions};
use dualtile_profiles::{Material, ProfileSet};
use dualtile_tiling::Tiling;

pub const CUTTER: &str = "generic-co2-40w";
pub const PAIRS: [&str; 6] = ["camel-dog", "fish-bird", "cat-bear", "swan-lily", "heart-apple", "duck-frog"];

pub fn tiling(name: &str) -> Tiling {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(format!("{name}.json"));
    Tiling::read(&path).expect("fixture tiling reads")
}

pub fn plan(tiling: &Tiling, material: &str, options: &LaserOptions) -> Result<LaserJob, dualtile_laser::LaserError> {
    let set = ProfileSet::builtin().expect("shipped profiles load");
    let cutter = set.laser_cutter(CUTTER).expect("shipped cutter");
    let Material::Sheet(sheet) = &set.material(material).expect("shipped material").profile else {
        panic!("{material} is not a sheet");
    };
    LaserJob::plan(tiling, cutter, material, sheet, options)
}

pub mod raster;

use dualtile_geom::{DAffine2, Point, Polygon};
use dualtile_tiling::TileKind;

/// laser.json's placement as an affine map.
pub fn placement(report: &serde_json::Value) -> DAffine2 {
    let m = &report["placement"];
    let g = |r: usize, c: usize| m[r][c].as_f64().unwrap();
    DAffine2::from_cols_array(&[g(0, 0), g(1, 0), g(0, 1), g(1, 1), g(0, 2), g(1, 2)])
}

/// Every tile of the tiling placed on the sheet, with the tiling vertices.
pub fn placed_tiles(tiling: &Tiling, placement: DAffine2, w: f64, h: f64) -> (Vec<(TileKind, Polygon)>, Vec<Point>) {
    let [a, b] = tiling.lattice();
    let mut tiles = Vec::new();
    let mut vertices = Vec::new();
    let sheet = dualtile_geom::BoundingBox { min: Point::ZERO, max: Point::new(w, h) };
    for i in -40..=40 {
        for j in -40..=40 {
            let offset = a * f64::from(i) + b * f64::from(j);
            for (kind, poly) in tiling.period_polygons() {
                let placed = poly.translated(offset).transformed(placement);
                if placed.bbox().overlaps(&sheet) {
                    tiles.push((kind, placed));
                }
            }
            for &[x, y] in &tiling.tiling_vertices {
                let v = placement.transform_point2(Point::new(x, y) + offset);
                if sheet.contains(v) && !vertices.iter().any(|u: &Point| u.distance(v) < 1e-3) {
                    vertices.push(v);
                }
            }
        }
    }
    (tiles, vertices)
}
