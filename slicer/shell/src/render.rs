//! `shell.png`: the shell shaded from a few viewpoints (orthographic, z-buffered, flat Lambert shading). Faces
//! that look towards the body's centre (the inside of the wall, seen through the holes) get a darker colour, so the
//! hollow tiles read at a glance.
use dualtile_mesh::{Mesh, Vec3};
use tiny_skia::Pixmap;

use crate::ShellError;

/// Outside of the wall: warm ivory.
const OUTER: [f64; 3] = [242.0, 216.0, 167.0];
/// Inside of the wall: the tiling previews' teal.
const INNER: [f64; 3] = [31.0, 78.0, 95.0];
const BACKGROUND: [u8; 3] = [250, 250, 248];

/// Views as (azimuth, elevation) in degrees.
pub const VIEWS: [(f64, f64); 3] = [(-60.0, 10.0), (30.0, 35.0), (150.0, 65.0)];

/// A PNG of `VIEWS` side by side, each `size` pixels square.
pub fn render_png(mesh: &Mesh, size: u32) -> Result<Vec<u8>, ShellError> {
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
        for [a, b, c] in mesh.corners() {
            let n = (b - a).cross(c - a).normalize_or_zero();
            if n.dot(forward) <= 0.0 {
                continue;
            }
            let inner = n.dot((a + b + c) / 3.0 - center) < 0.0;
            let base = if inner { INNER } else { OUTER };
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
