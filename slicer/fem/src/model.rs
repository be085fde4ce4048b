//! The discretisation the solver works on: the corner mesh plus, for quadratic elements, one node per edge; the
//! material; and a load case resolved onto nodes.
use std::collections::HashMap;

use dualtile_profiles::Material;
use serde::{Deserialize, Serialize};

use crate::element::{EDGES, barycentric_gradients, body_load_weights, cross, face_load_weights, norm, scale, sub};
use crate::error::FemError;
use crate::load::{Load, LoadCase, Region, Surface};
use crate::mesh::{BoundaryFace, TetMesh};
use crate::tolerance::REGION_REL;

/// Element order. Quadratic (10-node) is the default: linear tetrahedra lock in bending, and a thin shell is
/// mostly bending (see the cantilever tests for the measured difference).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElementOrder {
    Linear,
    #[default]
    Quadratic,
}

/// Isotropic linear-elastic material in mm, N, MPa.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Elastic {
    pub youngs_modulus_mpa: f64,
    pub poisson_ratio: f64,
    pub yield_strength_mpa: f64,
    pub density_g_cm3: f64,
}

impl Elastic {
    /// From a material profile; laser sheets carry no elastic data and are refused.
    pub fn from_material(name: &str, material: &Material) -> Result<Self, FemError> {
        let m = material.mechanical().ok_or_else(|| FemError::NoMechanical { name: name.to_owned() })?;
        let density = match material {
            Material::Filament(f) => f.density_g_cm3,
            Material::Resin(r) => r.density_g_cm3,
            Material::Sheet(s) => s.density_g_cm3,
        };
        let e = Self {
            youngs_modulus_mpa: m.youngs_modulus_mpa,
            poisson_ratio: m.poisson_ratio,
            yield_strength_mpa: m.yield_strength_mpa,
            density_g_cm3: density,
        };
        e.validate()?;
        Ok(e)
    }

    /// PLA as in the shipped profile and Liu et al.: E 3500 MPa, ν 0.36, yield 20 MPa, 1.24 g/cm³.
    pub fn pla() -> Self {
        Self { youngs_modulus_mpa: 3500.0, poisson_ratio: 0.36, yield_strength_mpa: 20.0, density_g_cm3: 1.24 }
    }

    pub fn validate(&self) -> Result<(), FemError> {
        let err = |what, value, expected| Err(FemError::Material { what, value, expected });
        if !(self.youngs_modulus_mpa.is_finite() && self.youngs_modulus_mpa > 0.0) {
            return err("Young's modulus (MPa)", self.youngs_modulus_mpa, "it must be positive");
        }
        if !(self.poisson_ratio.is_finite() && (-0.99..0.5).contains(&self.poisson_ratio)) {
            return err("Poisson's ratio", self.poisson_ratio, "it must be in (-1, 0.5)");
        }
        if !(self.yield_strength_mpa.is_finite() && self.yield_strength_mpa > 0.0) {
            return err("yield strength (MPa)", self.yield_strength_mpa, "it must be positive");
        }
        if !(self.density_g_cm3.is_finite() && self.density_g_cm3 >= 0.0) {
            return err("density (g/cm³)", self.density_g_cm3, "it must be non-negative");
        }
        Ok(())
    }
}

/// Nodes and element connectivity for one element order.
#[derive(Debug, Clone, PartialEq)]
pub struct Discretization {
    pub order: ElementOrder,
    pub nodes: Vec<[f64; 3]>,
    /// `nodes_per_element` indices per element; corners first, midsides in [`EDGES`] order.
    pub conn: Vec<u32>,
    /// Corner-mesh node count: nodes `0..corners` are the mesh's nodes.
    pub corners: usize,
    /// Component label (connected part) per node.
    pub component: Vec<u32>,
    pub components: usize,
    edge_node: HashMap<(u32, u32), u32>,
}

impl Discretization {
    pub fn new(mesh: &TetMesh, order: ElementOrder) -> Self {
        let (corner_component, components) = mesh.components();
        let mut nodes = mesh.nodes.clone();
        let mut component = corner_component;
        let mut edge_node = HashMap::new();
        let quadratic = order == ElementOrder::Quadratic;
        let npe = if quadratic { 10 } else { 4 };
        let mut conn = Vec::with_capacity(mesh.tets.len() * npe);
        for tet in &mesh.tets {
            conn.extend_from_slice(tet);
            if quadratic {
                for [i, j] in EDGES {
                    let (a, b) = (tet[i].min(tet[j]), tet[i].max(tet[j]));
                    let id = *edge_node.entry((a, b)).or_insert_with(|| {
                        let (p, q) = (nodes[a as usize], nodes[b as usize]);
                        nodes.push([0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])]);
                        component.push(component[a as usize]);
                        (nodes.len() - 1) as u32
                    });
                    conn.push(id);
                }
            }
        }
        Self { order, nodes, conn, corners: mesh.nodes.len(), component, components, edge_node }
    }

    pub fn quadratic(&self) -> bool {
        self.order == ElementOrder::Quadratic
    }

    pub fn nodes_per_element(&self) -> usize {
        if self.quadratic() { 10 } else { 4 }
    }

    pub fn elements(&self) -> usize {
        self.conn.len() / self.nodes_per_element()
    }

    pub fn element(&self, e: usize) -> &[u32] {
        let n = self.nodes_per_element();
        &self.conn[e * n..(e + 1) * n]
    }

    pub fn corner_points(&self, e: usize) -> [[f64; 3]; 4] {
        let c = self.element(e);
        [0, 1, 2, 3].map(|i| self.nodes[c[i] as usize])
    }

    /// A boundary face's nodes: three corners, then for quadratic meshes the midsides of edges 01, 12, 20.
    pub fn face_nodes(&self, f: &BoundaryFace) -> Vec<u32> {
        let mut out = f.nodes.to_vec();
        if self.quadratic() {
            for k in 0..3 {
                let (a, b) = (f.nodes[k], f.nodes[(k + 1) % 3]);
                out.push(self.edge_node[&(a.min(b), a.max(b))]);
            }
        }
        out
    }
}

/// A load case resolved onto the nodes of a discretisation.
#[derive(Debug, Clone, PartialEq)]
pub struct NodalBc {
    /// Held components per node.
    pub fixed: Vec<[bool; 3]>,
    /// Applied force per node (N).
    pub force: Vec<[f64; 3]>,
}

impl NodalBc {
    pub fn free(nodes: usize) -> Self {
        Self { fixed: vec![[false; 3]; nodes], force: vec![[0.0; 3]; nodes] }
    }

    /// Resolves supports and loads; a support or load that selects nothing is an error, not a silent no-op.
    pub fn resolve(
        mesh: &TetMesh,
        disc: &Discretization,
        case: &LoadCase,
        material: &Elastic,
    ) -> Result<Self, FemError> {
        let mut bc = Self::free(disc.nodes.len());
        let (lo, hi) = mesh.bbox();
        let tol = REGION_REL * mesh.bbox_diagonal();
        for s in &case.supports {
            let mut any = false;
            for (n, p) in disc.nodes.iter().enumerate() {
                if s.region.contains(*p, tol) {
                    any = true;
                    for c in 0..3 {
                        bc.fixed[n][c] |= s.dofs[c];
                    }
                }
            }
            if !any {
                return Err(FemError::EmptySupport { region: s.region.to_string(), lo, hi });
            }
        }
        let faces = mesh.boundary_faces();
        for load in &case.loads {
            match load {
                Load::Force { total_n, region, surface } => {
                    let sel = select_faces(mesh, &faces, *surface, Some(region), tol);
                    let area: f64 = sel.iter().map(|f| face_area_vector(mesh, f).1).sum();
                    if sel.is_empty() || area <= 0.0 {
                        return Err(FemError::EmptyLoadRegion { load: load.to_string(), lo, hi });
                    }
                    for f in sel {
                        let a = face_area_vector(mesh, f).1;
                        bc.add_face_force(disc, f, scale(*total_n, a / area));
                    }
                }
                Load::Pressure { mpa, region, surface } => {
                    let sel = select_faces(mesh, &faces, *surface, region.as_ref(), tol);
                    if sel.is_empty() {
                        return Err(FemError::EmptyLoadRegion { load: load.to_string(), lo, hi });
                    }
                    for f in sel {
                        // Pressure pushes against the outward normal.
                        let (n_area, _) = face_area_vector(mesh, f);
                        bc.add_face_force(disc, f, scale(n_area, -mpa));
                    }
                }
                Load::Gravity { g_mm_s2 } => {
                    // g/cm³ → kg/mm³ is 1e-6, mm/s² → m/s² is 1e-3: N/mm³ = ρ · g · 1e-9.
                    let w = material.density_g_cm3 * 1e-9;
                    let weights = body_load_weights(disc.quadratic());
                    for e in 0..disc.elements() {
                        let Some((_, v)) = barycentric_gradients(&disc.corner_points(e)) else {
                            continue;
                        };
                        for (k, &n) in disc.element(e).iter().enumerate() {
                            for c in 0..3 {
                                bc.force[n as usize][c] += w * g_mm_s2[c] * v * weights[k];
                            }
                        }
                    }
                }
            }
        }
        Ok(bc)
    }

    fn add_face_force(&mut self, disc: &Discretization, f: &BoundaryFace, total: [f64; 3]) {
        let w = face_load_weights(disc.quadratic());
        for (k, n) in disc.face_nodes(f).into_iter().enumerate() {
            for c in 0..3 {
                self.force[n as usize][c] += total[c] * w[k];
            }
        }
    }

    pub fn total_force(&self) -> [f64; 3] {
        self.force.iter().fold([0.0; 3], |a, f| [a[0] + f[0], a[1] + f[1], a[2] + f[2]])
    }
}

/// Outward normal scaled by the area, and the area.
fn face_area_vector(mesh: &TetMesh, f: &BoundaryFace) -> ([f64; 3], f64) {
    let p = f.nodes.map(|v| mesh.nodes[v as usize]);
    let n = scale(cross(sub(p[1], p[0]), sub(p[2], p[0])), 0.5);
    (n, norm(n))
}

fn select_faces<'a>(
    mesh: &TetMesh,
    faces: &'a [BoundaryFace],
    surface: Surface,
    region: Option<&Region>,
    tol: f64,
) -> Vec<&'a BoundaryFace> {
    faces
        .iter()
        .filter(|f| {
            let on_sheet = |flags: &[bool]| f.nodes.iter().all(|&v| flags[v as usize]);
            let sheet = match surface {
                Surface::Outer => mesh.outer.is_empty() || on_sheet(&mesh.outer),
                Surface::Inner => !mesh.inner.is_empty() && on_sheet(&mesh.inner),
                Surface::All => true,
            };
            sheet && region.is_none_or(|r| f.nodes.iter().all(|&v| r.contains(mesh.nodes[v as usize], tol)))
        })
        .collect()
}
