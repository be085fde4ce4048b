//! End-to-end: a tiling and a primitive in, the written shell read back and checked.
mod support;

use dualtile_mesh::{Mesh, Vec3};
use dualtile_shell::{Primitive, Scale, ShellOptions, choose_placement, make_shell, shell_with_connector_widths};
use support::{check_written, coarse, tiling};

#[test]
fn an_open_cylinder_lampshade_becomes_one_closed_shell_with_a_tunnel_per_tile() {
    let surface = Primitive::parse("cylinder:80x60").unwrap().surface(4.0);
    let shell = make_shell(&surface, &tiling(), &coarse(30)).unwrap();
    let r = &shell.report;
    // About 30 whole tiles, and the pieces of those clipped at the rims.
    let whole = r.tiles_cut - r.tiles_clipped;
    assert!((20..=40).contains(&whole) && r.tiles_clipped > 0, "{r:?}");
    assert_eq!(r.boundary_loops, r.tiles_cut + 2);
    assert!(r.uncut_area_fraction <= 0.10, "{r:?}");
    let dir = tempfile::tempdir().unwrap();
    shell.write(dir.path(), 120).unwrap();
    check_written(dir.path(), 1.2, r.tiles_cut, 2);
    // The wall is 1.2 mm of a 40 mm radius tube less the holes.
    let solid = std::f64::consts::TAU * 40.0 * 60.0 * 1.2 / 1000.0;
    assert!(r.volume_cm3 < solid && r.volume_cm3 > 0.4 * solid, "{} of {solid}", r.volume_cm3);
}

#[test]
fn a_sphere_closes_around_its_wrap_and_is_patterned_over_its_caps() {
    let surface = Primitive::parse("sphere:60").unwrap().surface(4.0);
    let shell = make_shell(&surface, &tiling(), &coarse(25)).unwrap();
    let r = &shell.report;
    // Tiles this large (25 on a 60 mm sphere) cross the caps' joins often: many of the holes are clipped pieces.
    assert!((15..=60).contains(&r.tiles_cut), "{r:?}");
    let dir = tempfile::tempdir().unwrap();
    shell.write(dir.path(), 120).unwrap();
    check_written(dir.path(), 1.2, r.tiles_cut, 0);
    // Holes on the caps too: some lie above 60° of latitude (|z| > 26 mm), where the band's map alone shrank
    // tiles below half their size.
    let polar = shell.mid.vertices.iter().filter(|p| p.z.abs() > 26.0).count();
    let open = dualtile_shell::thicken::open_edges(&shell.mid);
    let polar_hole_edges = open.iter().filter(|&&(a, _)| shell.mid.vertices[a as usize].z.abs() > 26.0).count();
    assert!(polar > 0 && polar_hole_edges > 0, "no hole edge near the poles");
    assert!(r.uncut_area_fraction <= 0.10, "{r:?}");
    // Every connector site is on the mid-surface sphere (radius 30), up to the sag of its 4 mm facets (a quad's
    // diagonal of 5.7 mm sags 5.7² / (8·30) ≈ 0.13 mm below the sphere at its middle).
    for c in &shell.connectors {
        assert!((c.length() - 30.0).abs() < 0.2, "{c}");
    }
    // No seam around the axis; the two caps' joins are named.
    assert!(r.seams[0].starts_with("none around"), "{:?}", r.seams);
    assert_eq!(r.seams.iter().filter(|s| s.contains("cap")).count(), 2, "{:?}", r.seams);
}

#[test]
fn a_bowl_and_a_vase_are_one_body_with_one_rim() {
    for (spec, tiles) in [("bowl:70", 15), ("vase:60x70", 15)] {
        let surface = Primitive::parse(spec).unwrap().surface(4.0);
        let mut options = coarse(tiles);
        options.wall_mm = 1.6;
        let shell = make_shell(&surface, &tiling(), &options).unwrap();
        let r = &shell.report;
        assert!(r.tiles_cut > 3, "{spec}: {r:?}");
        assert!(r.uncut_area_fraction <= 0.10, "{spec}: {r:?}");
        let dir = tempfile::tempdir().unwrap();
        shell.write(dir.path(), 120).unwrap();
        check_written(dir.path(), 1.6, r.tiles_cut, 1);
    }
}

#[test]
fn a_period_in_mm_sets_the_scale_and_wraps_exactly() {
    let surface = Primitive::parse("cylinder:60x40").unwrap().surface(4.0);
    let mut options = coarse(1);
    options.scale = Scale::PeriodMm(25.0);
    let p = choose_placement(&surface, &tiling(), &options).unwrap();
    let [a, b] = tiling().lattice();
    let w = a * p.wrap[0] as f64 + b * p.wrap[1] as f64;
    assert!((w.length() * p.scale - std::f64::consts::TAU * 30.0).abs() < 1e-9, "{p:?}");
    let period = a.length() * p.scale;
    assert!((period / 25.0 - 1.0).abs() < 0.5, "{period}");
}

/// The README's sphere at full resolution: `cargo test --release -p dualtile-shell --test shell -- --ignored`.
#[test]
#[ignore = "full-resolution 100 mm sphere: about a minute in release on the shared machine"]
fn the_100_mm_sphere_with_about_150_tiles_is_one_closed_shell() {
    let surface = Primitive::parse("sphere:100").unwrap().surface(2.0);
    let mut options = ShellOptions::default();
    options.connector_width_mm = 1.5;
    let shell = make_shell(&surface, &tiling(), &options).unwrap();
    let r = &shell.report;
    let whole = r.tiles_cut - r.tiles_clipped;
    assert!((120..=180).contains(&whole), "{r:?}");
    assert!(r.uncut_area_fraction <= 0.10, "{r:?}");
    let dir = tempfile::tempdir().unwrap();
    shell.write(dir.path(), 400).unwrap();
    check_written(dir.path(), 1.2, r.tiles_cut, 0);
}

#[test]
fn wider_connectors_at_one_tiling_vertex_recut_the_same_placement_with_more_solid() {
    let surface = Primitive::parse("cylinder:80x60").unwrap().surface(4.0);
    let tiling = tiling();
    let mut options = coarse(30);
    // Whole holes only: a hole clipped at a rim may lose a piece narrower than the wider connectors leave.
    options.cut.clip_at_outline = false;
    let placement = choose_placement(&surface, &tiling, &options).unwrap();
    let n = tiling.tiling_vertices.len();
    let base = shell_with_connector_widths(&surface, &tiling, placement, &vec![1.5; n], &options).unwrap();
    // Every connector site is a copy of a tiling vertex, and every tiling vertex has copies on the surface.
    assert_eq!(base.connectors.len(), base.connector_vertex.len());
    assert!((0..n).all(|v| base.connector_vertex.contains(&v)), "{:?}", base.connector_vertex);
    let mut widths = vec![1.5; n];
    widths[0] = 3.0;
    let wide = shell_with_connector_widths(&surface, &tiling, placement, &widths, &options).unwrap();
    assert_eq!(wide.report.placement, Some(placement));
    assert_eq!(wide.report.tiles_cut, base.report.tiles_cut, "the same holes, only narrower");
    assert!(
        wide.report.volume_cm3 > base.report.volume_cm3 + 0.01,
        "{} vs {}",
        wide.report.volume_cm3,
        base.report.volume_cm3
    );
    let dir = tempfile::tempdir().unwrap();
    wide.write(dir.path(), 120).unwrap();
    check_written(dir.path(), 1.2, wide.report.tiles_cut, 2);
    let short = shell_with_connector_widths(&surface, &tiling, placement, &widths[1..], &options);
    assert!(short.unwrap_err().to_string().contains("connector widths"));
}

#[test]
fn the_pattern_fabricates_at_every_scale_a_sphere_placement_tries() {
    // The connector stage once left two pieces of one hollow tile closer than a connector at some scales.
    for k in 0..20 {
        let mut options = dualtile_pattern::PatternOptions::with_width(1.5);
        options.scale = 0.12 + 0.02 * f64::from(k);
        let pattern = dualtile_pattern::fabricate(&tiling(), &options);
        assert!(pattern.is_ok(), "scale {}: {:?}", options.scale, pattern.err());
    }
}

/// The README's lampshade and a bowl and a vase at the README's resolution (2 mm edges, the prusa-mk3s profile's
/// 1.2 mm wall and 1.5 mm connectors): genus from the written STL equals the holes cut.
#[test]
#[ignore = "full-resolution lampshade, bowl and vase: about half a minute in release on the shared machine"]
fn the_readme_lampshade_bowl_and_vase_have_a_tunnel_per_hole() {
    for (spec, tiles, rims) in [("cylinder:80x120", 60, 2), ("bowl:100", 80, 1), ("vase:80x150", 120, 1)] {
        let surface = Primitive::parse(spec).unwrap().surface(2.0);
        let mut options = ShellOptions::default();
        options.scale = Scale::Tiles(tiles);
        options.connector_width_mm = 1.5;
        let shell = make_shell(&surface, &tiling(), &options).unwrap();
        let r = &shell.report;
        let whole = r.tiles_cut - r.tiles_clipped;
        assert!(whole * 10 >= tiles * 7 && whole * 10 <= tiles * 13, "{spec}: {r:?}");
        assert_eq!(r.boundary_loops, r.tiles_cut + rims, "{spec}");
        assert!(r.uncut_area_fraction <= 0.10, "{spec}: {r:?}");
        let dir = tempfile::tempdir().unwrap();
        shell.write(dir.path(), 200).unwrap();
        check_written(dir.path(), 1.2, r.tiles_cut, rims);
    }
}

/// Boundary loops of a mesh as vertex lists.
fn boundary_loops(mesh: &Mesh) -> Vec<Vec<u32>> {
    let open = dualtile_shell::thicken::open_edges(mesh);
    let next: std::collections::HashMap<u32, u32> = open.iter().copied().collect();
    let mut seen = std::collections::HashSet::new();
    let mut loops = Vec::new();
    for &(start, _) in &open {
        let mut ring = Vec::new();
        let mut v = start;
        while seen.insert(v) {
            ring.push(v);
            v = next[&v];
        }
        if !ring.is_empty() {
            loops.push(ring);
        }
    }
    loops
}

#[test]
fn bridges_between_holes_are_a_connector_wide_on_the_sphere_itself() {
    // The sphere's map shrinks the plane by r/R away from the equator; without widening, a 1.5 mm connector of the
    // plane would be 0.8 mm on the surface at the edge of the cut zone.
    let surface = Primitive::parse("sphere:60").unwrap().surface(4.0);
    let shell = make_shell(&surface, &tiling(), &coarse(25)).unwrap();
    let loops = boundary_loops(&shell.mid);
    assert_eq!(loops.len(), shell.report.tiles_cut);
    let mut closest = f64::INFINITY;
    for (i, a) in loops.iter().enumerate() {
        for b in &loops[i + 1..] {
            for &p in a {
                for &q in b {
                    closest = closest.min(shell.mid.vertices[p as usize].distance(shell.mid.vertices[q as usize]));
                }
            }
        }
    }
    // The pattern stage's own tolerance; without the widening this sphere's holes come 1.446 mm apart.
    let tolerance = dualtile_pattern::tolerance::GAP_TOLERANCE_MM;
    assert!(closest >= 1.5 - tolerance, "holes {closest:.3} mm apart on the surface");
}

/// Distance from `p` to the segment `a`–`b`.
fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f64 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 { ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + d * t)
}

#[test]
fn connector_sites_are_only_those_on_the_edge_of_a_hole_cut() {
    // A cylinder's map is an isometry (no stretch, so no hole is shrunk): distances in the plane are distances on
    // the surface, and the 3D mid-surface's hole edges say independently where the holes went.
    let surface = Primitive::parse("cylinder:80x60").unwrap().surface(4.0);
    let tiling = tiling();
    let mut options = coarse(30);
    // Holes by the rims left solid, so that some sites have no hole cut near them.
    options.cut.clip_at_outline = false;
    let width = options.connector_width_mm;
    let reach = dualtile_shell::CONNECTOR_REACH_WIDTHS * width;
    let placement = choose_placement(&surface, &tiling, &options).unwrap();
    let n = tiling.tiling_vertices.len();
    let shell = shell_with_connector_widths(&surface, &tiling, placement, &vec![width; n], &options).unwrap();
    assert_eq!(shell.connectors.len(), shell.connector_vertex.len());
    // Every copy of every tiling vertex over the map, as the stage had them before the filter.
    let pattern = dualtile_shell::pattern::placed_pattern(&tiling, &placement, &vec![width; n]).unwrap();
    let [a, b] = pattern.lattice;
    let period = surface.u_period.unwrap();
    let (lo, hi) = surface.uv.iter().fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), p| {
        ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])])
    });
    let (mut sites, mut vertex) = (Vec::new(), Vec::new());
    for (k, c) in pattern.connectors.iter().enumerate() {
        for i in -60..=60 {
            for j in -60..=60 {
                let q = c.position + a * f64::from(i) + b * f64::from(j);
                if q.x >= lo[0] && q.x < period - 1e-9 && q.y >= lo[1] && q.y <= hi[1] {
                    sites.push(q);
                    vertex.push(k);
                }
            }
        }
    }
    let all = dualtile_shell::cut::map_points(&surface, &sites, &options.cut);
    // The holes' edges on the mid-surface: every boundary loop but the two rims (the longest).
    let mid = &shell.mid.vertices;
    let perimeter =
        |l: &Vec<u32>| (0..l.len()).map(|i| mid[l[i] as usize].distance(mid[l[(i + 1) % l.len()] as usize])).sum();
    let mut loops = boundary_loops(&shell.mid);
    loops.sort_by(|x, y| f64::total_cmp(&perimeter(x), &perimeter(y)));
    loops.truncate(loops.len() - 2);
    assert_eq!(loops.len(), shell.report.tiles_cut);
    let to_hole = |p: Vec3| {
        loops
            .iter()
            .flat_map(|l| (0..l.len()).map(move |i| (l[i], l[(i + 1) % l.len()])))
            .map(|(u, v)| segment_distance(p, mid[u as usize], mid[v as usize]))
            .fold(f64::INFINITY, f64::min)
    };
    let (mut kept, mut dropped) = (0, 0);
    for &(s, p) in &all {
        // Tiling vertices can be lattice copies of each other: a site is its position and its tiling vertex.
        let listed = shell
            .connectors
            .iter()
            .zip(&shell.connector_vertex)
            .position(|(c, &v)| c.distance(p) < 1e-9 && v == vertex[s]);
        let d = to_hole(p);
        // 0.1 mm for the chords of the hole edges (4 mm facets on a 40 mm radius sag 0.05 mm).
        if listed.is_some() {
            assert!(d <= reach + 0.1, "site {p} is listed {d:.3} mm from the nearest hole cut");
            kept += 1;
        } else {
            assert!(d > reach - 0.1, "site {p} is {d:.3} mm from a hole cut and not listed");
            dropped += 1;
        }
    }
    assert_eq!(kept, shell.connectors.len(), "every listed site (and its connector_vertex) is one of the copies");
    assert!(dropped > 0, "sites by the rims, where holes were left solid, are left out");
    // Each tiling vertex still has copies by the holes.
    assert!((0..n).all(|v| shell.connector_vertex.contains(&v)), "{:?}", shell.connector_vertex);
}

/// Pixels of `png` whose colour is `tone` under some shade (the render scales a colour by 0.35–1).
fn shaded_pixels(png: &[u8], tone: [u8; 4]) -> usize {
    let pixmap = tiny_skia::Pixmap::decode_png(png).unwrap();
    let t = [f64::from(tone[0]), f64::from(tone[1]), f64::from(tone[2])];
    pixmap
        .pixels()
        .iter()
        .filter(|p| {
            let c = [f64::from(p.red()), f64::from(p.green()), f64::from(p.blue())];
            let k = c.iter().zip(t).map(|(a, b)| a * b).sum::<f64>() / t.iter().map(|b| b * b).sum::<f64>();
            (0.3..=1.01).contains(&k) && c.iter().zip(t).all(|(a, b)| (a - k * b).abs() < 4.0)
        })
        .count()
}

#[test]
fn the_shell_render_draws_neighbouring_tiles_of_one_kind_in_different_tones() {
    use dualtile_tiling::TileKind;
    use dualtile_tiling::tones::{contact_reach, tone_rgba, touching_pairs};
    let surface = Primitive::parse("cylinder:80x60").unwrap().surface(4.0);
    let shell = make_shell(&surface, &tiling(), &coarse(30)).unwrap();
    let texture = shell.texture.as_deref().expect("a tiling's shell has its tiles' tones");
    assert_eq!(texture.holes.len(), shell.report.tiles_cut);
    assert!(texture.solid_tiles.len() >= 20, "{} solid tiles", texture.solid_tiles.len());
    // Solid tiles that touch, across the wrap too, have different tones: checked here on the tiles and tones the
    // render paints, with the copies one period round counted as the tile they copy.
    let period = surface.u_period.unwrap();
    let n = texture.solid_tiles.len();
    let copies: Vec<dualtile_geom::Polygon> = [0.0, -period, period]
        .iter()
        .flat_map(|&d| texture.solid_tiles.iter().map(move |(t, _)| t.translated(dualtile_geom::Point::new(d, 0.0))))
        .collect();
    let pairs: Vec<(usize, usize)> = touching_pairs(&copies, contact_reach(&copies))
        .into_iter()
        .map(|(a, b)| (a % n, b % n))
        .filter(|(a, b)| a != b)
        .collect();
    assert!(pairs.len() >= n, "{} touching pairs among {n} solid tiles", pairs.len());
    let clashes = pairs.iter().filter(|&&(a, b)| texture.solid_tiles[a].1 == texture.solid_tiles[b].1).count();
    assert_eq!(clashes, 0, "touching solid tiles in one tone ({} conflicts reported)", texture.conflicts);
    assert_eq!(texture.conflicts, 0);
    // Both tones of each kind show in the picture, in comparable shares, and so do the vertex marks. On the
    // open cylinder a hole often shows the background; on a sphere every hole has a wall behind it in its tone.
    let png = dualtile_shell::render::render_textured(&shell.mesh, 200, Some(shell.mid.vertices.len()), Some(texture))
        .unwrap();
    let total = 3 * 200 * 200;
    let [a, b] = [0, 1].map(|tone| shaded_pixels(&png, tone_rgba(TileKind::Solid, tone)));
    assert!(a * 100 >= total && b * 100 >= total && a <= 4 * b && b <= 4 * a, "solid: {a} and {b} px of {total}");
    let marks = shaded_pixels(&png, dualtile_tiling::tones::VERTEX_RGBA);
    assert!(marks >= 50, "{marks} px of tiling vertex marks");
    let sphere = make_shell(&Primitive::parse("sphere:60").unwrap().surface(4.0), &tiling(), &coarse(25)).unwrap();
    let texture = sphere.texture.as_deref().unwrap();
    let png =
        dualtile_shell::render::render_textured(&sphere.mesh, 200, Some(sphere.mid.vertices.len()), Some(texture))
            .unwrap();
    for kind in [TileKind::Solid, TileKind::Hollow] {
        let [a, b] = [0, 1].map(|tone| shaded_pixels(&png, tone_rgba(kind, tone)));
        assert!(a * 100 >= total && b * 100 >= total, "sphere, {kind:?}: {a} and {b} px of {total}");
        assert!(a <= 4 * b && b <= 4 * a, "sphere, {kind:?}: {a} and {b} px ({} conflicts)", texture.conflicts);
    }
    // The untextured render has no second sand.
    let plain = dualtile_shell::render::render_png(&shell.mesh, 200, Some(shell.mid.vertices.len())).unwrap();
    assert_eq!(shaded_pixels(&plain, tone_rgba(TileKind::Hollow, 1)), 0);
}
