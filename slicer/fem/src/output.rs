//! The stage's files: `fem.json` (summary and iteration history), `fem.vtu` (VTK XML UnstructuredGrid for
//! ParaView/meshio) and `stress.png` (a colour-mapped render of the surface).
use std::fmt::Write as _;
use std::io;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::analysis::{Analysis, StressReport};
use crate::element::{cross, dot, norm, sub};
use crate::enhance::Iteration;
use crate::load::LoadCase;
use crate::model::Elastic;

/// `fem.json`: the final analysis's figures at the top level, then what produced them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FemJson {
    #[serde(flatten)]
    pub report: StressReport,
    pub material: Elastic,
    pub load_case: LoadCase,
    /// One entry per solve; a plain check has one.
    pub iterations: Vec<Iteration>,
    /// Why the enhancement loop stopped (absent for a plain check).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<String>,
    /// What the loop could not do and why (e.g. connectors a bare mid-surface cannot re-cut).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

pub fn write_json(path: &Path, json: &FemJson) -> io::Result<()> {
    let text = serde_json::to_string_pretty(json).map_err(io::Error::other)?;
    std::fs::write(path, text + "\n")
}

/// VTK cell type numbers.
const VTK_TETRA: u8 = 10;
const VTK_QUADRATIC_TETRA: u8 = 24;

/// The mesh with point data `displacement`, `von_mises`, `fixed` (0/1, any component held) and `force` (N per
/// node), and cell data `von_mises_element`, as ASCII VTK XML.
pub fn vtu_string(a: &Analysis) -> String {
    let d = &a.disc;
    let s = &a.solution;
    let n = d.nodes.len();
    let ne = d.elements();
    let npe = d.nodes_per_element();
    let mut o = String::with_capacity(n * 120 + ne * 60);
    o.push_str("<?xml version=\"1.0\"?>\n");
    o.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(o, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{ne}\">");
    o.push_str("<PointData Scalars=\"von_mises\" Vectors=\"displacement\">\n");
    vec3_array(&mut o, "displacement", &s.displacement);
    scalar_array(&mut o, "von_mises", "Float64", s.nodal_von_mises.iter().map(|v| format!("{v:e}")));
    scalar_array(
        &mut o,
        "fixed",
        "Int32",
        a.bc.fixed.iter().map(|f| if f.iter().any(|&x| x) { "1".to_owned() } else { "0".to_owned() }),
    );
    vec3_array(&mut o, "force", &a.bc.force);
    o.push_str("</PointData>\n<CellData Scalars=\"von_mises_element\">\n");
    scalar_array(&mut o, "von_mises_element", "Float64", s.element_von_mises.iter().map(|v| format!("{v:e}")));
    o.push_str("</CellData>\n<Points>\n");
    vec3_array(&mut o, "Points", &d.nodes);
    o.push_str("</Points>\n<Cells>\n");
    scalar_array(&mut o, "connectivity", "Int64", d.conn.iter().map(u32::to_string));
    scalar_array(&mut o, "offsets", "Int64", (1..=ne).map(|e| (e * npe).to_string()));
    let t = if d.quadratic() { VTK_QUADRATIC_TETRA } else { VTK_TETRA };
    scalar_array(&mut o, "types", "UInt8", (0..ne).map(|_| t.to_string()));
    o.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    o
}

fn vec3_array(o: &mut String, name: &str, v: &[[f64; 3]]) {
    let _ = writeln!(o, "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">");
    for p in v {
        let _ = writeln!(o, "{:e} {:e} {:e}", p[0], p[1], p[2]);
    }
    o.push_str("</DataArray>\n");
}

fn scalar_array(o: &mut String, name: &str, ty: &str, v: impl Iterator<Item = String>) {
    let _ = writeln!(o, "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">");
    for (i, x) in v.enumerate() {
        if i > 0 {
            o.push(if i % 12 == 0 { '\n' } else { ' ' });
        }
        o.push_str(&x);
    }
    o.push_str("\n</DataArray>\n");
}

pub fn write_vtu(path: &Path, a: &Analysis) -> io::Result<()> {
    std::fs::write(path, vtu_string(a))
}

/// Options of [`render_png`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    /// View direction from the camera, as azimuth about +z and elevation, degrees. Default −60°, 30°.
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    /// Top of the colour scale (MPa). Default `None`: the larger of the maximum stress and the limit.
    pub scale_max_mpa: Option<f64>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self { width: 900, height: 640, azimuth_deg: -60.0, elevation_deg: 30.0, scale_max_mpa: None }
    }
}

/// Colour for `t` in [0, 1]: blue, cyan, green, yellow, red.
pub fn colormap(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] =
        [[0.15, 0.2, 0.85], [0.1, 0.8, 0.9], [0.2, 0.8, 0.25], [0.98, 0.85, 0.1], [0.85, 0.1, 0.1]];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let c = [0, 1, 2].map(|k| STOPS[i][k] * (1.0 - f) + STOPS[i + 1][k] * f);
    c.map(|x| (x * 255.0).round() as u8)
}

/// An orthographic z-buffered render of the boundary, coloured by node-averaged von Mises stress with a
/// headlight shade; a colour bar on the right has a black mark at the limit (yield / required safety factor).
pub fn render_png(a: &Analysis, options: &RenderOptions) -> Result<Vec<u8>, String> {
    let (w, h) = (options.width.max(64), options.height.max(64));
    let mut pix = tiny_skia::Pixmap::new(w, h).ok_or("image size")?;
    pix.fill(tiny_skia::Color::WHITE);
    let (az, el) = (options.azimuth_deg.to_radians(), options.elevation_deg.to_radians());
    // Camera looks along `f`; `r` and `u` span the image plane.
    let f = [-(el.cos() * az.cos()), -(el.cos() * az.sin()), -el.sin()];
    let r = {
        let c = cross(f, [0.0, 0.0, 1.0]);
        let l = norm(c);
        if l < 1e-9 { [1.0, 0.0, 0.0] } else { c.map(|x| x / l) }
    };
    let u = cross(r, f);
    let limit = a.report.yield_strength_mpa / a.report.required_safety_factor;
    let top = options.scale_max_mpa.unwrap_or(a.report.max_von_mises_mpa.max(limit)).max(f64::MIN_POSITIVE);
    let d = &a.disc;
    let vm = &a.solution.nodal_von_mises;
    // The boundary as triangles of (node, node, node); a quadratic face is split in four at its midsides.
    let mut tris: Vec<[u32; 3]> = Vec::new();
    let mesh_faces = boundary_of(d);
    for fnodes in &mesh_faces {
        if fnodes.len() == 6 {
            let [a0, a1, a2, m01, m12, m20] = [fnodes[0], fnodes[1], fnodes[2], fnodes[3], fnodes[4], fnodes[5]];
            tris.extend([[a0, m01, m20], [m01, a1, m12], [m20, m12, a2], [m01, m12, m20]]);
        } else {
            tris.push([fnodes[0], fnodes[1], fnodes[2]]);
        }
    }
    let proj: Vec<[f64; 3]> = d.nodes.iter().map(|p| [dot(*p, r), dot(*p, u), dot(*p, f)]).collect();
    let bar = 70.0;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for t in &tris {
        for &v in t {
            for k in 0..2 {
                lo[k] = lo[k].min(proj[v as usize][k]);
                hi[k] = hi[k].max(proj[v as usize][k]);
            }
        }
    }
    let margin = 20.0;
    let avail = [f64::from(w) - bar - 2.0 * margin, f64::from(h) - 2.0 * margin];
    let s = (avail[0] / (hi[0] - lo[0]).max(1e-12)).min(avail[1] / (hi[1] - lo[1]).max(1e-12));
    let off = [margin + 0.5 * (avail[0] - s * (hi[0] - lo[0])), margin + 0.5 * (avail[1] - s * (hi[1] - lo[1]))];
    let screen = |p: [f64; 3]| [off[0] + s * (p[0] - lo[0]), f64::from(h) - (off[1] + s * (p[1] - lo[1])), p[2]];
    let mut zbuf = vec![f64::INFINITY; (w * h) as usize];
    let data = pix.data_mut();
    for t in &tris {
        let p = t.map(|v| screen(proj[v as usize]));
        let world = t.map(|v| d.nodes[v as usize]);
        let nrm = cross(sub(world[1], world[0]), sub(world[2], world[0]));
        let shade = 0.35 + 0.65 * (dot(nrm, f).abs() / norm(nrm).max(1e-300));
        let val = t.map(|v| vm[v as usize] / top);
        let area = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
        if area.abs() < 1e-12 {
            continue;
        }
        let x0 = p.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min).floor().max(0.0) as u32;
        let x1 = p.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max).ceil().min(f64::from(w - 1)) as u32;
        let y0 = p.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min).floor().max(0.0) as u32;
        let y1 = p.iter().map(|q| q[1]).fold(f64::NEG_INFINITY, f64::max).ceil().min(f64::from(h - 1)) as u32;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                let b0 = ((p[1][0] - px) * (p[2][1] - py) - (p[2][0] - px) * (p[1][1] - py)) / area;
                let b1 = ((p[2][0] - px) * (p[0][1] - py) - (p[0][0] - px) * (p[2][1] - py)) / area;
                let b2 = 1.0 - b0 - b1;
                if b0 < -1e-9 || b1 < -1e-9 || b2 < -1e-9 {
                    continue;
                }
                let z = b0 * p[0][2] + b1 * p[1][2] + b2 * p[2][2];
                let idx = (y * w + x) as usize;
                if z >= zbuf[idx] {
                    continue;
                }
                zbuf[idx] = z;
                let c = colormap(b0 * val[0] + b1 * val[1] + b2 * val[2]);
                let o = idx * 4;
                for k in 0..3 {
                    data[o + k] = (f64::from(c[k]) * shade).round() as u8;
                }
                data[o + 3] = 255;
            }
        }
    }
    // Colour bar: bottom 0 MPa, top `top`; a black mark at the limit.
    let (bx0, bx1) = (w - bar as u32 + 20, w - 20);
    let (by0, by1) = (40u32, h - 40);
    for y in by0..by1 {
        let t = f64::from(by1 - 1 - y) / f64::from(by1 - by0 - 1);
        let c = colormap(t);
        for x in bx0..bx1 {
            let o = ((y * w + x) * 4) as usize;
            data[o..o + 3].copy_from_slice(&c);
            data[o + 3] = 255;
        }
    }
    if limit <= top {
        let y = by1 - 1 - ((limit / top) * f64::from(by1 - by0 - 1)).round() as u32;
        for yy in y.saturating_sub(1)..=(y + 1).min(h - 1) {
            for x in bx0 - 6..bx1 + 6 {
                let o = ((yy * w + x) * 4) as usize;
                data[o..o + 4].copy_from_slice(&[0, 0, 0, 255]);
            }
        }
    }
    pix.encode_png().map_err(|e| e.to_string())
}

/// Boundary faces of the discretisation as node lists (3 or 6 nodes).
fn boundary_of(d: &crate::model::Discretization) -> Vec<Vec<u32>> {
    let corner = crate::mesh::TetMesh {
        nodes: d.nodes[..d.corners].to_vec(),
        tets: (0..d.elements()).map(|e| [0, 1, 2, 3].map(|i| d.element(e)[i])).collect(),
        outer: Vec::new(),
        inner: Vec::new(),
    };
    corner.boundary_faces().iter().map(|f| d.face_nodes(f)).collect()
}

pub fn write_png(path: &Path, a: &Analysis, options: &RenderOptions) -> io::Result<()> {
    let bytes = render_png(a, options).map_err(io::Error::other)?;
    std::fs::write(path, bytes)
}

/// Writes `fem.json`, `fem.vtu` and `stress.png` into `dir` (created if missing).
pub fn write_all(dir: &Path, a: &Analysis, json: &FemJson) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    write_json(&dir.join("fem.json"), json)?;
    write_vtu(&dir.join("fem.vtu"), a)?;
    write_png(&dir.join("stress.png"), a, &RenderOptions::default())
}
