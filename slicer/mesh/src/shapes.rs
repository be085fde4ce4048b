//! Test solids and surfaces made procedurally, for tests and benchmarks across
//! the workspace: boxes, cylinders, prisms of any simple profile, sphere shells,
//! a torus, and height fields or other maps of a grid (open disks).
use std::f64::consts::TAU;

use crate::{Mesh, Vec3};

/// An axis-aligned box.
pub fn cuboid(min: Vec3, max: Vec3) -> Mesh {
    let v = |i: usize| {
        Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    };
    let vertices = (0..8).map(v).collect();
    let quads: [[u32; 4]; 6] = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    Mesh { vertices, triangles }
}

/// A profile in the plane (counter-clockwise, simple) swept along `direction`.
/// The profile's x and y map to `u` and `v`; with `u × v` along `direction`
/// the caps' normals point out.
pub fn prism(profile: &[[f64; 2]], origin: Vec3, u: Vec3, v: Vec3, direction: Vec3) -> Mesh {
    let n = profile.len() as u32;
    let at = |p: [f64; 2]| origin + u * p[0] + v * p[1];
    let mut vertices: Vec<Vec3> = profile.iter().map(|&p| at(p)).collect();
    vertices.extend(profile.iter().map(|&p| at(p) + direction));
    let mut triangles = Vec::new();
    for [a, b, c] in ear_clip(profile) {
        triangles.push([a, c, b]);
        triangles.push([a + n, b + n, c + n]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, j + n]);
        triangles.push([i, j + n, i + n]);
    }
    Mesh { vertices, triangles }
}

/// A cylinder standing on z = `base.z`.
pub fn cylinder(base: Vec3, radius: f64, height: f64, segments: usize) -> Mesh {
    let profile: Vec<[f64; 2]> = (0..segments)
        .map(|i| {
            let a = TAU * i as f64 / segments as f64;
            [radius * a.cos(), radius * a.sin()]
        })
        .collect();
    prism(&profile, base, Vec3::X, Vec3::Y, Vec3::Z * height)
}

/// A T standing on its stem: the bar's underside overhangs on both sides.
pub fn t_shape(stem_width: f64, bar_width: f64, stem_height: f64, bar_height: f64, depth: f64) -> Mesh {
    let (s, b) = (stem_width / 2.0, bar_width / 2.0);
    let top = stem_height + bar_height;
    let profile = [
        [-s, 0.0],
        [s, 0.0],
        [s, stem_height],
        [b, stem_height],
        [b, top],
        [-b, top],
        [-b, stem_height],
        [-s, stem_height],
    ];
    // Profile in the XZ plane, swept along -Y so that x × z = -y points along the sweep.
    prism(&profile, Vec3::new(0.0, depth / 2.0, 0.0), Vec3::X, Vec3::Z, Vec3::new(0.0, -depth, 0.0))
}

/// A hollow sphere: an outer surface and an inward-facing inner one, `wall`
/// apart. About `4 · rings · segments` triangles.
pub fn sphere_shell(center: Vec3, radius: f64, wall: f64, rings: usize, segments: usize) -> Mesh {
    let mut mesh = uv_sphere(center, radius, rings, segments);
    let inner = uv_sphere(center, radius - wall, rings, segments);
    let base = mesh.vertices.len() as u32;
    mesh.vertices.extend(inner.vertices);
    mesh.triangles.extend(inner.triangles.iter().map(|t| [t[0] + base, t[2] + base, t[1] + base]));
    mesh
}

/// A sphere from latitude rings and longitude segments, normals out.
pub fn uv_sphere(center: Vec3, radius: f64, rings: usize, segments: usize) -> Mesh {
    let rings = rings.max(2);
    let segments = segments.max(3);
    let mut vertices = vec![center - Vec3::Z * radius];
    for r in 1..rings {
        let polar = std::f64::consts::PI * r as f64 / rings as f64;
        let (z, ring_radius) = (-polar.cos() * radius, polar.sin() * radius);
        for s in 0..segments {
            let a = TAU * s as f64 / segments as f64;
            vertices.push(center + Vec3::new(ring_radius * a.cos(), ring_radius * a.sin(), z));
        }
    }
    vertices.push(center + Vec3::Z * radius);
    let top = (vertices.len() - 1) as u32;
    let ring = |r: usize, s: usize| (1 + (r - 1) * segments + s % segments) as u32;
    let mut triangles = Vec::new();
    for s in 0..segments {
        triangles.push([0, ring(1, s + 1), ring(1, s)]);
        triangles.push([top, ring(rings - 1, s), ring(rings - 1, s + 1)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (ring(r, s), ring(r, s + 1), ring(r + 1, s + 1), ring(r + 1, s));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Mesh { vertices, triangles }
}

/// A grid of `nx × ny` cells on [0, lx] × [0, ly] mapped through `map`, two triangles per cell, counter-clockwise
/// seen from +z before mapping: an open disk (a height field, a bent sheet). At least one cell each way.
pub fn grid(nx: usize, ny: usize, lx: f64, ly: f64, map: impl Fn(f64, f64) -> Vec3) -> Mesh {
    let (nx, ny) = (nx.max(1), ny.max(1));
    let mut vertices = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            vertices.push(map(lx * i as f64 / nx as f64, ly * j as f64 / ny as f64));
        }
    }
    let at = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut triangles = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    Mesh { vertices, triangles }
}

/// A closed torus (genus 1) around z: `big` from the axis to the tube's centre, tube radius `small`, `nu` segments
/// around the axis and `nv` around the tube (at least 3 each).
pub fn torus(big: f64, small: f64, nu: usize, nv: usize) -> Mesh {
    let (nu, nv) = (nu.max(3), nv.max(3));
    let mut vertices = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let u = TAU * i as f64 / nu as f64;
        for j in 0..nv {
            let v = TAU * j as f64 / nv as f64;
            let r = big + small * v.cos();
            vertices.push(Vec3::new(r * u.cos(), r * u.sin(), small * v.sin()));
        }
    }
    let at = |i: usize, j: usize| ((i % nu) * nv + j % nv) as u32;
    let mut triangles = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    Mesh { vertices, triangles }
}

/// Triangles of a simple counter-clockwise polygon by ear clipping (small profiles only: O(n³)).
fn ear_clip(profile: &[[f64; 2]]) -> Vec<[u32; 3]> {
    let p = |i: u32| glam::DVec2::from_array(profile[i as usize]);
    let cross = |a: glam::DVec2, b: glam::DVec2, c: glam::DVec2| (b - a).perp_dot(c - a);
    let mut left: Vec<u32> = (0..profile.len() as u32).collect();
    let mut out = Vec::new();
    while left.len() > 3 {
        let n = left.len();
        let ear = (0..n).find(|&i| {
            let (a, b, c) = (left[(i + n - 1) % n], left[i], left[(i + 1) % n]);
            cross(p(a), p(b), p(c)) > 0.0
                && left.iter().filter(|&&k| k != a && k != b && k != c).all(|&k| {
                    let q = p(k);
                    !(cross(p(a), p(b), q) >= 0.0 && cross(p(b), p(c), q) >= 0.0 && cross(p(c), p(a), q) >= 0.0)
                })
        });
        let Some(i) = ear else { break };
        out.push([left[(i + n - 1) % n], left[i], left[(i + 1) % n]]);
        left.remove(i);
    }
    if left.len() == 3 {
        out.push([left[0], left[1], left[2]]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solids_are_closed_with_the_expected_volume() {
        let cube = cuboid(Vec3::ZERO, Vec3::splat(10.0));
        assert!(cube.topology().is_closed_manifold());
        assert!((cube.volume() - 1000.0).abs() < 1e-9);

        let cyl = cylinder(Vec3::ZERO, 5.0, 10.0, 64);
        assert!(cyl.topology().is_closed_manifold());
        let polygon_area = 0.5 * 64.0 * 25.0 * (TAU / 64.0).sin();
        assert!((cyl.volume() - polygon_area * 10.0).abs() < 1e-9);

        let t = t_shape(4.0, 20.0, 10.0, 4.0, 6.0);
        assert!(t.topology().is_closed_manifold(), "{:?}", t.topology());
        assert!((t.volume() - (4.0 * 10.0 + 20.0 * 4.0) * 6.0).abs() < 1e-9);

        let shell = sphere_shell(Vec3::ZERO, 10.0, 1.2, 48, 96);
        assert!(shell.topology().is_closed_manifold());
        let exact = 4.0 / 3.0 * std::f64::consts::PI * (1000.0 - 8.8f64.powi(3));
        assert!((shell.volume() - exact).abs() / exact < 0.01, "{}", shell.volume());
    }

    /// A torus is closed with Euler characteristic 0 (genus 1) and the volume 2π²Rr² of the true one within its
    /// facets' error; a grid is an open disk (Euler characteristic 1) whose boundary is its rim.
    #[test]
    fn a_torus_has_genus_one_and_a_grid_is_a_disk() {
        let euler = |m: &Mesh| m.vertices.len() as i64 - m.topology().edges as i64 + m.triangles.len() as i64;
        let t = torus(30.0, 12.0, 96, 48);
        assert!(t.topology().is_closed_manifold(), "{:?}", t.topology());
        assert_eq!(euler(&t), 0);
        let exact = 2.0 * std::f64::consts::PI.powi(2) * 30.0 * 144.0;
        assert!((t.volume() - exact).abs() / exact < 0.01, "{} vs {exact}", t.volume());
        let g = grid(8, 5, 80.0, 50.0, |x, y| Vec3::new(x, y, 0.1 * x * y));
        let topology = g.topology();
        assert_eq!((topology.non_manifold_edges, topology.misoriented_edges), (0, 0));
        assert_eq!(topology.open_edges, 2 * (8 + 5));
        assert_eq!(euler(&g), 1);
    }
}
