//! Test meshes and an overlap check that does not trust the crate's own.
#![allow(dead_code)]
use std::collections::HashMap;
use std::f64::consts::TAU;

pub use dualtile_mesh::shapes::{grid, torus};
use dualtile_mesh::{Mesh, Vec3};
use dualtile_param::Parametrisation;

pub fn icosphere(radius: f64, levels: usize) -> Mesh {
    let s = dualtile_fem::generate::icosphere(radius, levels);
    Mesh::new(s.positions.into_iter().map(Vec3::from_array).collect(), s.triangles).unwrap()
}

/// An icosphere with its radius modulated by a few random waves: a closed, bumpy, star-shaped blob.
pub fn blob(seed: u64, levels: usize) -> Mesh {
    let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
    let mut next = move || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let waves: Vec<(Vec3, f64, f64)> = (0..5)
        .map(|_| {
            let k = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or(Vec3::X) * (1.0 + 3.0 * next());
            (k, TAU * next(), 0.03 + 0.07 * next())
        })
        .collect();
    let mut m = icosphere(1.0, levels);
    for p in &mut m.vertices {
        let r = 1.0 + waves.iter().map(|(k, phase, amp)| amp * (k.dot(*p) * 2.0 + phase).sin()).sum::<f64>();
        *p *= 30.0 * r;
    }
    m
}

/// The lower half of a uv sphere (the equator is its boundary).
pub fn hemisphere(radius: f64, rings: usize, segments: usize) -> Mesh {
    let m = dualtile_mesh::shapes::uv_sphere(Vec3::ZERO, radius, 2 * rings, segments);
    let triangles: Vec<[u32; 3]> =
        m.triangles.iter().copied().filter(|t| t.iter().all(|&v| m.vertices[v as usize].z <= 1e-9)).collect();
    let mut out = Mesh { vertices: m.vertices, triangles };
    out.clean(0.0);
    out
}

/// Each triangle split into four at its edge midpoints (flat: a polyhedron keeps its shape).
pub fn subdivide(m: &Mesh, times: usize) -> Mesh {
    let mut m = m.clone();
    for _ in 0..times {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut vertices = m.vertices.clone();
        let mut triangles = Vec::new();
        let mut midpoint = |a: u32, b: u32, vertices: &mut Vec<Vec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                vertices.push((vertices[a as usize] + vertices[b as usize]) * 0.5);
                (vertices.len() - 1) as u32
            })
        };
        for &[a, b, c] in &m.triangles {
            let ab = midpoint(a, b, &mut vertices);
            let bc = midpoint(b, c, &mut vertices);
            let ca = midpoint(c, a, &mut vertices);
            triangles.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        m = Mesh { vertices, triangles };
    }
    m
}

/// A half cylinder bent from a flat rectangle: exactly developable, since every grid quad stays planar.
pub fn bent_sheet(radius: f64, angle: f64, length: f64, n: usize) -> Mesh {
    let arc = radius * angle;
    grid(n, n, arc, length, |x, y| {
        let a = x / radius - 0.5 * angle;
        Vec3::new(radius * a.sin(), y, radius * (1.0 - a.cos()))
    })
}

/// Whether any two uv triangles overlap in their interiors, by separating axes on a bucket grid, with a margin
/// of `eps` times the layout size so that shared edges and corners do not count.
pub fn overlapping_pair(p: &Parametrisation) -> Option<(usize, usize)> {
    let tri = |f: usize| p.mesh.triangles[f].map(|v| p.uv[v as usize]);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in &p.uv {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let eps = 1e-9 * size;
    let cells = (p.mesh.triangles.len() as f64).sqrt().ceil().max(1.0);
    let cell = size / cells;
    let mut buckets: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for f in 0..p.mesh.triangles.len() {
        let t = tri(f);
        let bx = (
            t.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min),
            t.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max),
        );
        let by = (
            t.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min),
            t.iter().map(|q| q[1]).fold(f64::NEG_INFINITY, f64::max),
        );
        for i in ((bx.0 - lo[0]) / cell).floor() as i64..=((bx.1 - lo[0]) / cell).floor() as i64 {
            for j in ((by.0 - lo[1]) / cell).floor() as i64..=((by.1 - lo[1]) / cell).floor() as i64 {
                buckets.entry((i, j)).or_default().push(f);
            }
        }
    }
    let separated = |a: [[f64; 2]; 3], b: [[f64; 2]; 3]| {
        for t in [a, b] {
            for k in 0..3 {
                let (p0, p1) = (t[k], t[(k + 1) % 3]);
                let axis = [p0[1] - p1[1], p1[0] - p0[0]];
                let len = axis[0].hypot(axis[1]);
                let proj = |q: [f64; 2]| (q[0] * axis[0] + q[1] * axis[1]) / len;
                let (amin, amax) = a
                    .iter()
                    .map(|&q| proj(q))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
                let (bmin, bmax) = b
                    .iter()
                    .map(|&q| proj(q))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
                if amax <= bmin + eps || bmax <= amin + eps {
                    return true;
                }
            }
        }
        false
    };
    for list in buckets.values() {
        for (x, &f) in list.iter().enumerate() {
            for &g in &list[x + 1..] {
                if !separated(tri(f), tri(g)) {
                    return Some((f, g));
                }
            }
        }
    }
    None
}

/// Every uv triangle counter-clockwise with a positive area (plain arithmetic, independent of the crate).
pub fn all_ccw(p: &Parametrisation) -> bool {
    p.mesh.triangles.iter().all(|t| {
        let [a, b, c] = t.map(|v| p.uv[v as usize]);
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0.0
    })
}

/// The checks every valid flattening passes: bijective by both the crate's test and the independent ones, the uv
/// area equal to the 3D area, every vertex mapped from its origin, one uv point per vertex.
pub fn assert_valid(input: &Mesh, p: &Parametrisation) {
    assert_eq!(p.uv.len(), p.mesh.vertices.len());
    assert_eq!(p.vertex_origin.len(), p.mesh.vertices.len());
    assert_eq!(p.mesh.triangles.len(), input.triangles.len());
    for (f, (t, s)) in p.mesh.triangles.iter().zip(&input.triangles).enumerate() {
        assert_eq!(t.map(|v| p.vertex_origin[v as usize]), *s, "triangle {f} keeps its input vertices");
    }
    for (v, &o) in p.vertex_origin.iter().enumerate() {
        assert_eq!(p.mesh.vertices[v], input.vertices[o as usize]);
    }
    assert!(all_ccw(p), "a uv triangle is not counter-clockwise");
    assert!(p.is_bijective());
    assert_eq!(overlapping_pair(p), None, "two uv triangles overlap");
    let a2: f64 = p
        .mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| p.uv[v as usize]);
            0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        })
        .sum();
    let a3 = input.surface_area();
    assert!((a2 - a3).abs() < 1e-9 * a3, "uv area {a2} vs 3D area {a3}");
    assert_eq!(p.summary.flipped, 0);
    assert_eq!(p.distortion.len(), input.triangles.len());
}
