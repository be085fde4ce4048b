//! `shell.png`: the shell shaded from a few viewpoints (orthographic, z-buffered, flat Lambert shading), in the
//! tiling previews' colours: the outside of the wall (the solid tiles and their connectors) in teal, the inside
//! seen through the holes in sand, so each hole shows as the hollow tile it was cut from, and the holes' side
//! walls in the previews' dark outline colour, which draws each hollow tile's outline on the material.
//!
//! With a [`Texture`] (every shell [`crate::make_shell`] makes has one) the picture is the 2D previews' on the
//! surface: each solid tile in one of two teals and each hole in one of two sands, so that tiles of one kind
//! that meet at a tiling vertex differ (the tones of [`dualtile_tiling::tones`], two-coloured on the tiles laid
//! over the map, across a wrapping map's seam too), every solid tile outlined, the tiling vertices by a hole cut
//! marked in vermilion. The tiles are painted in the map's plane ([`Texture::paint`]); each pixel of the body is
//! looked up there through the uncut surface drawn into a second z-buffer with its map coordinates. A pixel where
//! the uncut surface lies in front of the body sees through a hole: it takes that hole's sand, shaded by the wall
//! behind it.
use dualtile_geom::raster::{Raster, Rgba};
use dualtile_geom::{BoundingBox, PeriodicPattern, Point, Polygon};
use dualtile_mesh::{Mesh, Vec3};
use dualtile_tiling::TileKind;
use dualtile_tiling::output::{HOLLOW_TONES, OUTLINE_RGBA, SOLID_RGBA, SOLID_TONES, VERTEX_RGBA};
use dualtile_tiling::tones::{contact_reach, pairs_around_sites, tone_rgba, touching_pairs, two_colour};
use tiny_skia::Pixmap;

use crate::{MappedSurface, ShellError};

/// What [`render_textured`] paints on the surface: the tiles in the map's plane with their tones.
#[derive(Debug, Clone)]
pub struct Texture {
    /// The surface before the cut, with its map: where each pixel is looked up.
    pub surface: MappedSurface,
    /// The solid tiles over the map with their tones, each once (on a wrapping map: centroid in `[0, period)`).
    pub solid_tiles: Vec<(Polygon, u8)>,
    /// The holes cut (`CutSurface::holes_uv`) with their tones.
    pub holes: Vec<(Polygon, u8)>,
    /// The tiling vertices by a hole cut, in the plane (`Shell::connector_uv`).
    pub vertices: Vec<Point>,
    /// The widest connector (mm): the vertex marks are a quarter of it.
    pub connector_mm: f64,
    /// Pairs of touching solid tiles, and of holes that met at a tiling vertex, left in one tone (an odd cycle
    /// around a wrapping map): 0 when every neighbour of one kind differs.
    pub conflicts: usize,
}

/// `polygons` (each once) and their copies one period either way on a wrapping map, for neighbour tests that must
/// see across the seam; index `k` of the result is a copy of `k % polygons.len()`.
fn with_seam_copies<T: Clone>(items: &[T], period: Option<f64>, shift: impl Fn(&T, f64) -> T) -> Vec<T> {
    match period {
        None => items.to_vec(),
        Some(p) => {
            [0.0, -p, p].iter().flat_map(|&d| items.iter().map(move |t| (t, d))).map(|(t, d)| shift(t, d)).collect()
        }
    }
}

/// Two-colours `n` items from pairs among their seam copies (index modulo `n`): a tile and its copy one period
/// round are one tile.
fn colour_wrapped(n: usize, pairs: Vec<(usize, usize)>) -> (Vec<u8>, usize) {
    let mut folded: Vec<(usize, usize)> = pairs
        .into_iter()
        .map(|(a, b)| (a % n.max(1), b % n.max(1)))
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    folded.sort_unstable();
    folded.dedup();
    let c = two_colour(n, &folded);
    (c.tones, c.conflicts)
}

impl Texture {
    /// The texture of a shell cut from `holes` (the holes cut, in the plane) over `surface`: `solid_tiles` is one
    /// period of the tiling's solid tiles as placed in the plane (with the pattern's `lattice`; empty when no
    /// tiling is known), `sites` the tiling vertices over the map, `vertices` those by a hole cut, and holes that
    /// come within `reach_mm` of one site meet there.
    pub fn new(
        surface: &MappedSurface,
        solid_tiles: &PeriodicPattern,
        holes: &[Polygon],
        sites: &[Point],
        vertices: &[Point],
        connector_mm: f64,
        reach_mm: f64,
    ) -> Self {
        let period = surface.u_period;
        let window = crate::uv_bounds(surface);
        let solids: Vec<Polygon> = if solid_tiles.islands.is_empty() {
            Vec::new()
        } else {
            solid_tiles
                .instances_within(window)
                .into_iter()
                .filter(|t| period.is_none_or(|p| (0.0..p).contains(&t.centroid().x)))
                .collect()
        };
        let moved = |t: &Polygon, d: f64| if d == 0.0 { t.clone() } else { t.translated(Point::new(d, 0.0)) };
        let copies = with_seam_copies(&solids, period, moved);
        let (solid_tones, solid_conflicts) =
            colour_wrapped(solids.len(), touching_pairs(&copies, contact_reach(&copies)));
        let hole_copies = with_seam_copies(holes, period, moved);
        let site_copies = with_seam_copies(sites, period, |s, d| *s + Point::new(d, 0.0));
        let reached: Vec<(Point, f64)> = site_copies.iter().map(|&s| (s, reach_mm)).collect();
        let (hole_tones, hole_conflicts) = colour_wrapped(holes.len(), pairs_around_sites(&hole_copies, &reached));
        Self {
            surface: surface.clone(),
            solid_tiles: solids.into_iter().zip(solid_tones).collect(),
            holes: holes.iter().cloned().zip(hole_tones).collect(),
            vertices: vertices.to_vec(),
            connector_mm,
            conflicts: solid_conflicts + hole_conflicts,
        }
    }

    /// The tiles painted in the map's plane at `px_per_mm` (at most [`TEXTURE_MAX_PX`] a side): the material
    /// between the tiles in the first teal, the solid tiles in their tones and outlined `outline_mm` wide, the
    /// holes in their sands, the tiling vertices as dots.
    pub fn paint(&self, px_per_mm: f64, outline_mm: f64) -> Result<Painted, ShellError> {
        let window = crate::uv_bounds(&self.surface);
        let view = window.expanded(outline_mm.max(1e-3));
        let px_per_mm = px_per_mm.min(f64::from(TEXTURE_MAX_PX) / view.size().max_element().max(1e-9));
        let mut raster = Raster::new(view, px_per_mm, SOLID_RGBA)
            .map_err(|e| ShellError::Internal(format!("the shell render's texture: {e}")))?;
        let shifts: Vec<f64> = self.surface.u_period.map_or(vec![0.0], |p| vec![-p, 0.0, p]);
        let placed = |t: &Polygon, d: f64| {
            let b = t.bbox();
            let b = BoundingBox { min: b.min + Point::new(d, 0.0), max: b.max + Point::new(d, 0.0) };
            b.overlaps(&view).then(|| if d == 0.0 { t.clone() } else { t.translated(Point::new(d, 0.0)) })
        };
        for &d in &shifts {
            for (tile, tone) in &self.solid_tiles {
                if let Some(t) = placed(tile, d) {
                    raster.fill_polygon(&t, tone_rgba(TileKind::Solid, *tone)).stroke_polygon(
                        &t,
                        OUTLINE_RGBA,
                        outline_mm,
                    );
                }
            }
        }
        for &d in &shifts {
            for (hole, tone) in &self.holes {
                if let Some(h) = placed(hole, d) {
                    raster.fill_polygon(&h, tone_rgba(TileKind::Hollow, *tone)).stroke_polygon(
                        &h,
                        OUTLINE_RGBA,
                        outline_mm,
                    );
                }
            }
        }
        let radius = (self.connector_mm / 4.0).max(1.5 * outline_mm);
        for &d in &shifts {
            for v in &self.vertices {
                raster.dot(*v + Point::new(d, 0.0), radius, VERTEX_RGBA);
            }
        }
        Ok(Painted { raster, top_left: Point::new(view.min.x, view.max.y) })
    }
}

/// [`Texture::paint`]'s picture and the plane point at its top-left corner.
#[derive(Debug, Clone)]
pub struct Painted {
    pub raster: Raster,
    pub top_left: Point,
}

impl Painted {
    /// The colour at map point `p`, if the picture covers it.
    pub fn at(&self, p: Point) -> Option<Rgba> {
        let ppm = self.raster.px_per_mm();
        let (x, y) = ((p.x - self.top_left.x) * ppm, (self.top_left.y - p.y) * ppm);
        if !(x >= 0.0 && y >= 0.0) {
            return None;
        }
        self.raster.pixel(x as u32, y as u32)
    }
}

/// Largest side of the texture [`render_textured`] paints (px).
pub const TEXTURE_MAX_PX: u32 = 4096;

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
    render_textured(mesh, size, mid_vertices, None)
}

/// [`render_png`] with each tile in its tone (see the module docs) when `texture` is given.
pub fn render_textured(
    mesh: &Mesh,
    size: u32,
    mid_vertices: Option<usize>,
    texture: Option<&Texture>,
) -> Result<Vec<u8>, ShellError> {
    let halves = mid_vertices.filter(|&n| n > 0 && mesh.vertices.len() == 2 * n);
    let size = size.clamp(32, 2048);
    let width = size * VIEWS.len() as u32;
    let mut pixmap =
        Pixmap::new(width, size).ok_or_else(|| ShellError::Internal("cannot allocate the render".into()))?;
    let data = pixmap.data_mut();
    for px in data.chunks_exact_mut(4) {
        px.copy_from_slice(&[BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 255]);
    }
    let Some(bounds) = mesh.bounds() else { return Err(ShellError::Internal("nothing to render".into())) };
    let center = bounds.center();
    let radius = (bounds.size().length() / 2.0).max(1e-9);
    let scale = f64::from(size) * 0.47 / radius;
    // The texture at twice the render's resolution where the map does not stretch; outlines about a pixel wide.
    let painted = match texture {
        Some(t) => Some((t, t.paint(2.0 * scale, 1.2 / scale)?)),
        None => None,
    };
    // The wall's thickness, for telling the uncut surface in front of the body (a hole) from the body's own sheet.
    let wall = halves.map_or(0.0, |half| {
        (0..half)
            .step_by((half / 64).max(1))
            .map(|i| (mesh.vertices[i] - mesh.vertices[i + half]).length())
            .fold(0.0, f64::max)
    });
    for (k, &(azimuth, elevation)) in VIEWS.iter().enumerate() {
        let (az, el) = (azimuth.to_radians(), elevation.to_radians());
        // Camera looks along -forward; right and up span the image.
        let forward = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
        let right = Vec3::Z.cross(forward).normalize_or(Vec3::X);
        let up = forward.cross(right);
        let light = (forward + up * 0.6 - right * 0.4).normalize();
        let x0 = f64::from(k as u32 * size) + f64::from(size) / 2.0;
        let y0 = f64::from(size) / 2.0;
        let project = |p: Vec3| {
            let d = p - center;
            [x0 + d.dot(right) * scale, y0 - d.dot(up) * scale, d.dot(forward)]
        };
        // The body: per pixel its depth, side and shade.
        let mut body: Vec<Option<(Side, f64)>> = vec![None; (size * size) as usize];
        let mut body_depth = vec![f64::NEG_INFINITY; (size * size) as usize];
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
            let shade = 0.35 + 0.65 * n.dot(light).max(0.0);
            raster(&mut body_depth, size, [project(a), project(b), project(c)], x0 - f64::from(size) / 2.0, |i, _| {
                body[i] = Some((side, shade));
            });
        }
        // The uncut surface: per pixel its depth and map point (both faces drawn).
        let mut uv: Vec<Option<Point>> = vec![None; (size * size) as usize];
        let mut uv_depth = vec![f64::NEG_INFINITY; (size * size) as usize];
        if let Some((t, _)) = &painted {
            let s = &t.surface;
            for tri in &s.mesh.triangles {
                let p = tri.map(|v| project(s.mesh.vertices[v as usize]));
                let q = tri.map(|v| Point::from_array(s.uv[v as usize]));
                raster(&mut uv_depth, size, p, x0 - f64::from(size) / 2.0, |i, w| {
                    uv[i] = Some(q[0] * w[0] + q[1] * w[1] + q[2] * w[2]);
                });
            }
        }
        let left = k as u32 * size;
        for y in 0..size {
            for x in 0..size {
                let i = (y * size + x) as usize;
                let Some((side, shade)) = body[i] else { continue };
                let looked_up = painted.as_ref().zip(uv[i]).and_then(|((_, map), p)| map.at(p)).map(rgb);
                let base = match (side, looked_up) {
                    (Side::Outer, Some(c)) if !is_hollow(c) => c,
                    // Through a hole of the sheet in front: that hole's sand on the wall behind.
                    (Side::Inner, Some(c)) if is_hollow(c) && uv_depth[i] > body_depth[i] + 0.5 * wall => c,
                    // The inside of a sheet seen directly (over a rim): its tiles as outside.
                    (Side::Inner, Some(c)) if !is_hollow(c) && uv_depth[i] <= body_depth[i] + 0.5 * wall => c,
                    (Side::Outer, None) => OUTER,
                    (Side::Inner, _) => INNER,
                    // A hole's edge on the outside (the texture is finer than the mesh) and the side walls.
                    (Side::Outer, Some(_)) | (Side::Wall, _) => WALL,
                };
                let colour = base.map(|c| (c * shade).clamp(0.0, 255.0) as u8);
                let j = (y * width + left + x) as usize;
                data[4 * j..4 * j + 4].copy_from_slice(&[colour[0], colour[1], colour[2], 255]);
            }
        }
    }
    pixmap.encode_png().map_err(|e| ShellError::Internal(format!("PNG encoding: {e}")))
}

/// Whether a texel is nearer a hollow tone than any other colour of the texture.
fn is_hollow(c: [f64; 3]) -> bool {
    let d = |t: Rgba| (0..3).map(|k| (c[k] - f64::from(t[k])).powi(2)).sum::<f64>();
    let hollow = HOLLOW_TONES.iter().map(|&t| d(t)).fold(f64::INFINITY, f64::min);
    [SOLID_TONES[0], SOLID_TONES[1], OUTLINE_RGBA, VERTEX_RGBA].iter().all(|&t| d(t) > hollow)
}

/// Rasterises one projected triangle into the `size`-square view whose left edge is at `x_left` (px), z-buffered
/// in `depth`: `hit(pixel index in the view, barycentric weights)` for each pixel where it is the nearest so far.
fn raster(depth: &mut [f64], size: u32, tri: [[f64; 3]; 3], x_left: f64, mut hit: impl FnMut(usize, [f64; 3])) {
    let tri = tri.map(|p| [p[0] - x_left, p[1], p[2]]);
    let last = f64::from(size - 1);
    let min_x = tri.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min).floor().max(0.0);
    let max_x = tri.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max).ceil().min(last);
    let min_y = tri.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min).floor().max(0.0);
    let max_y = tri.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max).ceil().min(last);
    if min_x > max_x || min_y > max_y {
        return;
    }
    let [a, b, c] = tri;
    let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if area.abs() < 1e-12 {
        return;
    }
    for y in min_y as i64..=max_y as i64 {
        for x in min_x as i64..=max_x as i64 {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let w0 = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) / area;
            let w1 = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9 {
                continue;
            }
            let z = w0 * a[2] + w1 * b[2] + w2 * c[2];
            let i = (y as u32 * size + x as u32) as usize;
            if z > depth[i] {
                depth[i] = z;
                hit(i, [w0, w1, w2]);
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
