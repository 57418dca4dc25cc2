use super::*;
use crate::test_support::{Rng, copper, erfc, peek, peek_constant};

fn column(nz: usize, length: f64) -> RectilinearGrid {
    let h = length / nz as f64;
    RectilinearGrid::uniform([1, 1, nz], [0.0; 3], [h, h, length])
}

fn full(n: usize) -> Vec<f64> {
    vec![1.0; n]
}

/// Max error at the cell centres of a 1D column heated from a fixed face, against
/// `T0 + (Ts − T0) erfc(z / 2√(αt))`.
fn erfc_error(nz: usize) -> f64 {
    let (t0, ts, length) = (300.0, 600.0, 20e-6);
    let mat = peek_constant();
    let alpha = mat.diffusivity(t0);
    let grid = column(nz, length);
    let boundary =
        GridBoundary::insulated().with(GridFace::ZMin, FaceCondition::FixedTemperature(ts));
    let mut solver = GridConduction::new(&grid, vec![mat], boundary, Default::default()).unwrap();
    let phi = full(nz);
    let fields = [MaterialField {
        volume_fraction: &phi,
        density: None,
    }];
    let mut t = vec![t0; nz];
    let t_end = (length / 5.0).powi(2) / (4.0 * alpha);
    let dt_max = 0.4 * solver.stable_time_step(&fields, &t).unwrap();
    let steps = (t_end / dt_max).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        solver.step(&fields, &mut t, dt).unwrap();
    }
    (0..nz)
        .map(|k| {
            let z = grid.cell_center(0, 0, k)[2];
            let exact = t0 + (ts - t0) * erfc(z / (2.0 * (alpha * t_end).sqrt()));
            (t[k] - exact).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn semi_infinite_column_matches_erfc_at_second_order() {
    let ns = [20, 40, 80, 160];
    let errs: Vec<f64> = ns.iter().map(|&n| erfc_error(n)).collect();
    for w in 0..ns.len() - 1 {
        let order = (errs[w] / errs[w + 1]).log2();
        eprintln!(
            "grid erfc: n {} -> {}: max error {:.3e} -> {:.3e} K, observed order {order:.2}",
            ns[w],
            ns[w + 1],
            errs[w],
            errs[w + 1]
        );
        assert!(order > 1.8, "observed order {order}");
    }
    assert!(errs[3] < 0.05, "error {} K on 300 K rise", errs[3]);
}

#[test]
fn uniform_grid_stable_step_is_rho_c_h2_over_6k_and_sharp() {
    let n = 6;
    let h = 1e-6;
    let grid = RectilinearGrid::uniform([n; 3], [0.0; 3], [n as f64 * h; 3]);
    let mat = peek_constant();
    let boundary = GridBoundary::insulated();
    let mut solver =
        GridConduction::new(&grid, vec![mat.clone()], boundary, Default::default()).unwrap();
    let phi = full(n * n * n);
    let fields = [MaterialField {
        volume_fraction: &phi,
        density: None,
    }];
    // Checkerboard: the fastest mode of the scheme.
    let check = |c: usize| {
        let (i, j, k) = (c % n, (c / n) % n, c / (n * n));
        if (i + j + k) % 2 == 0 { 400.0 } else { 300.0 }
    };
    let t0: Vec<f64> = (0..n * n * n).map(check).collect();
    let dt = solver.stable_time_step(&fields, &t0).unwrap();
    let expect = mat.density * 1000.0 * h * h / (6.0 * mat.conductivity);
    // Interior cells set the limit; boundary cells have fewer faces.
    assert!((dt - expect).abs() < 1e-12 * expect, "{dt} vs {expect}");
    let run = |factor: f64, solver: &mut GridConduction| {
        let mut t = t0.clone();
        for _ in 0..200 {
            solver.step(&fields, &mut t, factor * dt).unwrap();
        }
        t.iter().map(|v| (v - 350.0).abs()).fold(0.0, f64::max)
    };
    assert!(run(0.99, &mut solver) <= 50.0, "bounded below the limit");
    assert!(run(1.2, &mut solver) > 1e3, "grows beyond the limit");
}

fn random_box(
    rng: &mut Rng,
    n: [usize; 3],
) -> (RectilinearGrid, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    // Graded spacing on every axis.
    let axis = |m: usize, rng: &mut Rng| {
        let mut x = vec![0.0];
        for _ in 0..m {
            let w = 1e-6 * (0.5 + rng.uniform());
            x.push(x.last().unwrap() + w);
        }
        x
    };
    let grid = RectilinearGrid {
        x: axis(n[0], rng),
        y: axis(n[1], rng),
        z: axis(n[2], rng),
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
fn insulated_box_conserves_enthalpy_to_round_off() {
    let mut rng = Rng(7);
    let (grid, peek_phi, cu_phi, rho, mut t) = random_box(&mut rng, [7, 6, 5]);
    let mut solver = GridConduction::new(
        &grid,
        vec![peek(), copper()],
        GridBoundary::insulated(),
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
    let moved: f64 = t
        .iter()
        .zip(&t_init)
        .map(|(a, b)| (a - b).abs())
        .sum::<f64>();
    assert!(moved > 1.0, "heat must have moved");
    let rel = (h1 - h0).abs() / h0.abs();
    eprintln!("grid insulated box: relative enthalpy change {rel:.2e} after 100 steps");
    assert!(rel < 1e-13, "relative enthalpy change {rel}");
    // Void cells keep their temperature.
    for c in 0..t.len() {
        if peek_phi[c] + cu_phi[c] == 0.0 {
            assert_eq!(t[c], t_init[c]);
        }
    }
}

#[test]
fn tabulated_heat_capacity_balances_enthalpy_against_boundary_heat() {
    let n = [4, 4, 12];
    let grid = RectilinearGrid::uniform(n, [0.0; 3], [4e-6, 4e-6, 12e-6]);
    let boundary = GridBoundary::insulated()
        .with(GridFace::ZMin, FaceCondition::FixedTemperature(690.0))
        .with(GridFace::XMax, FaceCondition::FixedTemperature(300.0));
    let mut solver =
        GridConduction::new(&grid, vec![peek()], boundary, Default::default()).unwrap();
    let phi = full(grid.cell_count());
    let fields = [MaterialField {
        volume_fraction: &phi,
        density: None,
    }];
    let mut t = vec![320.0; grid.cell_count()];
    let h0 = solver.total_enthalpy(&fields, &t).unwrap();
    let mut inflow = 0.0;
    for _ in 0..400 {
        let dt = 0.8 * solver.stable_time_step(&fields, &t).unwrap();
        inflow += solver.step(&fields, &mut t, dt).unwrap().boundary_heat;
    }
    let h1 = solver.total_enthalpy(&fields, &t).unwrap();
    // The heated zone crosses the table's knots (every 25 K from 300 K to 525 K) and its
    // end, above which c_p is held.
    assert!(t.iter().any(|&v| v > 530.0) && t.iter().any(|&v| v < 350.0));
    let err = ((h1 - h0) - inflow).abs() / inflow.abs();
    eprintln!("grid c_p(T): enthalpy change vs boundary heat, relative error {err:.2e}");
    assert!(err < 1e-11, "relative error {err}");
}

#[test]
fn void_insulates_a_hot_peek_block() {
    let n = [8, 3, 3];
    let grid = RectilinearGrid::uniform(n, [0.0; 3], [8e-6, 3e-6, 3e-6]);
    let cells = grid.cell_count();
    let mut phi = vec![0.0; cells];
    for c in 0..cells {
        let i = c % 8;
        phi[c] = match i {
            0..=3 => 1.0,
            4 => 0.5,
            _ => 0.0,
        };
    }
    let boundary =
        GridBoundary::insulated().with(GridFace::XMax, FaceCondition::FixedTemperature(300.0));
    let mut solver =
        GridConduction::new(&grid, vec![peek()], boundary, Default::default()).unwrap();
    let fields = [MaterialField {
        volume_fraction: &phi,
        density: None,
    }];
    let mut t: Vec<f64> = (0..cells)
        .map(|c| if c % 8 <= 4 { 600.0 } else { 300.0 })
        .collect();
    let h0 = solver.total_enthalpy(&fields, &t).unwrap();
    for _ in 0..50 {
        let dt = solver.stable_time_step(&fields, &t).unwrap();
        let r = solver.step(&fields, &mut t, dt).unwrap();
        assert_eq!(r.boundary_heat, 0.0);
    }
    let h1 = solver.total_enthalpy(&fields, &t).unwrap();
    assert_eq!(h0, h1);
    for c in 0..cells {
        assert_eq!(t[c], if c % 8 <= 4 { 600.0 } else { 300.0 });
    }
}

#[test]
fn step_gives_the_same_bits_on_any_thread_count() {
    let mut rng = Rng(11);
    let (grid, peek_phi, cu_phi, rho, t0) = random_box(&mut rng, [9, 8, 7]);
    let boundary =
        GridBoundary::insulated().with(GridFace::YMin, FaceCondition::FixedTemperature(500.0));
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s =
                GridConduction::new(&grid, vec![peek(), copper()], boundary, Default::default())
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
    let grid = column(4, 4e-6);
    let mut solver = GridConduction::new(
        &grid,
        vec![peek()],
        GridBoundary::insulated(),
        Default::default(),
    )
    .unwrap();
    let phi = full(4);
    let fields = [MaterialField {
        volume_fraction: &phi,
        density: None,
    }];
    let mut t = vec![300.0, 300.0, f64::NAN, 300.0];
    assert!(matches!(
        solver.step(&fields, &mut t, 1e-9),
        Err(ThermalError::NonFiniteTemperature {
            location: "cell",
            index: 2,
            ..
        })
    ));
    let mut t = vec![300.0; 3];
    assert!(matches!(
        solver.step(&fields, &mut t, 1e-9),
        Err(ThermalError::LengthMismatch { .. })
    ));
    let mut t = vec![300.0; 4];
    assert!(matches!(
        solver.step(&fields, &mut t, -1.0),
        Err(ThermalError::InvalidTimeStep { .. })
    ));
    let bad =
        GridBoundary::insulated().with(GridFace::XMin, FaceCondition::FixedTemperature(f64::NAN));
    assert!(GridConduction::new(&grid, vec![peek()], bad, Default::default()).is_err());
}

#[test]
fn added_heat_raises_enthalpy_by_exactly_that_heat() {
    let grid = column(3, 3e-6);
    let solver = GridConduction::new(
        &grid,
        vec![peek()],
        GridBoundary::insulated(),
        Default::default(),
    )
    .unwrap();
    let phi = vec![1.0, 0.4, 0.0];
    let fields = [MaterialField {
        volume_fraction: &phi,
        density: None,
    }];
    let mut t = vec![300.0; 3];
    let h0 = solver.total_enthalpy(&fields, &t).unwrap();
    let lost = solver
        .add_heat(&fields, &mut t, &[1e-6, 2e-7, 5e-8])
        .unwrap();
    let h1 = solver.total_enthalpy(&fields, &t).unwrap();
    assert_eq!(lost, 5e-8);
    assert!(((h1 - h0) - 1.2e-6).abs() < 1e-12 * 1.2e-6 + 1e-20);
    assert!(t[0] > 300.0 && t[1] > 300.0 && t[2] == 300.0);
}
