//! Tutte's embedding: the boundary on a circle, every interior vertex at the average of its neighbours. With
//! uniform (positive) weights and a strictly convex boundary it is bijective for any triangulated disk (Tutte 1963,
//! Floater 2003), so ARAP starts from a valid map whatever the mesh.
use std::f64::consts::TAU;

use dualtile_mesh::Mesh;

use crate::ParamError;
use crate::solve::Spd;
use crate::topology::{NONE, neighbours};

/// uv per vertex. `boundary` is the disk's boundary loop, counter-clockwise; its vertices go on a circle of the
/// surface's area, spaced by their 3D edge lengths.
pub(crate) fn embed(mesh: &Mesh, boundary: &[u32]) -> Result<Vec<[f64; 2]>, ParamError> {
    let n = mesh.vertices.len();
    let mut uv = vec![[0.0; 2]; n];
    let radius = (mesh.surface_area() / std::f64::consts::PI).sqrt();
    let m = boundary.len();
    let lengths: Vec<f64> = (0..m)
        .map(|i| {
            let (a, b) = (boundary[i], boundary[(i + 1) % m]);
            mesh.vertices[a as usize].distance(mesh.vertices[b as usize])
        })
        .collect();
    let perimeter: f64 = lengths.iter().sum();
    let mut run = 0.0;
    for (i, &v) in boundary.iter().enumerate() {
        // Half arc length, half uniform: a very short seam edge still gets a visible share of the circle.
        let t = 0.5 * run / perimeter + 0.5 * i as f64 / m as f64;
        uv[v as usize] = [radius * (TAU * t).cos(), radius * (TAU * t).sin()];
        run += lengths[i];
    }
    let mut index = vec![NONE; n];
    let mut interior = 0u32;
    let on_boundary: Vec<bool> = {
        let mut b = vec![false; n];
        for &v in boundary {
            b[v as usize] = true;
        }
        b
    };
    for v in 0..n {
        if !on_boundary[v] {
            index[v] = interior;
            interior += 1;
        }
    }
    if interior == 0 {
        return Ok(uv);
    }
    let adj = neighbours(mesh);
    let mut entries = Vec::new();
    let mut bu = vec![0.0; interior as usize];
    let mut bv = vec![0.0; interior as usize];
    for v in 0..n {
        let i = index[v];
        if i == NONE {
            continue;
        }
        entries.push((i, i, adj[v].len() as f64));
        for &w in &adj[v] {
            let j = index[w as usize];
            if j == NONE {
                bu[i as usize] += uv[w as usize][0];
                bv[i as usize] += uv[w as usize][1];
            } else {
                entries.push((i, j, -1.0));
            }
        }
    }
    let spd = Spd::new(interior as usize, &entries)?;
    spd.solve2(&mut bu, &mut bv)?;
    for v in 0..n {
        if index[v] != NONE {
            uv[v] = [bu[index[v] as usize], bv[index[v] as usize]];
        }
    }
    Ok(uv)
}
