//! A user's model as a [`MappedSurface`]: repaired (see [`crate::load_model`]), flattened by
//! `dualtile_param::parametrise` (ARAP from Tutte; a closed genus-0 model is first cut open along a seam on the
//! side the user names), and closed again after the cut.
//!
//! The pattern is not periodic across a closed model's seam, so no hole may touch it: the cut keeps solid
//! [`crate::CutOptions::margin_mm`] (at least one connector width, see [`make_model_shell`]) between every hole and
//! the map's outline, and counts the holes left solid for it. After the cut, the two sides of the seam are the
//! same curve in 3D but carry different points (each side was re-triangulated on its own); [`zip_seams`] splits
//! each side's boundary edges at the other side's points and welds the twins, so the mid-surface is closed again
//! before it is thickened.
use std::collections::HashMap;
use std::time::Instant;

use dualtile_geom::{Point, Polygon, segment_distance};
use dualtile_mesh::{Mesh, Vec3};
use dualtile_param::{ParamOptions, parametrise};
use dualtile_tiling::Tiling;
use serde::Serialize;

use crate::{MappedSurface, ModelReport, Shell, ShellError, ShellOptions, make_shell};

/// Seam twins closer than this in 3D are one point (mm). Twins differ by the boolean grid's rounding
/// (`dualtile_geom::tolerance::GRID_MM`, 0.1 µm in the plane) times the map's stretch; 5 µm is far above that,
/// and four times below the shortest ring segment the cut keeps (20 µm), so distinct points are never merged.
pub const SEAM_ZIP_MM: f64 = 5.0e-3;

/// The cut's anisotropy limit on a model's map is raised to at least this (a right angle may open or close by up to
/// about 37° under a hole, against 17° at the cut's default 1.35). The limit is a matter of looks only: bridges are
/// widened for the smallest stretch under each hole whatever the anisotropy ([`crate::CutOptions::bridge_mm`]), so
/// the wall and connector checks hold at any limit. A closed model cut open along a seam tree cannot flatten much
/// better, and on `models/pebble.obj` (60 tiles) the area left uncut is 42 % at 1.6, 16 % at 1.8, 7 % at 1.9 and
/// 3 % at 2.0; shell.json's `distortion_cut_faces` reports what the holes actually sit on (21° on average there).
pub const MODEL_MAX_ANISOTROPY: f64 = 2.0;

/// A model must be at least this many walls across to carry holes.
pub const MIN_WALLS_ACROSS: f64 = 10.0;

/// What mapping a model did, for shell.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelSummary {
    /// Closed (cut open along a seam) or open (a disk, mapped as it is).
    pub closed: bool,
    pub seam_direction: [f64; 3],
    /// Edges of the input mesh the seam runs along (0 for an open model).
    pub seam_edges: usize,
    pub seam_length_mm: f64,
    pub input_triangles: usize,
    /// The flattening's own distortion report, per face of the input mesh, summarised.
    pub parametrisation: dualtile_param::DistortionSummary,
    pub arap_iterations: usize,
    pub parametrise_s: f64,
    /// What checking and repairing the model file did, when it came from a file.
    pub repair: Option<ModelReport>,
}

/// A model with its map.
#[derive(Debug, Clone)]
pub struct ModelSurface {
    pub surface: MappedSurface,
    pub summary: ModelSummary,
}

/// The flattening options models are mapped with: the parametrisation's defaults, but the seam keeps growing
/// branches (up to 12, until 95 % of the area stretches less than 1.25) even when one branch gains little. A
/// closed model cut along one bottom-to-top path flattens with a median angle distortion near 26°, and holes are
/// only cut where the map is within the cut's anisotropy limit (1.35, about 17°); twelve branches raise the area
/// fit for holes on a pebble from about a fifth to over a third, for two to three times the flattening time.
pub fn model_param_options() -> ParamOptions {
    let mut options = ParamOptions::default();
    options.max_seam_branches = 12;
    options.target_stretch = 1.25;
    options.min_branch_gain = 0.0;
    options
}

/// Reads a seam direction: `-z` (the bottom, the default), `+x`, `y`, `bottom`, `top`, or three numbers `x,y,z`.
pub fn parse_seam_direction(text: &str) -> Result<[f64; 3], ShellError> {
    let t = text.trim().to_ascii_lowercase();
    let axis = |sign: f64, c: &str| -> Option<[f64; 3]> {
        match c {
            "x" => Some([sign, 0.0, 0.0]),
            "y" => Some([0.0, sign, 0.0]),
            "z" => Some([0.0, 0.0, sign]),
            _ => None,
        }
    };
    let named = match t.as_str() {
        "bottom" => Some([0.0, 0.0, -1.0]),
        "top" => Some([0.0, 0.0, 1.0]),
        _ => match t.strip_prefix('-') {
            Some(rest) => axis(-1.0, rest),
            None => axis(1.0, t.strip_prefix('+').unwrap_or(&t)),
        },
    };
    if let Some(d) = named {
        return Ok(d);
    }
    let parts: Vec<&str> = t.split(',').map(str::trim).collect();
    let bad = || {
        ShellError::Options(format!(
            "seam direction {text:?}: expected an axis such as -z (the bottom), +x, y, or three numbers x,y,z"
        ))
    };
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut d = [0.0; 3];
    for (slot, part) in d.iter_mut().zip(&parts) {
        *slot = part.parse::<f64>().map_err(|_| bad())?;
    }
    let length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if !(length.is_finite() && length > 1e-12) {
        return Err(ShellError::Options(format!("seam direction {text:?} has no length")));
    }
    Ok(d.map(|c| c / length))
}

/// Maps a repaired model (see [`crate::repair`]) onto the plane. `wall_mm` only sets the smallest model accepted.
pub fn map_model(
    mesh: &Mesh,
    repair: Option<ModelReport>,
    param: &ParamOptions,
    wall_mm: f64,
) -> Result<ModelSurface, ShellError> {
    let extent = mesh.bounds().map_or(0.0, |b| b.size().max_element());
    let needed = MIN_WALLS_ACROSS * wall_mm;
    if extent < needed {
        let scaled = repair
            .as_ref()
            .filter(|r| r.unit_scale != 1.0)
            .map(|r| format!(" after scaling it by {} to fix its units", r.unit_scale))
            .unwrap_or_default();
        return Err(ShellError::Model(format!(
            "the model is {extent:.3} mm across{scaled}: a shell with a {wall_mm} mm wall and holes through it needs \
             at least {needed} mm; scale the model up (its units may be off by more than a factor 1000)"
        )));
    }
    let started = Instant::now();
    let p = parametrise(mesh, param).map_err(|e| ShellError::Surface(format!("cannot flatten the model: {e}")))?;
    let parametrise_s = started.elapsed().as_secs_f64();
    let closed = !p.seam.is_empty();
    let seam_length_mm: f64 =
        p.seam.iter().map(|&[a, b]| mesh.vertices[a as usize].distance(mesh.vertices[b as usize])).sum();
    let seams = if closed {
        vec![format!(
            "cut seam along {} edges ({seam_length_mm:.1} mm) on the {} side; holes keep clear of it",
            p.seam.len(),
            describe(param.seam_direction)
        )]
    } else {
        vec!["none: the model is open (a disk), its rim bounds the map".to_owned()]
    };
    let surface = MappedSurface {
        mesh: p.mesh.clone(),
        uv: p.uv.clone(),
        u_period: None,
        boundary_loops: usize::from(!closed),
        seams,
    };
    surface.validate()?;
    let summary = ModelSummary {
        closed,
        seam_direction: param.seam_direction,
        seam_edges: p.seam.len(),
        seam_length_mm,
        input_triangles: mesh.triangles.len(),
        parametrisation: p.summary,
        arap_iterations: p.arap_iterations,
        parametrise_s,
        repair,
    };
    Ok(ModelSurface { surface, summary })
}

fn describe(d: [f64; 3]) -> String {
    let names = [("+x", [1.0, 0.0, 0.0]), ("-x", [-1.0, 0.0, 0.0]), ("+y", [0.0, 1.0, 0.0])];
    let more = [("-y", [0.0, -1.0, 0.0]), ("+z (top)", [0.0, 0.0, 1.0]), ("-z (bottom)", [0.0, 0.0, -1.0])];
    let length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(f64::MIN_POSITIVE);
    names
        .iter()
        .chain(&more)
        .find(|(_, a)| (0..3).all(|k| (d[k] / length - a[k]).abs() < 1e-9))
        .map_or_else(|| format!("({:.2}, {:.2}, {:.2})", d[0], d[1], d[2]), |(n, _)| (*n).to_owned())
}

/// Lays `tiling` over a mapped model, cuts and thickens it. A closed model keeps solid at least one connector
/// width (and `options.cut.margin_mm`) around its seam; holes may sit where the map is up to
/// [`MODEL_MAX_ANISOTROPY`] anisotropic (or `options.cut.max_anisotropy`, if higher).
pub fn make_model_shell(model: &ModelSurface, tiling: &Tiling, options: &ShellOptions) -> Result<Shell, ShellError> {
    let mut shell = make_shell(&model.surface, tiling, &model_shell_options(options))?;
    shell.report.model = Some(model.summary.clone());
    Ok(shell)
}

/// `options` as a model's shell is cut with (see [`make_model_shell`]): solid kept along the seam for at least
/// one connector width, holes allowed up to [`MODEL_MAX_ANISOTROPY`]. The FEM loop re-cuts a model with these too
/// ([`crate::optimize_model_shell`]).
pub fn model_shell_options(options: &ShellOptions) -> ShellOptions {
    let mut options = options.clone();
    options.cut.margin_mm = options.cut.margin_mm.max(options.connector_width_mm);
    options.cut.max_anisotropy = options.cut.max_anisotropy.max(MODEL_MAX_ANISOTROPY);
    options
}

/// Closes the cut surface along the map's seam: boundary edges of `mesh` that lie on the outline of `surface`'s
/// map in 3D (the two sides of a cut seam) are split at the boundary vertices of the other side that lie on them
/// (within [`SEAM_ZIP_MM`]), then coincident boundary vertices there are welded. Boundaries elsewhere (the holes)
/// are left alone. Faces that collapse are dropped. Returns how many vertices were welded away.
pub fn zip_seams(mesh: &mut Mesh, surface: &MappedSurface) -> usize {
    let seam: Vec<(Vec3, Vec3)> = crate::thicken::open_edges(&surface.mesh)
        .into_iter()
        .map(|(a, b)| (surface.mesh.vertices[a as usize], surface.mesh.vertices[b as usize]))
        .collect();
    zip_along(mesh, seam)
}

/// [`zip_seams`] for the seams between the charts of a wrapping map (a surface of revolution's caps and band,
/// see [`MappedSurface::outline_edges`]); its rims and its wrap are left alone. Returns the vertices welded away.
pub fn zip_chart_seams(mesh: &mut Mesh, surface: &MappedSurface) -> usize {
    let (_, seams) = surface.outline_edges();
    let seam: Vec<(Vec3, Vec3)> = seams
        .into_iter()
        .map(|(a, b)| (surface.mesh.vertices[a as usize], surface.mesh.vertices[b as usize]))
        .collect();
    zip_along(mesh, seam)
}

fn zip_along(mesh: &mut Mesh, seam: Vec<(Vec3, Vec3)>) -> usize {
    if seam.is_empty() {
        return 0;
    }
    let seam = EdgeGrid::new(seam);
    for _ in 0..8 {
        let ears = drop_folded_ears(mesh, &seam);
        if split_at_twins(mesh, &seam) == 0 && ears == 0 {
            break;
        }
    }
    weld_boundary(mesh, &seam)
}

fn open_edges(mesh: &Mesh) -> Vec<(u32, u32, usize)> {
    let mut directed: HashMap<(u32, u32), usize> = HashMap::with_capacity(mesh.triangles.len() * 3);
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]), f);
        }
    }
    let mut open: Vec<(u32, u32, usize)> = directed
        .iter()
        .filter(|((a, b), _)| !directed.contains_key(&(*b, *a)))
        .map(|(&(a, b), &f)| (a, b, f))
        .collect();
    open.sort_unstable();
    open
}

/// A uniform grid over segments' boxes.
struct EdgeGrid {
    segments: Vec<(Vec3, Vec3)>,
    cell: f64,
    cells: HashMap<[i64; 3], Vec<usize>>,
}

impl EdgeGrid {
    fn key(&self, p: Vec3) -> [i64; 3] {
        [p.x, p.y, p.z].map(|c| (c / self.cell).floor() as i64)
    }

    fn new(segments: Vec<(Vec3, Vec3)>) -> Self {
        let mean = segments.iter().map(|(a, b)| a.distance(*b)).sum::<f64>() / segments.len().max(1) as f64;
        let mut grid = Self { segments, cell: mean.max(10.0 * SEAM_ZIP_MM), cells: HashMap::new() };
        for i in 0..grid.segments.len() {
            let (pa, pb) = grid.segments[i];
            let lo = grid.key(pa.min(pb) - Vec3::splat(SEAM_ZIP_MM));
            let hi = grid.key(pa.max(pb) + Vec3::splat(SEAM_ZIP_MM));
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        grid.cells.entry([x, y, z]).or_default().push(i);
                    }
                }
            }
        }
        grid
    }

    fn near(&self, p: Vec3) -> &[usize] {
        self.cells.get(&self.key(p)).map_or(&[], Vec::as_slice)
    }

    /// Whether `p` is within [`SEAM_ZIP_MM`] of a segment.
    fn touches(&self, p: Vec3) -> bool {
        self.near(p).iter().any(|&i| {
            let (a, b) = self.segments[i];
            let d = b - a;
            let t = if d.length_squared() > 0.0 { ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            p.distance(a + d * t) <= SEAM_ZIP_MM
        })
    }
}

/// Drops faces with all three corners on the seam and no width in 3D: where the seam turns back (at a tip of the
/// seam tree) the map opens it to an angle that one face of the re-triangulation can span, and that face folds
/// flat onto the seam in 3D. Without it, its two seam edges zip together. Returns how many were dropped.
fn drop_folded_ears(mesh: &mut Mesh, seam: &EdgeGrid) -> usize {
    let before = mesh.triangles.len();
    let vertices = &mesh.vertices;
    mesh.triangles.retain(|t| {
        let [a, b, c] = t.map(|v| vertices[v as usize]);
        let longest = a.distance(b).max(b.distance(c)).max(c.distance(a));
        let height = (b - a).cross(c - a).length() / longest.max(f64::MIN_POSITIVE);
        !(height <= SEAM_ZIP_MM && [a, b, c].iter().all(|&p| seam.touches(p)))
    });
    before - mesh.triangles.len()
}

/// One pass of splitting boundary edges at boundary vertices lying on them. Returns the splits made.
fn split_at_twins(mesh: &mut Mesh, seam: &EdgeGrid) -> usize {
    let on_seam = |v: u32| seam.touches(mesh.vertices[v as usize]);
    let edges: Vec<(u32, u32, usize)> =
        open_edges(mesh).into_iter().filter(|&(a, b, _)| on_seam(a) && on_seam(b)).collect();
    if edges.is_empty() {
        return 0;
    }
    let grid =
        EdgeGrid::new(edges.iter().map(|&(a, b, _)| (mesh.vertices[a as usize], mesh.vertices[b as usize])).collect());
    let mut vertices: Vec<u32> = edges.iter().map(|e| e.0).collect();
    vertices.sort_unstable();
    vertices.dedup();
    // Per edge (index into `edges`): the points to insert, by their position along it.
    let mut inserts: HashMap<usize, Vec<(f64, u32)>> = HashMap::new();
    for &v in &vertices {
        let p = mesh.vertices[v as usize];
        for &i in grid.near(p) {
            let (a, b, _) = edges[i];
            if a == v || b == v {
                continue;
            }
            let (pa, pb) = (mesh.vertices[a as usize], mesh.vertices[b as usize]);
            let d = pb - pa;
            let length2 = d.length_squared();
            if length2 <= 0.0 || p.distance(pa) <= SEAM_ZIP_MM || p.distance(pb) <= SEAM_ZIP_MM {
                continue;
            }
            let t = (p - pa).dot(d) / length2;
            if t > 0.0 && t < 1.0 && p.distance(pa + d * t) <= SEAM_ZIP_MM {
                inserts.entry(i).or_default().push((t, v));
            }
        }
    }
    let mut splits = 0;
    // A face with two open edges (at a seam's tip) is split for one of them per pass; the next pass sees the rest.
    let mut touched = vec![false; mesh.triangles.len()];
    let mut keys: Vec<usize> = inserts.keys().copied().collect();
    keys.sort_unstable();
    for i in keys {
        let (a, b, f) = edges[i];
        let mut points = inserts.remove(&i).unwrap_or_default();
        points.sort_by(|x, y| x.0.total_cmp(&y.0));
        // Points of the other side that coincide with each other are one insertion (they are welded later).
        let mut chain: Vec<u32> = vec![a];
        for (_, v) in points {
            let last = mesh.vertices[*chain.last().expect("starts with a") as usize];
            if last.distance(mesh.vertices[v as usize]) > SEAM_ZIP_MM {
                chain.push(v);
            }
        }
        if chain.len() == 1 || touched[f] {
            continue;
        }
        touched[f] = true;
        chain.push(b);
        let t = mesh.triangles[f];
        let Some(k) = (0..3).find(|&k| t[k] == a && t[(k + 1) % 3] == b) else { continue };
        let c = t[(k + 2) % 3];
        mesh.triangles[f] = [chain[0], chain[1], c];
        for w in chain[1..].windows(2) {
            mesh.triangles.push([w[0], w[1], c]);
        }
        splits += chain.len() - 2;
    }
    splits
}

/// Welds boundary vertices within [`SEAM_ZIP_MM`] of each other and drops faces that collapse.
fn weld_boundary(mesh: &mut Mesh, seam: &EdgeGrid) -> usize {
    let edges = open_edges(mesh);
    let mut boundary: Vec<u32> =
        edges.iter().flat_map(|e| [e.0, e.1]).filter(|&v| seam.touches(mesh.vertices[v as usize])).collect();
    boundary.sort_unstable();
    boundary.dedup();
    let cell = 2.0 * SEAM_ZIP_MM;
    let key = |p: Vec3| [p.x, p.y, p.z].map(|c| (c / cell).floor() as i64);
    let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for &v in &boundary {
        cells.entry(key(mesh.vertices[v as usize])).or_default().push(v);
    }
    let mut target: Vec<u32> = (0..mesh.vertices.len() as u32).collect();
    let find = |target: &mut Vec<u32>, mut x: u32| {
        while target[x as usize] != x {
            target[x as usize] = target[target[x as usize] as usize];
            x = target[x as usize];
        }
        x
    };
    for &v in &boundary {
        let p = mesh.vertices[v as usize];
        let k = key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = cells.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) else { continue };
                    for &w in list {
                        if w != v && mesh.vertices[w as usize].distance(p) <= SEAM_ZIP_MM {
                            let (rv, rw) = (find(&mut target, v), find(&mut target, w));
                            if rv != rw {
                                target[rv.max(rw) as usize] = rv.min(rw);
                            }
                        }
                    }
                }
            }
        }
    }
    let mut welded = 0;
    for v in 0..mesh.vertices.len() as u32 {
        if find(&mut target, v) != v {
            welded += 1;
        }
    }
    if welded == 0 {
        return 0;
    }
    for t in &mut mesh.triangles {
        for x in t.iter_mut() {
            *x = find(&mut target, *x);
        }
    }
    mesh.triangles.retain(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    welded
}

/// A map's outline in the plane (its boundary edges), in a grid, for keeping holes clear of it.
#[derive(Debug)]
pub(crate) struct Outline {
    segments: Vec<(Point, Point)>,
    cell: f64,
    cells: HashMap<(i64, i64), Vec<u32>>,
}

impl Outline {
    pub(crate) fn new(surface: &MappedSurface) -> Self {
        let uv = |v: u32| Point::from_array(surface.uv[v as usize]);
        let segments: Vec<(Point, Point)> =
            crate::thicken::open_edges(&surface.mesh).into_iter().map(|(a, b)| (uv(a), uv(b))).collect();
        let mean = segments.iter().map(|(a, b)| a.distance(*b)).sum::<f64>() / segments.len().max(1) as f64;
        let mut outline = Self { segments, cell: mean.max(1e-3) * 2.0, cells: HashMap::new() };
        for (i, &(a, b)) in outline.segments.iter().enumerate() {
            let (lo, hi) = (outline.key(a.min(b)), outline.key(a.max(b)));
            for x in lo.0..=hi.0 {
                for y in lo.1..=hi.1 {
                    outline.cells.entry((x, y)).or_default().push(i as u32);
                }
            }
        }
        outline
    }

    fn key(&self, p: Point) -> (i64, i64) {
        ((p.x / self.cell).floor() as i64, (p.y / self.cell).floor() as i64)
    }

    /// No outline segment comes within `margin` of the hole, or inside it.
    pub(crate) fn clear(&self, hole: &Polygon, margin: f64) -> bool {
        let bbox = hole.bbox().expanded(margin);
        let (lo, hi) = (self.key(bbox.min), self.key(bbox.max));
        let mut near: Vec<u32> = Vec::new();
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                if let Some(list) = self.cells.get(&(x, y)) {
                    near.extend(list);
                }
            }
        }
        near.sort_unstable();
        near.dedup();
        near.iter().all(|&i| {
            let (a, b) = self.segments[i as usize];
            !hole.contains(a) && hole.edges().all(|(p, q)| segment_distance(a, b, p, q) >= margin)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seam_directions_parse_as_axes_words_or_vectors() {
        assert_eq!(parse_seam_direction("-z").unwrap(), [0.0, 0.0, -1.0]);
        assert_eq!(parse_seam_direction("+X").unwrap(), [1.0, 0.0, 0.0]);
        assert_eq!(parse_seam_direction("y").unwrap(), [0.0, 1.0, 0.0]);
        assert_eq!(parse_seam_direction("bottom").unwrap(), [0.0, 0.0, -1.0]);
        let d = parse_seam_direction("1, 0, -1").unwrap();
        assert!((d[0] - 0.5f64.sqrt()).abs() < 1e-12 && (d[2] + 0.5f64.sqrt()).abs() < 1e-12, "{d:?}");
        for bad in ["sideways", "1,2", "0,0,0", "+w", "1,x,2"] {
            let err = parse_seam_direction(bad).unwrap_err().to_string();
            assert!(err.contains("seam direction"), "{bad}: {err}");
        }
    }

    /// Two triangles of a square, cut apart along the diagonal, with one extra point on one side only: zipping
    /// closes the diagonal (only the square's rim stays open) and welds the two corner copies.
    #[test]
    fn zipping_closes_a_cut_with_points_on_one_side_only() {
        let v = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(10.0, 10.0, 0.0),
            // The other side's copies of 0 and 2, and a midpoint of the diagonal on that side.
            Vec3::new(0.0, 0.0, 1e-4),
            Vec3::new(10.0, 10.0, 0.0),
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::new(4.0, 4.0, 0.0),
        ];
        let mut mesh = Mesh { vertices: v, triangles: vec![[0, 1, 2], [4, 5, 6], [6, 5, 3]] };
        // The map before the cut: the same square cut along its diagonal, so the diagonal is on its outline.
        let before = Mesh { vertices: mesh.vertices[..6].to_vec(), triangles: vec![[0, 1, 2], [4, 5, 3]] };
        let uv = before.vertices.iter().map(|p| [p.x, p.y]).collect();
        let surface = MappedSurface { mesh: before, uv, u_period: None, boundary_loops: 0, seams: Vec::new() };
        let welded = zip_seams(&mut mesh, &surface);
        assert_eq!(welded, 2);
        let open = open_edges(&mesh);
        assert_eq!(open.len(), 4, "only the rim stays open: {open:?}");
        let topology = mesh.topology();
        assert_eq!(topology.non_manifold_edges, 0);
        assert_eq!(topology.misoriented_edges, 0);
    }
}
