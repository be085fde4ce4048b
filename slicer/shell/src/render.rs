//! `shell.png`: the shell shaded from a few viewpoints (orthographic, z-buffered, flat Lambert shading), in the
//! tiling previews' colours: the outside of the wall (the solid tiles and their connectors) in teal, the inside
//! seen through the holes in sand, so each hole shows as the hollow tile it was cut from, and the holes' side
//! walls in the previews' dark outline colour, which draws each hollow tile's outline on the material.
use dualtile_mesh::{Mesh, Vec3};
use dualtile_tiling::output::{HOLLOW_TONES, OUTLINE_RGBA, SOLID_TONES};
use tiny_skia::Pixmap;

use crate::ShellError;

const fn rgb(c: [u8; 4]) -> [f64; 3] {
    [c[0] as f64, c[1] as f64, c[2] as f64]
}

/// Outside of the wall: the lighter solid teal, so that shading still has room to darken it.
const OUTER: [f64; 3] = rgb(SOLID_TONES[1]);
/// Inside of the wall, seen through the holes: the hollow tiles' sand.
const INNER: [f64; 3] = rgb(HOLLOW_TONES[0]);
/// The holes' side walls: the outline colour, lifted a little so that shading keeps it apart from the background.
const WALL: [f64; 3] = [OUTLINE_RGBA[0] as f64 * 2.0, OUTLINE_RGBA[1] as f64 * 2.0, OUTLINE_RGBA[2] as f64 * 2.0];
const BACKGROUND: [u8; 3] = [250, 250, 248];

/// Which side of the wall a face is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Outer,
    Inner,
    Wall,
}

/// Views as (azimuth, elevation) in degrees.
pub const VIEWS: [(f64, f64); 3] = [(-60.0, 10.0), (30.0, 35.0), (150.0, 65.0)];

/// A PNG of `VIEWS` side by side, each `size` pixels square. `mid_vertices`: when the body is
/// [`crate::thicken::thicken`]'s (its first `mid_vertices` vertices are the outer offset, the next as many the
/// inner one), faces are told apart by which offsets they join, exactly; otherwise by whether they face the
/// body's centre, and no side wall is told.
pub fn render_png(mesh: &Mesh, size: u32, mid_vertices: Option<usize>) -> Result<Vec<u8>, ShellError> {
    let halves = mid_vertices.filter(|&n| n > 0 && mesh.vertices.len() == 2 * n);
    let size = size.clamp(32, 2048);
    let width = size * VIEWS.len() as u32;
    let mut pixmap =
        Pixmap::new(width, size).ok_or_else(|| ShellError::Internal("cannot allocate the render".into()))?;
    let mut depth = vec![f64::NEG_INFINITY; (width * size) as usize];
    let data = pixmap.data_mut();
    for px in data.chunks_exact_mut(4) {
        px.copy_from_slice(&[BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 255]);
    }
    let Some(bounds) = mesh.bounds() else { return Err(ShellError::Internal("nothing to render".into())) };
    let center = bounds.center();
    let radius = (bounds.size().length() / 2.0).max(1e-9);
    for (k, &(azimuth, elevation)) in VIEWS.iter().enumerate() {
        let (az, el) = (azimuth.to_radians(), elevation.to_radians());
        // Camera looks along -forward; right and up span the image.
        let forward = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
        let right = Vec3::Z.cross(forward).normalize_or(Vec3::X);
        let up = forward.cross(right);
        let light = (forward + up * 0.6 - right * 0.4).normalize();
        let scale = f64::from(size) * 0.47 / radius;
        let x0 = f64::from(k as u32 * size) + f64::from(size) / 2.0;
        let y0 = f64::from(size) / 2.0;
        let project = |p: Vec3| {
            let d = p - center;
            [x0 + d.dot(right) * scale, y0 - d.dot(up) * scale, d.dot(forward)]
        };
        for (t, [a, b, c]) in mesh.triangles.iter().zip(mesh.corners()) {
            let n = (b - a).cross(c - a).normalize_or_zero();
            if n.dot(forward) <= 0.0 {
                continue;
            }
            let side = match halves {
                Some(half) => {
                    let inner = t.iter().filter(|&&v| v as usize >= half).count();
                    match inner {
                        0 => Side::Outer,
                        3 => Side::Inner,
                        _ => Side::Wall,
                    }
                }
                None if n.dot((a + b + c) / 3.0 - center) < 0.0 => Side::Inner,
                None => Side::Outer,
            };
            let base = match side {
                Side::Outer => OUTER,
                Side::Inner => INNER,
                Side::Wall => WALL,
            };
            let shade = 0.35 + 0.65 * n.dot(light).max(0.0);
            let colour = base.map(|c| (c * shade).clamp(0.0, 255.0) as u8);
            fill(data, &mut depth, width, [project(a), project(b), project(c)], colour, k as u32 * size, size);
        }
    }
    pixmap.encode_png().map_err(|e| ShellError::Internal(format!("PNG encoding: {e}")))
}

fn fill(data: &mut [u8], depth: &mut [f64], width: u32, tri: [[f64; 3]; 3], colour: [u8; 3], x_min: u32, size: u32) {
    let min_x = tri.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min).floor().max(f64::from(x_min)) as i64;
    let max_x =
        tri.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max).ceil().min(f64::from(x_min + size - 1)) as i64;
    let min_y = tri.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min).floor().max(0.0) as i64;
    let max_y = tri.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max).ceil().min(f64::from(size - 1)) as i64;
    let [a, b, c] = tri;
    let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if area.abs() < 1e-12 {
        return;
    }
    for y in min_y..=max_y {
        for x in min_x..=max_x {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let w0 = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) / area;
            let w1 = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9 {
                continue;
            }
            let z = w0 * a[2] + w1 * b[2] + w2 * c[2];
            let i = (y as u32 * width + x as u32) as usize;
            if z > depth[i] {
                depth[i] = z;
                data[4 * i..4 * i + 4].copy_from_slice(&[colour[0], colour[1], colour[2], 255]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 40 × 40 mm plate, 1 mm grid cells, with a 10 × 10 mm hole in the middle, thickened to 2 mm.
    fn plate_with_hole() -> (Mesh, usize) {
        let n = 40;
        let id = |i: u32, j: u32| i * (n + 1) + j;
        let vertices = (0..=n).flat_map(|i| (0..=n).map(move |j| Vec3::new(f64::from(i), f64::from(j), 0.0))).collect();
        let mut triangles = Vec::new();
        for i in 0..n {
            for j in 0..n {
                if (15..25).contains(&i) && (15..25).contains(&j) {
                    continue;
                }
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let mid = Mesh { vertices, triangles };
        let count = mid.vertices.len();
        let body = crate::thicken::thicken(&mid, &vec![2.0; count]).unwrap().mesh;
        (body, count)
    }

    fn count(png: &[u8], colour: [f64; 3]) -> usize {
        let pixmap = Pixmap::decode_png(png).unwrap();
        // Shading scales a colour by 0.35–1: a pixel is of `colour` if it lies on that ray.
        pixmap
            .pixels()
            .iter()
            .filter(|p| {
                let c = [f64::from(p.red()), f64::from(p.green()), f64::from(p.blue())];
                let k =
                    c.iter().zip(colour).map(|(a, b)| a * b).sum::<f64>() / colour.iter().map(|b| b * b).sum::<f64>();
                (0.3..=1.01).contains(&k) && c.iter().zip(colour).all(|(a, b)| (a - k * b).abs() < 3.0)
            })
            .count()
    }

    #[test]
    fn the_outside_is_teal_and_the_holes_are_outlined_by_their_walls() {
        let (body, mid) = plate_with_hole();
        let exact = render_png(&body, 200, Some(mid)).unwrap();
        let (outer, wall) = (count(&exact, OUTER), count(&exact, WALL));
        assert!(outer > 5000, "the top of the plate: {outer} px");
        assert!(wall > 100, "the hole's and the rim's side walls: {wall} px");
        // Without knowing the offsets, no wall is told apart.
        let guessed = render_png(&body, 200, None).unwrap();
        assert_eq!(count(&guessed, WALL), 0);
        assert!(count(&guessed, OUTER) > 5000);
    }
}
