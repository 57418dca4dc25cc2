//! One-dimensional spall along z in r–z: a PEEK flyer plate strikes a PEEK target plate
//! (symmetric impact), uniform in r (two columns, symmetry on the outer face), as the 3D
//! solver's `tests/spall.rs`, whose module docs give the analytic picture: the releases
//! from the two free surfaces meet at `t_s = (D + δ)/c` a flyer thickness `δ` above the
//! target's rear surface, where the mean tension `κ ρ c v / 2` tears the material if it
//! reaches the spall strength, and nowhere else.

use coldspray_euler::rz::{RzBoundaries, RzEulerSolver, RzInitialState};
use coldspray_euler::{Boundary, EulerSettings, testing};
use coldspray_mesh::RzGrid;

const H: f64 = 10e-6;
const FLYER: usize = 20;
const TARGET: usize = 60;
const BELOW: usize = 12;
const ABOVE: usize = 6;
const N: usize = BELOW + TARGET + FLYER + ABOVE;
const NR: usize = 2;

struct Run {
    first_failure: Option<(f64, Vec<f64>)>,
    ever_failed: Vec<f64>,
    interior_void_volume: f64,
    interior_void: Vec<f64>,
    mass_error: f64,
    momentum_error: f64,
    t_end: f64,
}

fn z0() -> f64 {
    BELOW as f64 * H
}

fn run(v: f64, t_end: f64) -> Run {
    let grid = RzGrid::uniform([NR, N], NR as f64 * H, [0.0, N as f64 * H]);
    let bc = RzBoundaries::all(Boundary::Outflow).with_outer(Boundary::Symmetry);
    let mut e =
        RzEulerSolver::new(grid, vec![testing::peek()], bc, EulerSettings::default()).unwrap();
    let (z_top_target, z_top) = (z0() + TARGET as f64 * H, z0() + (TARGET + FLYER) as f64 * H);
    let init = RzInitialState {
        velocity: [0.0; 2],
        temperature: 296.15,
    };
    e.fill(0, |x| x[1] > z0() && x[1] < z_top, 2, init).unwrap();
    e.set_velocity(|x| {
        if (x[1] - z_top_target).abs() < 1e-3 * H {
            [0.0, -0.5 * v]
        } else if x[1] > z_top_target {
            [0.0, -v]
        } else {
            [0.0; 2]
        }
    });
    let c0 = e.conservation();
    let m0 = c0.mass[0];
    let scale: f64 = e
        .node_masses()
        .iter()
        .zip(e.velocities())
        .map(|(m, w)| m * w[1].abs())
        .sum();
    let height = |k: usize| (k as f64 + 0.5) * H;
    let mut out = Run {
        first_failure: None,
        ever_failed: Vec::new(),
        interior_void_volume: 0.0,
        interior_void: Vec::new(),
        mass_error: 0.0,
        momentum_error: 0.0,
        t_end,
    };
    let mut dt = e.stable_time_step().dt;
    while e.time() < t_end {
        dt = dt.min(t_end - e.time());
        dt = e.step(dt).unwrap().dt;
        let f = &e.cells().materials[0];
        // Uniform in r: both columns fail together.
        for k in 0..N {
            assert_eq!(f.failed[NR * k], f.failed[NR * k + 1], "row {k}");
        }
        let failed: Vec<f64> = (0..N).filter(|&k| f.failed[NR * k]).map(height).collect();
        if e.tensile_failures() > 0 && out.first_failure.is_none() {
            out.first_failure = Some((e.time(), failed.clone()));
        }
        for z in failed {
            if !out.ever_failed.contains(&z) {
                out.ever_failed.push(z);
            }
        }
        let cons = e.conservation();
        let m = cons.mass[0] + cons.outflow_mass[0];
        out.mass_error = out.mass_error.max((m - m0).abs() / m0);
        let expected = cons.expected_axial_momentum(c0.axial_momentum);
        out.momentum_error = out
            .momentum_error
            .max((cons.axial_momentum - expected).abs() / scale);
    }
    let phi = &e.cells().materials[0].volume_fraction;
    let full: Vec<usize> = (0..N).filter(|&k| phi[NR * k] > 1.0 - 1e-9).collect();
    let (lo, hi) = (full[0], *full.last().unwrap());
    for k in lo..=hi {
        let f = phi[NR * k];
        if f < 1.0 - 1e-9 {
            out.interior_void.push(height(k));
            out.interior_void_volume += (1.0 - f) * H;
        }
    }
    out
}

fn constants() -> (f64, f64, f64) {
    let mat = testing::peek();
    let (k, g) = (mat.bulk_modulus(), mat.shear_modulus());
    (
        mat.longitudinal_wave_speed(),
        k / (k + 4.0 / 3.0 * g),
        mat.tensile_failure.unwrap().spall_strength,
    )
}

fn threshold_velocity() -> f64 {
    let (c, kappa, strength) = constants();
    2.0 * strength / (kappa * testing::peek().density * c)
}

#[test]
fn void_opens_at_the_spall_plane_in_rz() {
    let c = constants().0;
    let v = 1.5 * threshold_velocity();
    let (delta, depth) = (FLYER as f64 * H, TARGET as f64 * H);
    let t_s = (depth + delta) / c;
    let r = run(v, t_s + 6.0 * delta / c);
    let z_s = z0() + delta * (1.0 - v / c);
    let opening = v * (r.t_end - t_s);
    let (t_f, first) = r.first_failure.as_ref().expect("no material failed");
    eprintln!(
        "r-z spall at v {v:.1} m/s: first failure at {:.2} ns (t_s {:.2} ns) at {:?} µm, plane {:.2} µm; ever failed {:?} µm; interior void {:.3} cells (ideal opening {:.3}); mass error {:.1e}, axial momentum error {:.1e}",
        t_f * 1e9,
        t_s * 1e9,
        first.iter().map(|z| z * 1e6).collect::<Vec<_>>(),
        z_s * 1e6,
        r.ever_failed.iter().map(|z| z * 1e6).collect::<Vec<_>>(),
        r.interior_void_volume / H,
        opening / H,
        r.mass_error,
        r.momentum_error
    );
    assert!(first.iter().all(|z| (z - z_s).abs() <= 2.0 * H));
    assert!((t_f - t_s).abs() < 3.0 * H / c);
    assert!(r.interior_void_volume > 0.5 * opening);
    for z in r.ever_failed.iter().chain(&r.interior_void) {
        assert!(
            *z <= z_s + 2.0 * H && *z >= z_s - opening - 2.0 * H,
            "void or failure at {z} m, outside the spall band around {z_s} m"
        );
    }
    assert!(r.mass_error < 1e-14, "mass error {}", r.mass_error);
    assert!(
        r.momentum_error < 1e-14,
        "momentum error {}",
        r.momentum_error
    );
}

#[test]
fn no_void_opens_below_the_strength_in_rz() {
    let c = constants().0;
    let v = 0.6 * threshold_velocity();
    let (delta, depth) = (FLYER as f64 * H, TARGET as f64 * H);
    let r = run(v, (depth + delta) / c + 4.0 * delta / c);
    eprintln!(
        "r-z, v {v:.1} m/s: failures {:?}, interior void {:?}",
        r.first_failure, r.interior_void
    );
    assert!(r.first_failure.is_none() && r.ever_failed.is_empty());
    assert!(r.interior_void.is_empty(), "void at {:?}", r.interior_void);
    assert!(r.mass_error < 1e-14 && r.momentum_error < 1e-14);
}
