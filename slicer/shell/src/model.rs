//! A user's model in: read (OBJ/STL/3MF via dualtile-mesh), checked, and repaired where that is safe.
//!
//! Safe repairs: welding near-duplicate vertices, dropping degenerate and repeated faces, making the winding
//! consistent (flood fill over shared edges) and outward, filling small holes (at most [`SMALL_HOLE_EDGES`] edges)
//! with a fan, and fixing units a factor 1000 off. Refused: non-manifold edges, non-orientable surfaces, nothing
//! left after clean-up.
use std::collections::{HashMap, HashSet, VecDeque};
use std::path::Path;

use dualtile_mesh::{Mesh, Vec3};
use serde::Serialize;

use crate::ShellError;

/// Holes with at most this many edges are filled; bigger ones stay open boundaries.
pub const SMALL_HOLE_EDGES: usize = 8;
/// A model whose largest extent is below this (mm) is taken to be in metres.
pub const TOO_SMALL_MM: f64 = 2.0;
/// A model whose largest extent is above this (mm) is taken to be in micrometres.
pub const TOO_LARGE_MM: f64 = 5000.0;

/// What checking and repairing a model did.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ModelReport {
    pub merged_vertices: usize,
    pub degenerate_faces: usize,
    pub duplicate_faces: usize,
    pub flipped_faces: usize,
    pub filled_holes: usize,
    /// Boundary loops left open (too big to fill safely).
    pub open_boundaries: usize,
    /// Factor the model was scaled by to fix its units (1 when none).
    pub unit_scale: f64,
    pub triangles: usize,
}

/// Reads a model file and repairs it (see the module docs).
pub fn load_model(path: &Path) -> Result<(Mesh, ModelReport), ShellError> {
    let mesh = Mesh::read(path).map_err(|e| ShellError::Model(format!("{}: {e}", path.display())))?;
    repair(mesh).map_err(|e| match e {
        ShellError::Model(m) => ShellError::Model(format!("{}: {m}", path.display())),
        other => other,
    })
}

/// Checks and repairs a mesh.
pub fn repair(mut mesh: Mesh) -> Result<(Mesh, ModelReport), ShellError> {
    let mut report = ModelReport { unit_scale: 1.0, ..ModelReport::default() };
    let extent = mesh.bounds().map_or(0.0, |b| b.size().max_element());
    if extent <= 0.0 {
        return Err(ShellError::Model("the model has no extent".into()));
    }
    if extent < TOO_SMALL_MM {
        report.unit_scale = 1000.0;
    } else if extent > TOO_LARGE_MM {
        report.unit_scale = 0.001;
    }
    if report.unit_scale != 1.0 {
        mesh = mesh.scaled(Vec3::splat(report.unit_scale));
    }
    let cleanup = mesh.clean(1e-6 * extent * report.unit_scale);
    report.merged_vertices = cleanup.merged_vertices;
    report.degenerate_faces = cleanup.degenerate_triangles;
    report.duplicate_faces = cleanup.duplicate_triangles;
    if mesh.triangles.is_empty() {
        return Err(ShellError::Model("no triangles left after removing degenerate ones".into()));
    }
    let topology = mesh.topology();
    if topology.non_manifold_edges > 0 {
        return Err(ShellError::Model(format!(
            "{} edges are shared by more than two faces (non-manifold); fix the model in a mesh editor",
            topology.non_manifold_edges
        )));
    }
    report.flipped_faces = orient(&mut mesh)?;
    let (filled, open) = fill_small_holes(&mut mesh);
    report.filled_holes = filled;
    report.open_boundaries = open;
    if open == 0 && mesh.volume() < 0.0 {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
        report.flipped_faces = mesh.triangles.len() - report.flipped_faces;
    }
    report.triangles = mesh.triangles.len();
    Ok((mesh, report))
}

/// Makes every face agree with its neighbours, piece by piece (each piece follows its first face). Returns how
/// many faces were flipped; fails on a non-orientable surface.
fn orient(mesh: &mut Mesh) -> Result<usize, ShellError> {
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let runs = |t: &[u32; 3], a: u32, b: u32| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    let mut state: Vec<Option<bool>> = vec![None; mesh.triangles.len()];
    let mut flipped = 0;
    for seed in 0..mesh.triangles.len() {
        if state[seed].is_some() {
            continue;
        }
        state[seed] = Some(false);
        let mut queue = VecDeque::from([seed]);
        while let Some(f) = queue.pop_front() {
            let mut t = mesh.triangles[f];
            if state[f] == Some(true) {
                t.swap(1, 2);
            }
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                for &g in &by_edge[&(a.min(b), a.max(b))] {
                    if g == f {
                        continue;
                    }
                    // g agrees with f if it runs the shared edge b→a.
                    let needs_flip = runs(&mesh.triangles[g], a, b);
                    match state[g] {
                        None => {
                            state[g] = Some(needs_flip);
                            queue.push_back(g);
                        }
                        Some(s) if s != needs_flip => {
                            return Err(ShellError::Model(
                                "the surface is not orientable (it has no consistent inside and outside)".into(),
                            ));
                        }
                        Some(_) => {}
                    }
                }
            }
        }
    }
    for (t, s) in mesh.triangles.iter_mut().zip(&state) {
        if *s == Some(true) {
            t.swap(1, 2);
            flipped += 1;
        }
    }
    Ok(flipped)
}

/// Fills boundary loops of at most [`SMALL_HOLE_EDGES`] edges with a fan around their centroid.
fn fill_small_holes(mesh: &mut Mesh) -> (usize, usize) {
    let open = crate::thicken::open_edges(mesh);
    let mut next: HashMap<u32, u32> = HashMap::new();
    for &(a, b) in &open {
        next.insert(a, b);
    }
    let mut seen = HashSet::new();
    let (mut filled, mut left) = (0, 0);
    for &(start, _) in &open {
        if seen.contains(&start) {
            continue;
        }
        let mut ring = Vec::new();
        let mut v = start;
        while seen.insert(v) {
            ring.push(v);
            match next.get(&v) {
                Some(&w) => v = w,
                None => break,
            }
        }
        if ring.len() <= SMALL_HOLE_EDGES && ring.len() >= 3 {
            let centre = ring.iter().map(|&v| mesh.vertices[v as usize]).sum::<Vec3>() / ring.len() as f64;
            mesh.vertices.push(centre);
            let c = (mesh.vertices.len() - 1) as u32;
            for i in 0..ring.len() {
                // The boundary runs a→b in its face, so the patch runs b→a.
                mesh.triangles.push([ring[(i + 1) % ring.len()], ring[i], c]);
            }
            filled += 1;
        } else {
            left += 1;
        }
    }
    (filled, left)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualtile_mesh::shapes;

    #[test]
    fn flipped_faces_small_holes_and_metres_are_repaired() {
        let mut cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(0.05)); // 50 mm written in metres
        cube.triangles[3].swap(1, 2);
        cube.triangles.pop(); // a small hole: one triangle missing
        let (fixed, report) = repair(cube).unwrap();
        assert_eq!(report.unit_scale, 1000.0);
        assert_eq!(report.filled_holes, 1);
        assert!(report.flipped_faces >= 1);
        assert!(fixed.topology().is_closed_manifold(), "{:?}", fixed.topology());
        assert!((fixed.volume() - 125_000.0).abs() < 1e-6, "{}", fixed.volume());
    }

    #[test]
    fn inside_out_models_are_turned_and_non_manifold_ones_refused() {
        let mut cube = shapes::cuboid(Vec3::ZERO, Vec3::splat(10.0));
        for t in &mut cube.triangles {
            t.swap(1, 2);
        }
        let (fixed, _) = repair(cube.clone()).unwrap();
        assert!(fixed.volume() > 0.0);

        let mut fin = cube;
        fin.vertices.push(Vec3::new(5.0, 5.0, 30.0));
        let tip = (fin.vertices.len() - 1) as u32;
        let [a, b, _] = fin.triangles[0];
        fin.triangles.push([a, b, tip]);
        let err = repair(fin).unwrap_err().to_string();
        assert!(err.contains("non-manifold"), "{err}");
    }
}
