//! Test geometry: structured boxes and spheres. Real inputs come from the shell stage; these let the solver be
//! verified against closed forms on its own.
use crate::mesh::TetMesh;
use crate::shell::SurfaceMesh;

/// An axis-aligned box of `size` split into `div` hexahedra, each cut into six tetrahedra around its main diagonal
/// (Kuhn split: every hexahedron uses the same diagonal direction, so neighbours' face diagonals agree).
pub fn box_mesh(origin: [f64; 3], size: [f64; 3], div: [usize; 3]) -> TetMesh {
    const PERMS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    let [nx, ny, nz] = div.map(|d| d.max(1));
    let id = |i: usize, j: usize, k: usize| (i + (nx + 1) * (j + (ny + 1) * k)) as u32;
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push([
                    origin[0] + size[0] * i as f64 / nx as f64,
                    origin[1] + size[1] * j as f64 / ny as f64,
                    origin[2] + size[2] * k as f64 / nz as f64,
                ]);
            }
        }
    }
    let mut tets = Vec::with_capacity(6 * nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                for p in PERMS {
                    let mut c = [i, j, k];
                    let mut tet = [id(c[0], c[1], c[2]); 4];
                    for (s, &axis) in p.iter().enumerate() {
                        c[axis] += 1;
                        tet[s + 1] = id(c[0], c[1], c[2]);
                    }
                    tets.push(tet);
                }
            }
        }
    }
    TetMesh::new(nodes, tets).expect("a box of positive size has no degenerate tetrahedra")
}

/// A sphere of `radius` about the origin: an icosahedron subdivided `levels` times and projected, triangles
/// oriented outward.
pub fn icosphere(radius: f64, levels: usize) -> SurfaceMesh {
    let t = f64::midpoint(1.0, 5f64.sqrt());
    let mut p: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        let mut midpoint = |a: u32, b: u32, p: &mut Vec<[f64; 3]>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (x, y) = (p[a as usize], p[b as usize]);
                p.push([0.5 * (x[0] + y[0]), 0.5 * (x[1] + y[1]), 0.5 * (x[2] + y[2])]);
                (p.len() - 1) as u32
            })
        };
        for [a, b, c] in tris {
            let ab = midpoint(a, b, &mut p);
            let bc = midpoint(b, c, &mut p);
            let ca = midpoint(c, a, &mut p);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    for q in &mut p {
        let n = crate::element::norm(*q);
        *q = q.map(|c| c * radius / n);
    }
    SurfaceMesh { positions: p, triangles: tris }
}

/// A structured grid mid-surface on `[0, lx] × [0, ly]` at z = 0, mapped through `map` (so a curved shell is a
/// grid too). Triangles are counter-clockwise seen from +z before mapping.
pub fn grid_surface(nx: usize, ny: usize, lx: f64, ly: f64, map: impl Fn([f64; 3]) -> [f64; 3]) -> SurfaceMesh {
    let (nx, ny) = (nx.max(1), ny.max(1));
    let mut positions = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            positions.push(map([lx * i as f64 / nx as f64, ly * j as f64 / ny as f64, 0.0]));
        }
    }
    let id = |i: usize, j: usize| (i + (nx + 1) * j) as u32;
    let mut triangles = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            // Alternate the diagonal so the grid has no preferred direction.
            if (i + j) % 2 == 0 {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            } else {
                triangles.push([id(i, j), id(i + 1, j), id(i, j + 1)]);
                triangles.push([id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    SurfaceMesh { positions, triangles }
}

/// A half-cylinder shell (radius `r`, length `len` along x), the arch standing on its two edges at z = 0;
/// triangles face outward.
pub fn half_cylinder(r: f64, len: f64, nx: usize, ntheta: usize) -> SurfaceMesh {
    grid_surface(nx, ntheta, len, std::f64::consts::PI, |p| {
        // θ runs from π down to 0 so the grid's +z side maps outward.
        let th = std::f64::consts::PI - p[1];
        [p[0], r * th.cos(), r * th.sin()]
    })
}

/// A synthetic weak design for the enhancement loop: a flat strip of `width` along x whose middle narrows to a
/// connector of width `connector_width` (a tiling vertex between two tiles), with a per-vertex wall thickness.
/// The grid is graded towards the connector so the narrow part is resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct NeckedStrip {
    pub length: f64,
    pub width: f64,
    /// Length over which the strip narrows to the connector on each side.
    pub fillet: f64,
    pub connector_width: f64,
    pub thickness: f64,
    pub nx: usize,
    pub ny: usize,
    pub layers: usize,
}

impl Default for NeckedStrip {
    fn default() -> Self {
        Self {
            length: 100.0,
            width: 20.0,
            fillet: 12.0,
            connector_width: 0.4,
            thickness: 1.2,
            nx: 40,
            ny: 8,
            layers: 1,
        }
    }
}

impl NeckedStrip {
    pub fn surface(&self, connector_width: f64) -> SurfaceMesh {
        let (l, xc) = (self.length, 0.5 * self.length);
        let (w, wc, fillet) = (self.width, connector_width, self.fillet);
        grid_surface(self.nx, self.ny, 2.0, 2.0, |p| {
            let s = p[0] - 1.0;
            let x = xc + 0.5 * l * s.signum() * s.abs().powf(1.5);
            let q = ((x - xc) / fillet).abs().min(1.0);
            let half = 0.5 * wc + 0.5 * (w - wc) * q * q;
            [x, half * (p[1] - 1.0), 0.0]
        })
    }
}

impl crate::enhance::Design for NeckedStrip {
    fn initial(&self) -> crate::enhance::DesignParams {
        let n = (self.nx + 1) * (self.ny + 1);
        crate::enhance::DesignParams {
            connector_width_mm: vec![self.connector_width],
            thickness_mm: vec![self.thickness; n],
        }
    }
    fn connector_positions(&self) -> Vec<[f64; 3]> {
        vec![[0.5 * self.length, 0.0, 0.0]]
    }
    fn vertex_positions(&self) -> Vec<[f64; 3]> {
        self.surface(self.connector_width).positions
    }
    fn build(&self, params: &crate::enhance::DesignParams) -> Result<crate::enhance::BuiltDesign, String> {
        let surface = self.surface(params.connector_width_mm[0]);
        let solid = crate::shell::extrude_shell(
            &surface,
            &params.thickness_mm,
            &crate::shell::ShellOptions { layers: self.layers },
        )
        .map_err(|e| e.to_string())?;
        Ok(crate::enhance::BuiltDesign { mesh: solid.mesh, vertex_of_node: solid.vertex_of_node })
    }
}
