//! Flattening the meshes the issue names: disks, a hemisphere, closed spheres, a cube, random blobs; isometric
//! sheets come out undistorted; bad topology is refused with the count found.
mod support;

use dualtile_mesh::{Mesh, Vec3, shapes};
use dualtile_param::{ParamError, ParamOptions, parametrise};
use proptest::prelude::*;
use support::*;

fn opts() -> ParamOptions {
    ParamOptions::default()
}

fn tutte_only() -> ParamOptions {
    let mut o = ParamOptions::default();
    o.arap_iterations = 0;
    o
}

#[test]
fn a_flat_patch_maps_to_itself() {
    let m = grid(12, 9, 60.0, 40.0, |x, y| Vec3::new(x, y, 0.0));
    let p = parametrise(&m, &opts()).unwrap();
    assert_valid(&m, &p);
    assert!(p.seam.is_empty());
    assert!(p.summary.angle_max_deg < 1e-3, "{:?}", p.summary);
    assert!((p.summary.area_ratio_min - 1.0).abs() < 1e-5 && (p.summary.area_ratio_max - 1.0).abs() < 1e-5);
    // Up to a rigid motion: every edge keeps its length.
    for t in &p.mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let l2 = (p.uv[a][0] - p.uv[b][0]).hypot(p.uv[a][1] - p.uv[b][1]);
            let l3 = p.mesh.vertices[a].distance(p.mesh.vertices[b]);
            assert!((l2 - l3).abs() < 1e-4 * l3, "{l2} vs {l3}");
        }
    }
}

#[test]
fn a_bent_sheet_unrolls_without_distortion() {
    let m = bent_sheet(20.0, 2.5, 50.0, 16);
    let p = parametrise(&m, &opts()).unwrap();
    assert_valid(&m, &p);
    assert!(p.summary.angle_max_deg < 0.05, "{:?}", p.summary);
    assert!(p.summary.area_ratio_min > 0.999 && p.summary.area_ratio_max < 1.001, "{:?}", p.summary);
}

#[test]
fn arap_lowers_angle_and_area_distortion_of_its_tutte_start() {
    let m = hemisphere(40.0, 12, 32);
    let start = parametrise(&m, &tutte_only()).unwrap();
    let p = parametrise(&m, &opts()).unwrap();
    assert_valid(&m, &start);
    assert_valid(&m, &p);
    assert!(p.summary.angle_mean_deg < start.summary.angle_mean_deg, "{:?} vs {:?}", p.summary, start.summary);
    assert!(p.summary.area_log_mean < start.summary.area_log_mean, "{:?} vs {:?}", p.summary, start.summary);
    assert!(p.summary.stretch_p95 < start.summary.stretch_p95);
}

#[test]
fn a_hemisphere_flattens_with_moderate_distortion() {
    let m = hemisphere(40.0, 12, 32);
    let p = parametrise(&m, &opts()).unwrap();
    assert_valid(&m, &p);
    // A hemisphere cannot flatten isometrically (Gauss), but ARAP keeps it within modest bounds.
    let s = p.summary;
    assert!(s.angle_mean_deg > 1.0 && s.angle_mean_deg < 20.0, "{s:?}");
    assert!(s.area_ratio_p05 > 0.5 && s.area_ratio_p95 < 2.0, "{s:?}");
    // The area-weighted mean of the area ratio is 1 by the scaling.
    let weighted: f64 = p
        .mesh
        .corners()
        .zip(&p.distortion)
        .map(|([a, b, c], d)| 0.5 * (b - a).cross(c - a).length() * d.area_ratio)
        .sum();
    assert!((weighted / m.surface_area() - 1.0).abs() < 1e-9);
}

#[test]
fn a_closed_icosphere_is_cut_at_the_bottom_and_flattened_bijectively() {
    let m = icosphere(50.0, 3);
    let p = parametrise(&m, &opts()).unwrap();
    assert_valid(&m, &p);
    assert!(!p.seam.is_empty());
    // The seam starts at the lowest vertex and stays in the lower part of the sphere on average.
    let lowest = (0..m.vertices.len()).min_by(|&a, &b| m.vertices[a].z.total_cmp(&m.vertices[b].z)).unwrap() as u32;
    assert!(p.seam.iter().any(|e| e.contains(&lowest)));
    // The seam is a tree (one more vertex than edges); cutting along it adds deg − 1 copies of each seam
    // vertex, so E − 1 vertices in all.
    let mut seam_vertices: Vec<u32> = p.seam.iter().flatten().copied().collect();
    seam_vertices.sort_unstable();
    seam_vertices.dedup();
    assert_eq!(seam_vertices.len(), p.seam.len() + 1);
    assert_eq!(p.mesh.vertices.len(), m.vertices.len() + p.seam.len() - 1);
    assert_eq!(p.boundary.len(), 2 * p.seam.len());
}

#[test]
fn a_uv_sphere_and_a_cube_flatten_bijectively() {
    let sphere = shapes::uv_sphere(Vec3::ZERO, 30.0, 16, 24);
    let p = parametrise(&sphere, &opts()).unwrap();
    assert_valid(&sphere, &p);
    let cube = subdivide(&shapes::cuboid(Vec3::ZERO, Vec3::splat(20.0)), 3);
    let p = parametrise(&cube, &opts()).unwrap();
    assert_valid(&cube, &p);
}

#[test]
fn the_seam_follows_the_given_direction() {
    let m = icosphere(50.0, 2);
    let mut o = opts();
    o.seam_direction = [1.0, 0.0, 0.0];
    let p = parametrise(&m, &o).unwrap();
    assert_valid(&m, &p);
    let far = (0..m.vertices.len()).max_by(|&a, &b| m.vertices[a].x.total_cmp(&m.vertices[b].x)).unwrap() as u32;
    assert!(p.seam.iter().any(|e| e.contains(&far)));
}

#[test]
fn a_torus_is_refused_naming_its_genus() {
    let err = parametrise(&torus(30.0, 10.0, 24, 12), &opts()).unwrap_err();
    assert_eq!(err, ParamError::Genus { genus: 1, boundaries: 0 });
    assert!(err.to_string().contains("genus 1"), "{err}");
}

#[test]
fn non_manifold_and_multi_boundary_and_split_meshes_are_refused() {
    // Three triangles on one edge.
    let fan = Mesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(0.0, -1.0, 0.0)],
        vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    )
    .unwrap();
    let err = parametrise(&fan, &opts()).unwrap_err();
    assert!(matches!(err, ParamError::NonManifoldEdges { count: 1 }), "{err}");
    // An open tube: two boundary loops.
    let tube = grid(16, 4, 1.0, 10.0, |x, y| {
        let a = x * std::f64::consts::TAU;
        Vec3::new(10.0 * a.cos(), 10.0 * a.sin(), y)
    });
    let mut tube = tube;
    tube.weld(1e-6);
    let err = parametrise(&tube, &opts()).unwrap_err();
    assert_eq!(err, ParamError::Boundaries { count: 2 });
    // Two separate squares.
    let a = grid(2, 2, 1.0, 1.0, |x, y| Vec3::new(x, y, 0.0));
    let b = a.translated(Vec3::new(5.0, 0.0, 0.0));
    let n = a.vertices.len() as u32;
    let two = Mesh::new(
        a.vertices.iter().chain(&b.vertices).copied().collect(),
        a.triangles.iter().copied().chain(b.triangles.iter().map(|t| t.map(|v| v + n))).collect(),
    )
    .unwrap();
    assert_eq!(parametrise(&two, &opts()).unwrap_err(), ParamError::Components { count: 2 });
    // Two squares touching at a corner: one part by vertices, but not a surface there.
    let c = grid(2, 2, 1.0, 1.0, |x, y| Vec3::new(x + 1.0, y + 1.0, 0.0));
    let mut touching = Mesh::new(
        a.vertices.iter().chain(&c.vertices).copied().collect(),
        a.triangles.iter().copied().chain(c.triangles.iter().map(|t| t.map(|v| v + n))).collect(),
    )
    .unwrap();
    touching.weld(0.0);
    let err = parametrise(&touching, &opts()).unwrap_err();
    assert_eq!(err, ParamError::NonManifoldVertices { count: 1 }, "{err}");
    // A degenerate triangle.
    let flat = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)], vec![[0, 1, 2]]).unwrap();
    assert!(matches!(parametrise(&flat, &opts()).unwrap_err(), ParamError::Degenerate { count: 1, first: 0, .. }));
    // Flipped winding on one triangle.
    let mut flipped = grid(3, 3, 1.0, 1.0, |x, y| Vec3::new(x, y, 0.0));
    flipped.triangles[4].swap(1, 2);
    assert!(matches!(parametrise(&flipped, &opts()).unwrap_err(), ParamError::Misoriented { .. }));
    assert_eq!(parametrise(&Mesh::default(), &opts()).unwrap_err(), ParamError::Empty);
}

#[test]
fn the_preview_draws_every_triangle() {
    let m = hemisphere(40.0, 6, 16);
    let p = parametrise(&m, &opts()).unwrap();
    let svg = p.svg();
    assert!(svg.starts_with("<svg"));
    assert_eq!(svg.matches("<polygon").count(), m.triangles.len() + 1);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn random_blobs_flatten_bijectively(seed in any::<u64>()) {
        let m = blob(seed, 2);
        let p = parametrise(&m, &opts()).unwrap();
        assert_valid(&m, &p);
    }

    #[test]
    fn random_height_field_disks_flatten_bijectively(a in 0.0f64..8.0, k in 0.05f64..0.3, phase in 0.0f64..6.0) {
        let m = grid(14, 10, 70.0, 50.0, |x, y| Vec3::new(x, y, a * (k * x + phase).sin() * (k * y).cos()));
        let p = parametrise(&m, &opts()).unwrap();
        assert_valid(&m, &p);
    }
}

#[test]
fn a_sphere_seam_opens_it_with_bounded_distortion() {
    let m = icosphere(50.0, 3);
    let p = parametrise(&m, &opts()).unwrap();
    let s = p.summary;
    // A half meridian and its branches: a sphere can never flatten isometrically, but most of it stays within
    // a factor 2 of its length scale and a right angle within about 35°.
    assert!(s.angle_mean_deg < 30.0, "{s:?}");
    assert!(s.stretch_p95 < 2.5, "{s:?}");
    assert!(s.area_ratio_p05 > 0.4 && s.area_ratio_p95 < 2.5, "{s:?}");
}

/// Release-mode acceptance: a 20k-face sphere and finer random blobs stay bijective.
#[test]
#[ignore = "heavy: run with --release --ignored"]
fn heavy_fine_spheres_and_blobs_flatten_bijectively() {
    let m = icosphere(50.0, 5);
    let p = parametrise(&m, &opts()).unwrap();
    assert_valid(&m, &p);
    let m = shapes::uv_sphere(Vec3::ZERO, 50.0, 100, 101);
    let p = parametrise(&m, &opts()).unwrap();
    assert_valid(&m, &p);
    for seed in [1, 2, 3] {
        let m = blob(seed, 4);
        let p = parametrise(&m, &opts()).unwrap();
        assert_valid(&m, &p);
    }
}
