//! Cutting a closed genus-0 surface into a disk along a seam low on the model, then growing the seam where the
//! flattening is worst.
//!
//! The seam starts at the vertex furthest along the seam direction (the bottom) and runs a short way along the
//! cheapest edges, where an edge costs its length times `1 + seam_height_weight · height` (height 0 at the bottom,
//! 1 at the top), so it hugs the bottom. A sphere cut along a short slit cannot flatten without large stretch, so
//! while more than 5 % of the area is stretched beyond the target, a branch is added from the worst-stretched
//! vertex to the seam along the same cheapest edges (the cut-growing of Gu, Gortler, Hoppe 2002, "Geometry
//! images"), which bends the branches towards the bottom and the back of the model too. Branches joining the
//! seam keep it a tree, so the cut surface stays a disk.
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashSet};

use dualtile_mesh::{Mesh, Vec3};

use crate::topology::{cut, edge_key, neighbours};
use crate::{ParamError, ParamOptions, Parametrisation, flatten};

/// ARAP iterations of a flattening that only decides where the next seam branch goes.
const TRIAL_ITERATIONS: usize = 25;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    cost: f64,
    vertex: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.cost.total_cmp(&self.cost).then(other.vertex.cmp(&self.vertex))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

struct Graph<'a> {
    mesh: &'a Mesh,
    adj: Vec<Vec<u32>>,
    height: Vec<f64>,
    weight: f64,
}

impl Graph<'_> {
    fn cost(&self, a: u32, b: u32) -> f64 {
        let length = self.mesh.vertices[a as usize].distance(self.mesh.vertices[b as usize]);
        length * (1.0 + self.weight * 0.5 * (self.height[a as usize] + self.height[b as usize]))
    }

    /// The cheapest path from any of `sources` to the first vertex that `stop` accepts (given the vertex and the
    /// 3D length of its path), as vertices from the source to it.
    fn path(&self, sources: &[u32], mut stop: impl FnMut(u32, f64, usize) -> bool) -> Option<Vec<u32>> {
        let n = self.mesh.vertices.len();
        let mut best = vec![f64::INFINITY; n];
        let mut length = vec![0.0; n];
        let mut hops = vec![0usize; n];
        let mut previous = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            best[s as usize] = 0.0;
            heap.push(Entry { cost: 0.0, vertex: s });
        }
        while let Some(Entry { cost, vertex }) = heap.pop() {
            let v = vertex as usize;
            if cost > best[v] {
                continue;
            }
            if stop(vertex, length[v], hops[v]) {
                let mut path = vec![vertex];
                let mut at = vertex;
                while previous[at as usize] != u32::MAX {
                    at = previous[at as usize];
                    path.push(at);
                }
                path.reverse();
                return Some(path);
            }
            for &w in &self.adj[v] {
                let c = cost + self.cost(vertex, w);
                if c < best[w as usize] {
                    best[w as usize] = c;
                    previous[w as usize] = vertex;
                    length[w as usize] = length[v] + self.mesh.vertices[v].distance(self.mesh.vertices[w as usize]);
                    hops[w as usize] = hops[v] + 1;
                    heap.push(Entry { cost: c, vertex: w });
                }
            }
        }
        None
    }
}

struct Seam {
    edges: HashSet<(u32, u32)>,
    vertices: Vec<u32>,
    member: Vec<bool>,
}

impl Seam {
    fn add(&mut self, path: &[u32]) {
        for w in path.windows(2) {
            self.edges.insert(edge_key(w[0], w[1]));
        }
        for &v in path {
            if !self.member[v as usize] {
                self.member[v as usize] = true;
                self.vertices.push(v);
            }
        }
    }

    fn list(&self) -> Vec<[u32; 2]> {
        let mut edges: Vec<[u32; 2]> = self.edges.iter().map(|&(a, b)| [a, b]).collect();
        edges.sort_unstable();
        edges
    }
}

pub(crate) fn parametrise_closed(mesh: &Mesh, options: &ParamOptions) -> Result<Parametrisation, ParamError> {
    let dir = Vec3::from_array(options.seam_direction).normalize();
    let used: Vec<bool> = {
        let mut u = vec![false; mesh.vertices.len()];
        for &v in mesh.triangles.iter().flatten() {
            u[v as usize] = true;
        }
        u
    };
    let depth: Vec<f64> = mesh.vertices.iter().map(|p| p.dot(dir)).collect();
    let (lo, hi) = depth
        .iter()
        .zip(&used)
        .filter(|(_, u)| **u)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (&d, _)| (lo.min(d), hi.max(d)));
    let range = (hi - lo).max(f64::MIN_POSITIVE);
    let bottom = (0..mesh.vertices.len())
        .filter(|&v| used[v])
        .max_by(|&a, &b| depth[a].total_cmp(&depth[b]).then(b.cmp(&a)))
        .ok_or(ParamError::Empty)? as u32;
    let graph = Graph {
        mesh,
        adj: neighbours(mesh),
        height: depth.iter().map(|d| (hi - d) / range).collect(),
        weight: options.seam_height_weight,
    };
    // The first cut runs from the bottom to the top: a closed surface needs a cut through its extremes to open
    // up (a sphere's half meridian), and the height cost keeps it on the low, cheap side where it has a choice.
    let top = (0..mesh.vertices.len())
        .filter(|&v| used[v])
        .min_by(|&a, &b| depth[a].total_cmp(&depth[b]).then(a.cmp(&b)))
        .ok_or(ParamError::Empty)? as u32;
    let first = graph
        .path(&[bottom], |v, _, hops| v == top && hops >= 2)
        .or_else(|| graph.path(&[bottom], |_, _, hops| hops >= 2))
        .ok_or_else(|| ParamError::Solver("no seam of two edges from the bottom vertex".into()))?;
    let mut seam = Seam { edges: HashSet::new(), vertices: Vec::new(), member: vec![false; mesh.vertices.len()] };
    seam.add(&first);
    // Trial flattenings only have to show where the stretch is: a few ARAP iterations do; the last one runs fully.
    let mut trial = options.clone();
    trial.arap_iterations = options.arap_iterations.min(TRIAL_ITERATIONS);
    let mut result = flatten(mesh, cut(mesh, &seam.edges), seam.list(), &trial)?;
    for _ in 0..options.max_seam_branches {
        if result.summary.stretch_p95 <= options.target_stretch {
            break;
        }
        // The worst vertex: the largest stretch of a triangle around it, among vertices off the seam.
        let mut score = vec![0.0f64; mesh.vertices.len()];
        for (t, d) in result.mesh.triangles.iter().zip(&result.distortion) {
            for &v in t {
                let o = result.vertex_origin[v as usize] as usize;
                score[o] = score[o].max(d.stretch());
            }
        }
        let Some(worst) = (0..mesh.vertices.len())
            .filter(|&v| used[v] && !seam.member[v])
            .max_by(|&a, &b| score[a].total_cmp(&score[b]).then(b.cmp(&a)))
        else {
            break;
        };
        let Some(branch) = graph.path(&seam.vertices, |v, _, _| v as usize == worst) else { break };
        seam.add(&branch);
        let next = flatten(mesh, cut(mesh, &seam.edges), seam.list(), &trial)?;
        let gain = 1.0 - next.summary.stretch_p95 / result.summary.stretch_p95;
        result = next;
        // A sphere cannot flatten isometrically however it is cut: past some point more seam buys little.
        if gain < options.min_branch_gain {
            break;
        }
    }
    // A trial that stopped before its limit has converged: running it again in full would repeat it.
    if trial.arap_iterations < options.arap_iterations && result.arap_iterations >= trial.arap_iterations {
        result = flatten(mesh, cut(mesh, &seam.edges), seam.list(), options)?;
    }
    Ok(result)
}
