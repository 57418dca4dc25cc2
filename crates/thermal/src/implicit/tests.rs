use super::*;
use crate::grid_conduction::{FaceCondition, GridConduction, GridFace};
use crate::test_support::{copper, peek, peek_constant};
use coldspray_mesh::HexMesh;

struct Case {
    grid: RectilinearGrid,
    boundary: GridBoundary,
    phi: Vec<f64>,
}

fn case(n: usize) -> Case {
    let grid = RectilinearGrid::uniform([n; 3], [0.0; 3], [n as f64 * 1e-6; 3]);
    let boundary = GridBoundary::insulated()
        .with(GridFace::ZMin, FaceCondition::FixedTemperature(690.0))
        .with(GridFace::XMax, FaceCondition::FixedTemperature(300.0));
    let phi = vec![1.0; grid.cell_count()];
    Case {
        grid,
        boundary,
        phi,
    }
}

fn fields(c: &Case) -> [MaterialField<'_>; 1] {
    [MaterialField {
        volume_fraction: &c.phi,
        density: None,
    }]
}

fn implicit(c: &Case, mat: ThermalMaterial) -> ImplicitGridConduction {
    ImplicitGridConduction::new(
        &c.grid,
        vec![mat],
        c.boundary,
        Default::default(),
        &fields(c),
        Default::default(),
    )
    .unwrap()
}

#[test]
fn implicit_grid_agrees_with_explicit_at_first_order_in_dt() {
    let c = case(6);
    let f = fields(&c);
    let mut exp =
        GridConduction::new(&c.grid, vec![peek()], c.boundary, Default::default()).unwrap();
    let t0 = vec![300.0; c.grid.cell_count()];
    let dt_s = exp.stable_time_step(&f, &t0).unwrap();
    let t_end = 60.0 * dt_s;
    let mut te = t0.clone();
    let steps = 1200;
    for _ in 0..steps {
        exp.step(&f, &mut te, t_end / steps as f64).unwrap();
    }
    let mut errs = Vec::new();
    for n in [6, 12, 24, 48] {
        let mut imp = implicit(&c, peek());
        let mut ti = t0.clone();
        for _ in 0..n {
            let r = imp.step(&mut ti, t_end / n as f64).unwrap();
            assert!((r.enthalpy_change - r.boundary_heat).abs() <= 1e-9 * r.boundary_heat.abs());
        }
        errs.push(
            ti.iter()
                .zip(&te)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max),
        );
    }
    for w in 0..errs.len() - 1 {
        let ratio = errs[w] / errs[w + 1];
        eprintln!(
            "implicit vs explicit (grid, c_p(T)): dt = {:.0}/{:.0} explicit limit: max difference {:.3e} -> {:.3e} K, ratio {ratio:.2}",
            60.0 / [6.0, 12.0, 24.0, 48.0][w],
            60.0 / [6.0, 12.0, 24.0, 48.0][w + 1],
            errs[w],
            errs[w + 1]
        );
        assert!(ratio > 1.6 && ratio < 2.4, "ratio {ratio}");
    }
    // dt = 1.25 explicit limits: within 1.5 K of the explicit answer on a 390 K rise.
    assert!(errs[3] < 1.5, "difference {} K", errs[3]);
}

#[test]
fn implicit_grid_is_stable_and_monotone_far_beyond_the_explicit_limit() {
    let c = case(8);
    let f = fields(&c);
    let t0 = vec![300.0; c.grid.cell_count()];
    let mut exp =
        GridConduction::new(&c.grid, vec![peek()], c.boundary, Default::default()).unwrap();
    let dt_s = exp.stable_time_step(&f, &t0).unwrap();
    for ratio in [100.0, 1000.0, 1.0e4] {
        let mut imp = implicit(&c, peek());
        let mut t = t0.clone();
        let (mut dh, mut q) = (0.0, 0.0);
        for _ in 0..5 {
            let before = t.clone();
            let r = imp.step(&mut t, ratio * dt_s).unwrap();
            dh += r.enthalpy_change;
            q += r.boundary_heat;
            for (a, b) in t.iter().zip(&before) {
                // Maximum principle and monotone heating (the initial state is a subsolution).
                assert!(*a >= 300.0 - 1e-9 && *a <= 690.0 + 1e-9, "{a}");
                assert!(*a >= b - 1e-9, "non-monotone: {b} -> {a}");
            }
        }
        assert!(
            (dh - q).abs() <= 1e-12 * q.abs(),
            "enthalpy {dh} vs heat in {q}"
        );
        eprintln!(
            "implicit grid at {ratio:.0} x explicit limit: T in [{:.3}, {:.3}] K, enthalpy balance error {:.1e}",
            t.iter().copied().fold(f64::MAX, f64::min),
            t.iter().copied().fold(f64::MIN, f64::max),
            (dh - q).abs() / q.abs()
        );
    }
}

#[test]
fn constant_capacity_reuses_the_factorisation() {
    let c = case(5);
    let mut imp = implicit(&c, peek_constant());
    let mut t = vec![300.0; c.grid.cell_count()];
    let r1 = imp.step(&mut t, 1e-6).unwrap();
    let r2 = imp.step(&mut t, 1e-6).unwrap();
    let r3 = imp.step(&mut t, 2e-6).unwrap();
    assert_eq!((r1.iterations, r1.factorizations), (1, 1));
    assert_eq!((r2.iterations, r2.factorizations), (1, 0));
    assert_eq!(r3.factorizations, 1);
    assert!((r2.enthalpy_change - r2.boundary_heat).abs() <= 1e-10 * r2.boundary_heat.abs());
}

#[test]
fn newton_that_cannot_converge_says_so() {
    let c = case(4);
    let f = fields(&c);
    let settings = ImplicitSettings {
        max_iterations: 1,
        ..Default::default()
    };
    let mut imp = ImplicitGridConduction::new(
        &c.grid,
        vec![peek()],
        c.boundary,
        Default::default(),
        &f,
        settings,
    )
    .unwrap();
    let mut t = vec![300.0; c.grid.cell_count()];
    assert!(matches!(
        imp.step(&mut t, 1e-5),
        Err(ThermalError::NotConverged { iterations: 1, .. })
    ));
}

#[test]
fn modified_newton_reaches_the_same_answer() {
    let c = case(5);
    let f = fields(&c);
    let mut full = implicit(&c, peek());
    let lagged = ImplicitSettings {
        jacobian: JacobianUpdate::StepStart,
        max_iterations: 100,
        ..Default::default()
    };
    let mut modified = ImplicitGridConduction::new(
        &c.grid,
        vec![peek()],
        c.boundary,
        Default::default(),
        &f,
        lagged,
    )
    .unwrap();
    let mut a = vec![300.0; c.grid.cell_count()];
    let mut b = a.clone();
    for _ in 0..3 {
        full.step(&mut a, 2e-5).unwrap();
        let r = modified.step(&mut b, 2e-5).unwrap();
        assert_eq!(r.factorizations, 1);
    }
    let d = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(d < 1e-7, "{d}");
}

fn bar(nz: usize) -> (HexMesh, HexConduction) {
    let mesh = HexMesh::block([1, 1, nz], [1e-6, 1e-6, nz as f64 * 1e-6]);
    let mut body = HexConduction::new(&mesh, copper()).unwrap();
    body.fix_nodes(&mesh.node_sets["z0"], 600.0).unwrap();
    (mesh, body)
}

#[test]
fn implicit_hex_agrees_with_explicit_and_is_stable_at_1000_times_the_limit() {
    let (mesh, mut body) = bar(12);
    let t0 = vec![300.0; mesh.nodes.len()];
    let dt_s = body.stable_time_step(&mesh.nodes, &t0).unwrap();
    let t_end = 40.0 * dt_s;
    let mut te = t0.clone();
    for _ in 0..800 {
        body.step(&mesh.nodes, &mut te, t_end / 800.0).unwrap();
    }
    let mut errs = Vec::new();
    for n in [8, 16, 32] {
        let mut imp = ImplicitHexConduction::new(&body, &mesh.nodes, Default::default()).unwrap();
        let mut ti = t0.clone();
        for _ in 0..n {
            let r = imp.step(&mut ti, t_end / n as f64).unwrap();
            assert!((r.enthalpy_change - r.boundary_heat).abs() <= 1e-10 * r.boundary_heat.abs());
        }
        errs.push(
            ti.iter()
                .zip(&te)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max),
        );
    }
    eprintln!(
        "implicit vs explicit (hex): max difference {errs:?} K at dt = 5, 2.5, 1.25 x explicit limit"
    );
    assert!(
        errs[0] / errs[1] > 1.6 && errs[1] / errs[2] > 1.6,
        "{errs:?}"
    );
    assert!(errs[2] < 3.0);
    let mut imp = ImplicitHexConduction::new(&body, &mesh.nodes, Default::default()).unwrap();
    let mut t = t0.clone();
    for _ in 0..4 {
        let before = t.clone();
        imp.step(&mut t, 1000.0 * dt_s).unwrap();
        for (a, b) in t.iter().zip(&before) {
            assert!(*a >= 300.0 - 1e-9 && *a <= 600.0 + 1e-9 && *a >= b - 1e-9);
        }
    }
}
