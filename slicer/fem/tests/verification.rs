//! The solver against closed-form elasticity: cantilever (Euler–Bernoulli), plate in tension, thick sphere (Lamé).
use dualtile_fem::generate::{box_mesh, icosphere};
use dualtile_fem::{
    Discretization, Elastic, ElementOrder, FemError, FemOptions, LoadCase, NodalBc, ShellOptions, TetMesh, analyse,
    extrude_shell, solve,
};

fn opts(order: ElementOrder) -> FemOptions {
    let mut o = FemOptions::default();
    o.order = order;
    o
}

struct Beam {
    l: f64,
    b: f64,
    h: f64,
    p: f64,
}

impl Beam {
    const fn standard() -> Self {
        Self { l: 100.0, b: 10.0, h: 5.0, p: 20.0 }
    }
    fn inertia(&self) -> f64 {
        self.b * self.h.powi(3) / 12.0
    }
    fn tip_deflection(&self, e: f64) -> f64 {
        self.p * self.l.powi(3) / (3.0 * e * self.inertia())
    }
    /// Surface bending stress at distance `x` from the clamp: 6 P (L − x) / (b h²).
    fn bending_stress(&self, x: f64) -> f64 {
        6.0 * self.p * (self.l - x) / (self.b * self.h * self.h)
    }
    fn mesh(&self, div: [usize; 3]) -> TetMesh {
        box_mesh([0.0; 3], [self.l, self.b, self.h], div)
    }
    fn case(&self) -> LoadCase {
        LoadCase::parse(&["x<=0"], &[format!("force=0,0,-{}@x>={}", self.p, self.l).as_str()]).unwrap()
    }
}

/// Mean vertical displacement of the free end's nodes.
fn tip(a: &dualtile_fem::Analysis, l: f64) -> f64 {
    let (sum, n) = a
        .disc
        .nodes
        .iter()
        .zip(&a.solution.displacement)
        .filter(|(p, _)| p[0] >= l - 1e-9)
        .fold((0.0, 0), |(s, n), (_, u)| (s + u[2], n + 1));
    -sum / f64::from(n)
}

#[test]
fn cantilever_quadratic_tip_deflection_and_bending_stress() {
    let beam = Beam::standard();
    let m = Elastic::pla();
    let a = analyse(&beam.mesh([20, 2, 2]), &beam.case(), &m, &opts(ElementOrder::Quadratic)).unwrap();
    let exact = beam.tip_deflection(m.youngs_modulus_mpa);
    let got = tip(&a, beam.l);
    assert!((got / exact - 1.0).abs() < 0.05, "tip {got} vs PL³/3EI {exact}");
    assert!((a.report.total_force_n[2] + beam.p).abs() < 1e-9);
    // Bending stress on the top and bottom faces, away from the clamp (x from 0.25 L to 0.6 L).
    let mut checked = 0;
    for (p, vm) in a.disc.nodes.iter().zip(&a.solution.nodal_von_mises) {
        let on_face = p[2] <= 1e-9 || p[2] >= beam.h - 1e-9;
        if on_face && p[0] >= 0.25 * beam.l && p[0] <= 0.6 * beam.l && p[1] > 0.0 && p[1] < beam.b {
            let exact = beam.bending_stress(p[0]);
            assert!((vm / exact - 1.0).abs() < 0.10, "x={} vm {vm} vs 6P(L-x)/bh² {exact}", p[0]);
            checked += 1;
        }
    }
    assert!(checked >= 10, "only {checked} surface nodes checked");
    // The maximum sits at the clamp, where the root stress 6PL/bh² is exceeded by the clamp's stress raiser.
    assert!(a.report.max_von_mises_at[0] < 0.1 * beam.l);
    assert!(a.report.max_von_mises_mpa > 0.9 * beam.bending_stress(0.0));
}

/// Why quadratic is the default: linear tetrahedra with two layers through the depth lock in bending.
#[test]
fn linear_tetrahedra_lock_in_bending_quadratic_do_not() {
    let beam = Beam::standard();
    let m = Elastic::pla();
    let exact = beam.tip_deflection(m.youngs_modulus_mpa);
    let lin = tip(&analyse(&beam.mesh([20, 2, 2]), &beam.case(), &m, &opts(ElementOrder::Linear)).unwrap(), beam.l);
    let quad = tip(&analyse(&beam.mesh([10, 1, 1]), &beam.case(), &m, &opts(ElementOrder::Quadratic)).unwrap(), beam.l);
    eprintln!("tip/exact: linear 20x2x2 {:.3}, quadratic 10x1x1 {:.3}", lin / exact, quad / exact);
    assert!(lin / exact < 0.7, "linear should lock: {}", lin / exact);
    assert!((quad / exact - 1.0).abs() < 0.08, "quadratic even on one element layer: {}", quad / exact);
}

/// Tip deflection error falls under refinement for both element orders (convergence).
#[test]
fn cantilever_converges_under_refinement() {
    let beam = Beam::standard();
    let m = Elastic::pla();
    let exact = beam.tip_deflection(m.youngs_modulus_mpa);
    for (order, divs) in [
        (ElementOrder::Linear, vec![[10, 1, 1], [20, 2, 2], [40, 4, 4]]),
        (ElementOrder::Quadratic, vec![[5, 1, 1], [10, 1, 1], [20, 2, 2]]),
    ] {
        let errors: Vec<f64> = divs
            .iter()
            .map(|d| {
                let a = analyse(&beam.mesh(*d), &beam.case(), &m, &opts(order)).unwrap();
                (tip(&a, beam.l) / exact - 1.0).abs()
            })
            .collect();
        eprintln!("{order:?} tip errors {errors:?}");
        assert!(errors.windows(2).all(|w| w[1] < w[0]), "{order:?}: {errors:?}");
    }
}

/// The shell route the pipeline takes: a strip's mid-surface extruded with ONE quadratic element through the wall
/// (the shell default) bends as Euler–Bernoulli says: tip deflection within 5 %, surface bending stress within 10 %
/// away from the clamp; and a second layer changes the answer by under 2 %, so one is enough.
#[test]
fn shell_strip_with_one_quadratic_layer_bends_like_a_beam() {
    use dualtile_fem::generate::grid_surface;
    let beam = Beam { l: 100.0, b: 4.0, h: 2.0, p: 0.5 };
    let m = Elastic::pla();
    let surface = grid_surface(50, 2, beam.l, beam.b, |p| p);
    let thickness = vec![beam.h; surface.positions.len()];
    let exact = beam.tip_deflection(m.youngs_modulus_mpa);
    let case = LoadCase::parse(&["x<=0"], &[format!("force=0,0,-{}@x>={}", beam.p, beam.l).as_str()]).unwrap();
    let mut tips = Vec::new();
    for layers in [1, 2] {
        let mesh = extrude_shell(&surface, &thickness, &ShellOptions::with_layers(layers)).unwrap().mesh;
        // The load acts on the end face, which is not on the outer sheet: spread it over every boundary face there.
        let mut case = case.clone();
        if let dualtile_fem::Load::Force { surface, .. } = &mut case.loads[0] {
            *surface = dualtile_fem::Surface::All;
        }
        let a = analyse(&mesh, &case, &m, &opts(ElementOrder::Quadratic)).unwrap();
        let got = tip(&a, beam.l);
        eprintln!("shell strip, {layers} quadratic layer(s): tip/exact {:.4}, {} dofs", got / exact, a.report.dofs);
        assert!((got / exact - 1.0).abs() < 0.05, "{layers} layers: tip {got} vs PL³/3EI {exact}");
        if layers == 1 {
            let mut checked = 0;
            for (p, vm) in a.disc.nodes.iter().zip(&a.solution.nodal_von_mises) {
                let on_face = (p[2].abs() - 0.5 * beam.h).abs() < 1e-9;
                if on_face && p[0] >= 0.25 * beam.l && p[0] <= 0.6 * beam.l {
                    let exact = beam.bending_stress(p[0]);
                    assert!((vm / exact - 1.0).abs() < 0.10, "x={} vm {vm} vs 6P(L-x)/bh² {exact}", p[0]);
                    checked += 1;
                }
            }
            assert!(checked >= 20, "only {checked} surface nodes checked");
        }
        tips.push(got);
    }
    assert!((tips[0] / tips[1] - 1.0).abs() < 0.02, "one vs two layers: {tips:?}");
}

#[test]
fn plate_in_uniaxial_tension_has_uniform_stress() {
    let (l, w, t, f) = (20.0, 10.0, 2.0, 1000.0);
    let mesh = box_mesh([0.0; 3], [l, w, t], [8, 4, 2]);
    // Rollers on x = 0 and two points that stop the remaining rigid motions without resisting contraction.
    let case = LoadCase::parse(
        &["x<=0:x", "x<=0&y<=0&z<=0:yz", "x<=0&y>=10&z<=0:z"],
        &[format!("force={f},0,0@x>={l}").as_str()],
    )
    .unwrap();
    let m = Elastic::pla();
    for order in [ElementOrder::Linear, ElementOrder::Quadratic] {
        let a = analyse(&mesh, &case, &m, &opts(order)).unwrap();
        let sigma = f / (w * t);
        for vm in &a.solution.element_von_mises {
            assert!((vm / sigma - 1.0).abs() < 1e-6, "{order:?}: {vm} vs F/A {sigma}");
        }
        let stretch = sigma * l / m.youngs_modulus_mpa;
        // Free lateral contraction: u_y = −ν σ y / E (the y = 0 corner holds y).
        let contraction = -m.poisson_ratio * sigma * w / m.youngs_modulus_mpa;
        for (p, u) in a.disc.nodes.iter().zip(&a.solution.displacement) {
            if p[1] >= w - 1e-9 {
                assert!((u[1] / contraction - 1.0).abs() < 1e-6, "{order:?}: u_y {} vs {contraction}", u[1]);
            }
        }
        let end_ux: Vec<f64> = a
            .disc
            .nodes
            .iter()
            .zip(&a.solution.displacement)
            .filter(|(p, _)| p[0] >= l - 1e-9)
            .map(|(_, u)| u[0])
            .collect();
        assert!(end_ux.iter().all(|u| (u / stretch - 1.0).abs() < 1e-6), "{order:?} {end_ux:?}");
    }
}

/// Thick-walled sphere, inner radius a, outer b, internal pressure p (Lamé): σ_θ − σ_r = 3 p a³ b³ / (2 (b³ − a³) r³)
/// is the von Mises stress, and u_r(r) = p a³ / (E (b³ − a³)) ((1 − 2ν) r + (1 + ν) b³ / (2 r²)).
#[test]
fn thick_sphere_under_internal_pressure_matches_lame() {
    let (a_in, b_out, p) = (10.0, 20.0, 5.0);
    let surface = icosphere(0.5 * (a_in + b_out), 2);
    let solid =
        extrude_shell(&surface, &vec![b_out - a_in; surface.positions.len()], &ShellOptions::with_layers(4)).unwrap();
    let mesh = solid.mesh;
    let m = Elastic::pla();
    let case: LoadCase =
        serde_json::from_str(r#"{"supports":[],"loads":[{"kind":"pressure","mpa":5.0,"surface":"inner"}]}"#).unwrap();
    let disc = Discretization::new(&mesh, ElementOrder::Quadratic);
    let mut bc = NodalBc::resolve(&mesh, &disc, &case, &m).unwrap();
    // The load is self-equilibrated: hold three outer nodes just enough (3-2-1) to stop rigid motion.
    let pick = |dir: [f64; 3]| {
        (0..mesh.nodes.len())
            .filter(|&n| mesh.outer[n])
            .max_by(|&i, &j| {
                let d = |k: usize| mesh.nodes[k].iter().zip(dir).map(|(a, b)| a * b).sum::<f64>();
                d(i).total_cmp(&d(j))
            })
            .unwrap()
    };
    bc.fixed[pick([1.0, 0.0, 0.0])] = [true; 3];
    bc.fixed[pick([-1.0, 0.0, 0.0])] = [false, true, true];
    bc.fixed[pick([0.0, 1.0, 0.0])] = [false, false, true];
    let total = bc.total_force();
    assert!(
        total.iter().all(|c| c.abs() < 1e-9 * p * a_in * a_in),
        "pressure on a closed surface sums to zero: {total:?}"
    );
    let s = solve(&disc, &m, &bc).unwrap();
    let k = p * a_in.powi(3) / (b_out.powi(3) - a_in.powi(3));
    let vm_exact = |r: f64| 1.5 * k * b_out.powi(3) / r.powi(3);
    let ur_exact = |r: f64| {
        k / m.youngs_modulus_mpa
            * ((1.0 - 2.0 * m.poisson_ratio) * r + (1.0 + m.poisson_ratio) * b_out.powi(3) / (2.0 * r * r))
    };
    let mean_u = s.displacement[..mesh.nodes.len()]
        .iter()
        .fold([0.0; 3], |acc, u| [acc[0] + u[0], acc[1] + u[1], acc[2] + u[2]])
        .map(|c| c / mesh.nodes.len() as f64);
    let mut worst_vm = 0.0f64;
    let mut worst_u = 0.0f64;
    for n in 0..mesh.nodes.len() {
        let x = mesh.nodes[n];
        let r = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        let dir = x.map(|c| c / r);
        let u = s.displacement[n];
        let ur: f64 = (0..3).map(|c| (u[c] - mean_u[c]) * dir[c]).sum();
        worst_u = worst_u.max((ur / ur_exact(r) - 1.0).abs());
        // Mid-wall and outer nodes; the inner surface is checked more loosely below.
        if !mesh.inner[n] {
            worst_vm = worst_vm.max((s.nodal_von_mises[n] / vm_exact(r) - 1.0).abs());
        }
    }
    let inner_mean: f64 = (0..mesh.nodes.len()).filter(|&n| mesh.inner[n]).map(|n| s.nodal_von_mises[n]).sum::<f64>()
        / (0..mesh.nodes.len()).filter(|&n| mesh.inner[n]).count() as f64;
    eprintln!(
        "Lamé: worst u_r error {worst_u:.4}, worst von Mises error {worst_vm:.4}, inner mean {inner_mean:.3} vs {:.3}",
        vm_exact(a_in)
    );
    assert!(worst_u < 0.05, "radial displacement error {worst_u}");
    assert!(worst_vm < 0.10, "von Mises error {worst_vm}");
    assert!((inner_mean / vm_exact(a_in) - 1.0).abs() < 0.10);
}

#[test]
fn under_constrained_cases_are_refused_with_a_reason() {
    let mesh = box_mesh([0.0; 3], [10.0, 4.0, 4.0], [5, 2, 2]);
    let m = Elastic::pla();
    let o = FemOptions::default();
    let load = ["force=0,0,-10@x>=10"];
    let nothing = LoadCase::parse::<&str>(&[], &load).unwrap();
    assert!(matches!(analyse(&mesh, &nothing, &m, &o), Err(FemError::NothingFixed)));
    // All fixed nodes on one line (the edge x = 0, z = 0): the part can still turn about it.
    let line = LoadCase::parse(&["x<=0&z<=0"], &load).unwrap();
    match analyse(&mesh, &line, &m, &o) {
        Err(FemError::RigidBodyMotion { free_modes, .. }) => assert_eq!(free_modes, 1),
        other => panic!("{other:?}"),
    }
    // Two separate blocks, only the first held: the second floats.
    let other = box_mesh([20.0, 0.0, 0.0], [10.0, 4.0, 4.0], [5, 2, 2]);
    let off = mesh.nodes.len() as u32;
    let mut nodes = mesh.nodes.clone();
    nodes.extend(other.nodes);
    let mut tets = mesh.tets.clone();
    tets.extend(other.tets.iter().map(|t| t.map(|v| v + off)));
    let two = TetMesh::new(nodes, tets).unwrap();
    let err = analyse(&two, &LoadCase::parse(&["x<=0"], &load).unwrap(), &m, &o).unwrap_err();
    assert!(matches!(err, FemError::RigidBodyMotion { component: 1, free_modes: 6, .. }), "{err}");
    assert!(err.to_string().contains("under-constrained"));
    // A support or load that selects nothing says so.
    let miss = LoadCase::parse(&["z<=-5"], &load).unwrap();
    assert!(matches!(analyse(&mesh, &miss, &m, &o), Err(FemError::EmptySupport { .. })));
    let miss = LoadCase::parse(&["x<=0"], &["force=0,0,-10@x>=50"]).unwrap();
    assert!(analyse(&mesh, &miss, &m, &o).unwrap_err().to_string().contains("selects no face"));
}

#[test]
fn shipped_pla_profile_feeds_the_solver() {
    let set = dualtile_profiles::ProfileSet::builtin().unwrap();
    let pla = set.material("pla").unwrap();
    let e = Elastic::from_material("pla", &pla.profile).unwrap();
    assert_eq!(e.yield_strength_mpa, 20.0);
    assert!(e.youngs_modulus_mpa > 1000.0 && e.density_g_cm3 > 1.0);
}

/// Self-weight of a block: the support reaction equals the weight, ρ g V.
#[test]
fn gravity_load_totals_the_weight() {
    let mesh = box_mesh([0.0; 3], [10.0, 10.0, 10.0], [2, 2, 2]);
    let m = Elastic::pla();
    let case = LoadCase::parse(&["z<=0"], &["gravity"]).unwrap();
    for order in [ElementOrder::Linear, ElementOrder::Quadratic] {
        let a = analyse(&mesh, &case, &m, &opts(order)).unwrap();
        let weight = 1.24e-9 * 9810.0 * 1000.0; // N
        assert!((a.report.total_force_n[2] + weight).abs() < 1e-12, "{:?}", a.report.total_force_n);
        assert!(a.report.max_von_mises_mpa > 0.0 && a.report.max_von_mises_mpa < 1e-3);
    }
}

/// Heavier refinement (run with `cargo test --release -p dualtile-fem -- --ignored`): the quadratic cantilever
/// tip error keeps falling (1.6 % at 20x2x2 in the fast test, about 1 % at 40x4x4; the clamp's corner singularity
/// slows it) and the Lamé sphere's inner-surface stress is within 3 % on a finer mesh.
#[test]
#[ignore = "about a minute in release on a loaded 2-core machine; too slow for the dev-profile suite"]
fn refined_meshes_converge_further() {
    let beam = Beam::standard();
    let m = Elastic::pla();
    let a = analyse(&beam.mesh([40, 4, 4]), &beam.case(), &m, &opts(ElementOrder::Quadratic)).unwrap();
    let err = (tip(&a, beam.l) / beam.tip_deflection(m.youngs_modulus_mpa) - 1.0).abs();
    eprintln!("cantilever 40x4x4 quadratic: tip error {err:.4}, {} dofs", a.report.dofs);
    assert!(err < 0.0125, "{err}");

    let (a_in, b_out, p) = (10.0, 20.0, 5.0);
    let surface = icosphere(0.5 * (a_in + b_out), 3);
    let mesh = extrude_shell(&surface, &vec![b_out - a_in; surface.positions.len()], &ShellOptions::with_layers(6))
        .unwrap()
        .mesh;
    let case: LoadCase =
        serde_json::from_str(r#"{"supports":[],"loads":[{"kind":"pressure","mpa":5.0,"surface":"inner"}]}"#).unwrap();
    let disc = Discretization::new(&mesh, ElementOrder::Quadratic);
    let mut bc = NodalBc::resolve(&mesh, &disc, &case, &m).unwrap();
    let outer: Vec<usize> = (0..mesh.nodes.len()).filter(|&n| mesh.outer[n]).collect();
    let along = |n: usize, k: usize| mesh.nodes[n][k];
    let xmax = *outer.iter().max_by(|&&i, &&j| along(i, 0).total_cmp(&along(j, 0))).unwrap();
    let xmin = *outer.iter().min_by(|&&i, &&j| along(i, 0).total_cmp(&along(j, 0))).unwrap();
    let ymax = *outer.iter().max_by(|&&i, &&j| along(i, 1).total_cmp(&along(j, 1))).unwrap();
    bc.fixed[xmax] = [true; 3];
    bc.fixed[xmin] = [false, true, true];
    bc.fixed[ymax] = [false, false, true];
    let s = solve(&disc, &m, &bc).unwrap();
    let k = p * a_in.powi(3) / (b_out.powi(3) - a_in.powi(3));
    let exact = 1.5 * k * b_out.powi(3) / a_in.powi(3);
    let inner: Vec<f64> = (0..mesh.nodes.len()).filter(|&n| mesh.inner[n]).map(|n| s.nodal_von_mises[n]).collect();
    let mean = inner.iter().sum::<f64>() / inner.len() as f64;
    eprintln!("Lamé level 3, 6 layers: inner von Mises {mean:.3} vs {exact:.3}, {} dofs", s.stats.dofs);
    assert!((mean / exact - 1.0).abs() < 0.03);
}

mod invariance {
    use super::*;
    use proptest::prelude::*;

    fn rotation(ax: f64, ay: f64, az: f64) -> [[f64; 3]; 3] {
        let (sx, cx) = ax.sin_cos();
        let (sy, cy) = ay.sin_cos();
        let (sz, cz) = az.sin_cos();
        let rx = [[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]];
        let ry = [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]];
        let rz = [[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]];
        let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| {
            let mut c = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
                }
            }
            c
        };
        mul(rz, mul(ry, rx))
    }

    fn apply(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| (0..3).map(|k| r[i][k] * v[k]).sum())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(6))]
        /// Moving and turning the part with its loads changes neither the von Mises field nor |u|, and reversing
        /// the node numbering of the mesh changes nothing either.
        #[test]
        fn stress_is_invariant_under_rigid_motion_and_renumbering(
            ax in -3.2f64..3.2, ay in -3.2f64..3.2, az in -3.2f64..3.2, t in -50.0f64..50.0, quadratic: bool,
        ) {
            let order = if quadratic { ElementOrder::Quadratic } else { ElementOrder::Linear };
            let mesh = box_mesh([0.0; 3], [30.0, 6.0, 4.0], [6, 1, 1]);
            let m = Elastic::pla();
            let case = LoadCase::parse(&["x<=0"], &["force=0,-3,-10@x>=30"]).unwrap();
            let disc = Discretization::new(&mesh, order);
            let bc = NodalBc::resolve(&mesh, &disc, &case, &m).unwrap();
            let base = solve(&disc, &m, &bc).unwrap();

            let r = rotation(ax, ay, az);
            let nodes: Vec<[f64; 3]> = mesh.nodes.iter().map(|p| apply(&r, *p).map(|c| c + t)).collect();
            // Reverse the numbering: node i becomes n-1-i.
            let n = nodes.len();
            let rev = |i: u32| (n as u32) - 1 - i;
            let moved_nodes: Vec<[f64; 3]> = (0..n).map(|i| nodes[n - 1 - i]).collect();
            let moved = TetMesh::new(moved_nodes, mesh.tets.iter().map(|t| t.map(rev)).collect()).unwrap();
            let disc2 = Discretization::new(&moved, order);
            let mut bc2 = NodalBc::free(disc2.nodes.len());
            // Corner nodes map by the reversal; midside nodes by position.
            let key = |p: [f64; 3]| p.map(|c| (c * 1e6).round() as i64);
            let index: std::collections::HashMap<_, _> =
                disc2.nodes.iter().enumerate().map(|(i, p)| (key(*p), i)).collect();
            let map: Vec<usize> = disc.nodes.iter().map(|p| index[&key(apply(&r, *p).map(|c| c + t))]).collect();
            for (i, &j) in map.iter().enumerate() {
                bc2.fixed[j] = bc.fixed[i];
                bc2.force[j] = apply(&r, bc.force[i]);
            }
            let turned = solve(&disc2, &m, &bc2).unwrap();
            let scale = base.nodal_von_mises.iter().copied().fold(0.0, f64::max);
            for (i, &j) in map.iter().enumerate() {
                prop_assert!((base.nodal_von_mises[i] - turned.nodal_von_mises[j]).abs() < 1e-6 * scale);
                let (u, v) = (base.displacement[i], turned.displacement[j]);
                let (nu, nv) = (u.iter().map(|c| c * c).sum::<f64>().sqrt(), v.iter().map(|c| c * c).sum::<f64>().sqrt());
                prop_assert!((nu - nv).abs() < 1e-6 * (nu + 1e-9));
            }
        }
    }
}

/// The parallel scatter gives each thread the columns of a run of nodes; the assembled system, and so the answer,
/// must not depend on how many threads split it.
#[test]
fn assembly_does_not_depend_on_the_thread_count() {
    let beam = Beam::standard();
    let mesh = beam.mesh([10, 2, 2]);
    let m = Elastic::pla();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| analyse(&mesh, &beam.case(), &m, &opts(ElementOrder::Quadratic)).unwrap())
    };
    let one = run(1);
    for threads in [2, 3, 5] {
        let many = run(threads);
        for (a, b) in one.solution.displacement.iter().zip(&many.solution.displacement) {
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() <= 1e-9 * one.report.max_displacement_mm, "{threads} threads: {a:?} {b:?}");
            }
        }
    }
}

/// The largest difference of any displacement component between two analyses of one mesh (mm).
fn largest_difference(a: &dualtile_fem::Analysis, b: &dualtile_fem::Analysis) -> f64 {
    a.solution
        .displacement
        .iter()
        .zip(&b.solution.displacement)
        .map(|(u, v)| (0..3).map(|c| (u[c] - v[c]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max)
}

/// The mixed-precision solve (single-precision Cholesky preconditioning double-precision CG) gives the direct
/// solve's answer on a thin, bending-dominated shell, for either ordering; with CG denied any step it falls back to
/// the direct solve instead of returning an unconverged field.
#[test]
fn mixed_precision_and_node_ordering_agree_with_the_direct_solve() {
    use dualtile_fem::generate::grid_surface;
    use dualtile_fem::{Ordering, Precision};
    let surface = grid_surface(60, 6, 120.0, 12.0, |p| p);
    let mesh = extrude_shell(&surface, &vec![1.2; surface.positions.len()], &ShellOptions::default()).unwrap().mesh;
    let case = LoadCase::parse(&["x<=0"], &["pressure=0.002"]).unwrap();
    let m = Elastic::pla();
    let run_split = |ordering, precision, max_iterations, split_min_dofs| {
        let mut o = opts(ElementOrder::Quadratic);
        o.solver.split_min_dofs = split_min_dofs;
        o.solver.split_min_advantage = 0.0;
        o.solver.ordering = ordering;
        o.solver.precision = precision;
        o.solver.cg_max_iterations = max_iterations;
        // This strip is far below the size where mixed precision pays; force it.
        o.solver.mixed_min_flops = 0.0;
        analyse(&mesh, &case, &m, &o).unwrap()
    };
    let run = |ordering, precision, max_iterations| run_split(ordering, precision, max_iterations, usize::MAX);
    let direct = run(Ordering::ScalarAmd, Precision::Double, 60);
    assert_eq!(direct.report.stats.iterations, 0);
    let scale = direct.report.max_displacement_mm;
    assert!(scale > 1.0, "the strip should bend visibly: {scale} mm");
    for (ordering, precision) in [
        (Ordering::NodeAmd, Precision::Double),
        (Ordering::NodeAmd, Precision::Mixed),
        (Ordering::ScalarAmd, Precision::Mixed),
    ] {
        let a = run(ordering, precision, 60);
        let worst = largest_difference(&a, &direct);
        let residual = a.report.stats.relative_residual;
        eprintln!("{ordering:?}/{precision:?}: max |Δu| {worst:e} mm of {scale} mm, residual {residual:e}");
        assert!(worst < 1e-6 * scale, "{ordering:?}/{precision:?}: displacements differ by {worst} mm");
        // The residual of any solution computed in double precision bottoms out at rounding times |K||u| / |f|,
        // about 2e-7 for this soft strip: the check is the solver's own bound, the accuracy is in Δu above.
        assert!(residual < 1e-6, "{ordering:?}/{precision:?}: residual {residual:e}");
        if precision == Precision::Mixed {
            let it = a.report.stats.iterations;
            assert!((1..=30).contains(&it), "{ordering:?}: {it} CG steps");
        }
    }
    // The two-domain preconditioner (forced on this small strip) converges to the same answer.
    let split = run_split(Ordering::NodeAmd, Precision::Mixed, 60, 0);
    let stats = split.report.stats;
    assert!(stats.separator_dofs > 0, "the strip was not split");
    assert!(
        stats.separator_dofs < stats.dofs / 10,
        "a separator of {} of {} unknowns",
        stats.separator_dofs,
        stats.dofs
    );
    assert!((1..=30).contains(&stats.iterations), "two domains: {} CG steps", stats.iterations);
    let worst = largest_difference(&split, &direct);
    eprintln!(
        "two domains: separator {} unknowns, {} CG steps, max |Δu| {worst:e}",
        stats.separator_dofs, stats.iterations
    );
    assert!(worst < 1e-6 * scale, "two domains: displacements differ by {worst} mm");
    let fallback = run(Ordering::NodeAmd, Precision::Mixed, 0);
    assert!(fallback.report.stats.relative_residual < 1e-6);
    let d = (fallback.report.max_displacement_mm / scale - 1.0).abs();
    assert!(d < 1e-6, "fallback differs by {d}");
}
