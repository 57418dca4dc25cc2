use super::*;
use crate::grid_conduction::{GridBoundary, GridConduction, GridFace};
use crate::rz_test_support::cylinder_cooling;
use crate::test_support::{Rng, copper, peek, peek_constant};
use coldspray_mesh::RectilinearGrid;

fn full(n: usize) -> Vec<f64> {
    vec![1.0; n]
}

fn one(phi: &[f64]) -> [MaterialField<'_>; 1] {
    [MaterialField {
        volume_fraction: phi,
        density: None,
    }]
}

/// Max error at the cell centres of an infinite cylinder (one cell along z, insulated
/// ends) cooled from its surface held at 300 K, against the Bessel series, at `α t / R² = 0.1`.
fn cylinder_error(nr: usize) -> f64 {
    let (t0, ts, radius) = (500.0, 300.0, 10e-6);
    let mat = peek_constant();
    let alpha = mat.diffusivity(t0);
    let grid = RzGrid::uniform([nr, 1], radius, [0.0, 1e-6]);
    let boundary = RzBoundary::insulated().with(RzFace::RMax, FaceCondition::FixedTemperature(ts));
    let mut solver = RzGridConduction::new(&grid, vec![mat], boundary, Default::default()).unwrap();
    let phi = full(nr);
    let fields = one(&phi);
    let mut t = vec![t0; nr];
    let t_end = 0.1 * radius * radius / alpha;
    let dt_max = 0.4 * solver.stable_time_step(&fields, &t).unwrap();
    let steps = (t_end / dt_max).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        solver.step(&fields, &mut t, dt).unwrap();
    }
    (0..nr)
        .map(|i| {
            let r = grid.cell_center(i, 0)[0];
            (t[i] - cylinder_cooling(r, t_end, radius, alpha, t0, ts)).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn cooling_cylinder_matches_the_bessel_series_at_second_order() {
    let ns = [10, 20, 40];
    let errs: Vec<f64> = ns.iter().map(|&n| cylinder_error(n)).collect();
    for w in 0..ns.len() - 1 {
        let order = (errs[w] / errs[w + 1]).log2();
        eprintln!(
            "r-z cylinder: nr {} -> {}: max error {:.3e} -> {:.3e} K, observed order {order:.2}",
            ns[w],
            ns[w + 1],
            errs[w],
            errs[w + 1]
        );
        assert!(order > 1.8 && order < 2.3, "observed order {order}");
    }
    assert!(errs[2] < 0.1, "error {} K on a 200 K drop", errs[2]);
}

/// A graded r–z grid with PEEK, mixed PEEK–copper and void cells at random temperatures.
fn random_rings(rng: &mut Rng, n: [usize; 2]) -> (RzGrid, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let axis = |m: usize, rng: &mut Rng| {
        let mut x = vec![0.0];
        for _ in 0..m {
            let w = 1e-6 * (0.5 + rng.uniform());
            x.push(x.last().unwrap() + w);
        }
        x
    };
    let grid = RzGrid {
        r: axis(n[0], rng),
        z: axis(n[1], rng),
    };
    let cells = grid.cell_count();
    let mut peek_phi = vec![0.0; cells];
    let mut cu_phi = vec![0.0; cells];
    let mut rho = vec![0.0; cells];
    let mut t = vec![0.0; cells];
    for c in 0..cells {
        let r = rng.uniform();
        if r < 0.15 {
            // void
        } else if r < 0.3 {
            let f = rng.uniform();
            peek_phi[c] = 0.5 * f;
            cu_phi[c] = 0.5 * (1.0 - f);
        } else {
            peek_phi[c] = 0.3 + 0.7 * rng.uniform();
        }
        rho[c] = 1300.0 * (0.9 + 0.2 * rng.uniform());
        t[c] = 300.0 + 400.0 * rng.uniform();
    }
    (grid, peek_phi, cu_phi, rho, t)
}

#[test]
fn insulated_rings_conserve_enthalpy_to_round_off() {
    let mut rng = Rng(17);
    let (grid, peek_phi, cu_phi, rho, mut t) = random_rings(&mut rng, [9, 7]);
    let mut solver = RzGridConduction::new(
        &grid,
        vec![peek(), copper()],
        RzBoundary::insulated(),
        Default::default(),
    )
    .unwrap();
    let fields = [
        MaterialField {
            volume_fraction: &peek_phi,
            density: Some(&rho),
        },
        MaterialField {
            volume_fraction: &cu_phi,
            density: None,
        },
    ];
    let h0 = solver.total_enthalpy(&fields, &t).unwrap();
    let t_init = t.clone();
    for _ in 0..100 {
        let dt = 0.9 * solver.stable_time_step(&fields, &t).unwrap();
        let r = solver.step(&fields, &mut t, dt).unwrap();
        assert_eq!(r.boundary_heat, 0.0);
    }
    let h1 = solver.total_enthalpy(&fields, &t).unwrap();
    let moved: f64 = t.iter().zip(&t_init).map(|(a, b)| (a - b).abs()).sum();
    assert!(moved > 1.0, "heat must have moved");
    let rel = (h1 - h0).abs() / h0.abs();
    eprintln!("r-z insulated rings: relative enthalpy change {rel:.2e} after 100 steps");
    assert!(rel < 1e-13, "relative enthalpy change {rel}");
    for c in 0..t.len() {
        if peek_phi[c] + cu_phi[c] == 0.0 {
            assert_eq!(t[c], t_init[c], "void cell {c} must keep its temperature");
        }
    }
}

#[test]
fn fixed_faces_balance_enthalpy_against_boundary_heat_with_tabulated_capacity() {
    let grid = RzGrid::uniform([6, 10], 6e-6, [-10e-6, 0.0]);
    let boundary = RzBoundary::insulated()
        .with(RzFace::ZMax, FaceCondition::FixedTemperature(690.0))
        .with(RzFace::RMax, FaceCondition::FixedTemperature(300.0));
    let mut solver =
        RzGridConduction::new(&grid, vec![peek()], boundary, Default::default()).unwrap();
    let phi = full(grid.cell_count());
    let fields = one(&phi);
    let mut t = vec![320.0; grid.cell_count()];
    let h0 = solver.total_enthalpy(&fields, &t).unwrap();
    let mut inflow = 0.0;
    for _ in 0..400 {
        let dt = 0.8 * solver.stable_time_step(&fields, &t).unwrap();
        inflow += solver.step(&fields, &mut t, dt).unwrap().boundary_heat;
    }
    let h1 = solver.total_enthalpy(&fields, &t).unwrap();
    assert!(t.iter().any(|&v| v > 530.0) && t.iter().any(|&v| v < 350.0));
    let err = ((h1 - h0) - inflow).abs() / inflow.abs();
    eprintln!("r-z c_p(T): enthalpy change vs boundary heat, relative error {err:.2e}");
    assert!(err < 1e-11, "relative error {err}");
}

/// `C⁻¹ K x` of the insulated operator, from one step of a constant-`c_p` solver.
fn apply(solver: &mut RzGridConduction, phi: &[f64], x: &[f64], dt: f64) -> Vec<f64> {
    let mut t: Vec<f64> = x.iter().map(|v| 1000.0 + v).collect();
    solver.step(&one(phi), &mut t, dt).unwrap();
    t.iter()
        .zip(x)
        .map(|(t1, v)| (1000.0 + v - t1) / dt)
        .collect()
}

#[test]
fn stable_step_bounds_the_spectrum_and_the_scheme_grows_beyond_it() {
    let (nr, nz) = (8, 6);
    let grid = RzGrid::uniform([nr, nz], 8e-6, [0.0, 6e-6]);
    let mat = peek_constant();
    let mut solver = RzGridConduction::new(
        &grid,
        vec![mat],
        RzBoundary::insulated(),
        Default::default(),
    )
    .unwrap();
    let n = grid.cell_count();
    let phi = full(n);
    let check = |c: usize| {
        if (c % nr + c / nr) % 2 == 0 {
            1.0
        } else {
            -1.0
        }
    };
    let x0: Vec<f64> = (0..n).map(check).collect();
    let t0: Vec<f64> = x0.iter().map(|v| 350.0 + 50.0 * v).collect();
    let dt = solver.stable_time_step(&one(&phi), &t0).unwrap();
    // Largest eigenvalue of C⁻¹K by power iteration from the checkerboard.
    let mut x = x0.clone();
    let mut lambda = 0.0;
    for _ in 0..400 {
        let y = apply(&mut solver, &phi, &x, dt);
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        lambda = norm / xn;
        x = y.iter().map(|v| v / norm).collect();
    }
    let limit = 2.0 / lambda;
    eprintln!(
        "r-z stable step {dt:.4e} s, spectral limit 2/λ_max {limit:.4e} s, ratio {:.3}",
        dt / limit
    );
    assert!(dt <= limit * (1.0 + 1e-9), "step beyond the spectral limit");
    assert!(dt > 0.5 * limit, "step needlessly small");
    let run = |step: f64, solver: &mut RzGridConduction| {
        let mut t = t0.clone();
        for _ in 0..300 {
            solver.step(&one(&phi), &mut t, step).unwrap();
        }
        t.iter().map(|v| (v - 350.0).abs()).fold(0.0, f64::max)
    };
    // At the stable step the update is positive: the maximum principle holds.
    assert!(run(dt, &mut solver) <= 50.0 + 1e-9, "bounded at the limit");
    assert!(
        run(1.1 * limit, &mut solver) > 1e3,
        "grows beyond the spectral limit"
    );
}

#[test]
fn a_uniform_layer_conducts_as_the_3d_column() {
    let nz = 12;
    let length = 12e-6;
    let rz = RzGrid::uniform([3, nz], 3e-6, [0.0, length]);
    let h = length / nz as f64;
    let column = RectilinearGrid::uniform([1, 1, nz], [0.0; 3], [h, h, length]);
    let mat = peek();
    let mut a = RzGridConduction::new(
        &rz,
        vec![mat.clone()],
        RzBoundary::insulated().with(RzFace::ZMin, FaceCondition::FixedTemperature(600.0)),
        Default::default(),
    )
    .unwrap();
    let mut b = GridConduction::new(
        &column,
        vec![mat],
        GridBoundary::insulated().with(GridFace::ZMin, FaceCondition::FixedTemperature(600.0)),
        Default::default(),
    )
    .unwrap();
    let phi_rz = full(rz.cell_count());
    let phi_3d = full(nz);
    let mut ta = vec![300.0; rz.cell_count()];
    let mut tb = vec![300.0; nz];
    let dt = 0.5 * b.stable_time_step(&one(&phi_3d), &tb).unwrap();
    let (mut qa, mut qb) = (0.0, 0.0);
    for _ in 0..200 {
        qa += a.step(&one(&phi_rz), &mut ta, dt).unwrap().boundary_heat;
        qb += b.step(&one(&phi_3d), &mut tb, dt).unwrap().boundary_heat;
    }
    let mut worst: f64 = 0.0;
    for k in 0..nz {
        for i in 0..3 {
            worst = worst.max((ta[rz.cell_index(i, k)] - tb[k]).abs());
        }
    }
    eprintln!("r-z layer vs 3D column: max temperature difference {worst:.2e} K");
    assert!(worst < 1e-9, "max difference {worst} K");
    assert!(tb[0] > 500.0);
    // Heat per unit area of the bottom face is the same.
    let per_area_rz = qa / (std::f64::consts::PI * 9e-12);
    let per_area_3d = qb / (h * h);
    assert!((per_area_rz - per_area_3d).abs() < 1e-9 * per_area_3d);
}

#[test]
fn void_insulates_and_step_gives_the_same_bits_on_any_thread_count() {
    let mut rng = Rng(23);
    let (grid, peek_phi, cu_phi, rho, t0) = random_rings(&mut rng, [10, 9]);
    let boundary =
        RzBoundary::insulated().with(RzFace::ZMin, FaceCondition::FixedTemperature(500.0));
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s =
                RzGridConduction::new(&grid, vec![peek(), copper()], boundary, Default::default())
                    .unwrap();
            let fields = [
                MaterialField {
                    volume_fraction: &peek_phi,
                    density: Some(&rho),
                },
                MaterialField {
                    volume_fraction: &cu_phi,
                    density: None,
                },
            ];
            let mut t = t0.clone();
            let mut heat = 0.0;
            for _ in 0..20 {
                let dt = s.stable_time_step(&fields, &t).unwrap();
                heat += s.step(&fields, &mut t, dt).unwrap().boundary_heat;
            }
            (t, heat)
        })
    };
    let (a, ha) = run(1);
    let (b, hb) = run(3);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert_eq!(ha.to_bits(), hb.to_bits());
}

#[test]
fn bad_input_is_reported_not_panicked() {
    let grid = RzGrid::uniform([4, 1], 4e-6, [0.0, 1e-6]);
    let mut solver = RzGridConduction::new(
        &grid,
        vec![peek()],
        RzBoundary::insulated(),
        Default::default(),
    )
    .unwrap();
    let phi = full(4);
    let mut t = vec![300.0, 300.0, f64::NAN, 300.0];
    assert!(matches!(
        solver.step(&one(&phi), &mut t, 1e-9),
        Err(ThermalError::NonFiniteTemperature {
            location: "cell",
            index: 2,
            ..
        })
    ));
    let mut t = vec![300.0; 3];
    assert!(matches!(
        solver.step(&one(&phi), &mut t, 1e-9),
        Err(ThermalError::LengthMismatch { .. })
    ));
    let mut off_axis = grid.clone();
    off_axis.r.iter_mut().for_each(|r| *r += 1e-6);
    assert!(matches!(
        RzGridConduction::new(
            &off_axis,
            vec![peek()],
            RzBoundary::insulated(),
            Default::default()
        ),
        Err(ThermalError::InvalidParameter {
            field: "r-z grid first node radius",
            ..
        })
    ));
    let bad = RzBoundary::insulated().with(RzFace::RMax, FaceCondition::FixedTemperature(-1.0));
    assert!(RzGridConduction::new(&grid, vec![peek()], bad, Default::default()).is_err());
}

#[test]
fn added_heat_raises_enthalpy_by_exactly_that_heat() {
    let grid = RzGrid::uniform([3, 1], 3e-6, [0.0, 1e-6]);
    let solver = RzGridConduction::new(
        &grid,
        vec![peek()],
        RzBoundary::insulated(),
        Default::default(),
    )
    .unwrap();
    let phi = vec![1.0, 0.4, 0.0];
    let mut t = vec![300.0; 3];
    let h0 = solver.total_enthalpy(&one(&phi), &t).unwrap();
    let lost = solver
        .add_heat(&one(&phi), &mut t, &[1e-9, 2e-10, 5e-11])
        .unwrap();
    let h1 = solver.total_enthalpy(&one(&phi), &t).unwrap();
    assert_eq!(lost, 5e-11);
    assert!(((h1 - h0) - 1.2e-9).abs() < 1e-12 * 1.2e-9);
    let mut v = vec![0.0; 3];
    solver.cell_volumes_into(&mut v).unwrap();
    assert!((v.iter().sum::<f64>() - std::f64::consts::PI * 9e-12 * 1e-6).abs() < 1e-27);
}
