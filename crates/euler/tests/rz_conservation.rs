//! The r–z solver: conservation of mass and axial momentum, a uniform translation, a
//! uniformly compressed can in equilibrium, and the advection of a ring (torus) of material
//! through void along z and by a homologous radial expansion.

use coldspray_euler::rz::{RzBoundaries, RzEulerSolver, RzInitialState};
use coldspray_euler::{Boundary, EulerSettings, testing};
use coldspray_mesh::RzGrid;

const H: f64 = 0.25e-3;

fn init(v: [f64; 2]) -> RzInitialState {
    RzInitialState {
        velocity: v,
        temperature: 298.15,
    }
}

/// Mass-weighted mean of `f(r, z)` over material 0 (cell centres; radii at the ring centroid).
fn mean_of(e: &RzEulerSolver, f: impl Fn(f64, f64) -> f64) -> (f64, f64) {
    let g = e.grid();
    let [nr, nz] = g.cells();
    let fm = &e.cells().materials[0];
    let (mut a, mut b) = (0.0, 0.0);
    for k in 0..nz {
        for i in 0..nr {
            let c = g.cell_index(i, k);
            let m = fm.density[c] * fm.volume_fraction[c] * g.cell_volume(i, k);
            a += m * f(g.centroid_radius(i), g.cell_center(i, k)[1]);
            b += m;
        }
    }
    (a / b, b)
}

#[test]
fn a_block_translating_along_z_stays_uniform_and_keeps_mass_and_axial_momentum() {
    let grid = RzGrid::uniform([16, 48], 16.0 * H, [0.0, 48.0 * H]);
    let bc = RzBoundaries::all(Boundary::Symmetry).with_outer(Boundary::Outflow);
    let mut e =
        RzEulerSolver::new(grid, vec![testing::copper()], bc, EulerSettings::default()).unwrap();
    let v0 = -500.0;
    e.fill(
        0,
        |x| x[0] < 6.3 * H && x[1] > 20.2 * H && x[1] < 40.7 * H,
        4,
        init([0.0, v0]),
    )
    .unwrap();
    let c0 = e.conservation();
    let (z0, _) = mean_of(&e, |_, z| z);
    let mut t = 0.0;
    for _ in 0..150 {
        let dt = e.stable_time_step().dt.min(e.last_stable_step().dt);
        e.step(dt).unwrap();
        t += dt;
    }
    let c = e.conservation();
    let dm = (c.mass[0] - c0.mass[0]).abs() / c0.mass[0];
    let p_err = (c.axial_momentum - c.expected_axial_momentum(c0.axial_momentum)).abs()
        / c0.axial_momentum.abs();
    let (mut vr, mut vz) = (0.0f64, 0.0f64);
    let mmax = e.node_masses().iter().cloned().fold(0.0, f64::max);
    for (n, v) in e.velocities().iter().enumerate() {
        if e.node_masses()[n] > 1e-6 * mmax {
            vr = vr.max(v[0].abs());
            if (v[1] - v0).abs() > vz {
                eprintln!(
                    "node {n} at {:?}: v {v:?}, mass {:.3e}",
                    e.node_position(n),
                    e.node_masses()[n] / mmax
                );
            }
            vz = vz.max((v[1] - v0).abs());
        }
    }
    let (z1, _) = mean_of(&e, |_, z| z);
    let moved = (z1 - z0) / (v0 * t);
    eprintln!(
        "translation over {:.1} cells: mass error {dm:.1e}, momentum error {p_err:.1e}, max |v_r| {vr:.1e}, max |v_z - v0| {vz:.1e}, centroid moved {moved:.12} of v t",
        (v0 * t).abs() / H
    );
    assert!((v0 * t).abs() > 3.0 * H);
    assert!(dm < 1e-13, "mass error {dm}");
    assert!(p_err < 1e-13, "axial momentum error {p_err}");
    assert!(vr < 1e-9 * v0.abs(), "spurious radial velocity {vr}");
    assert!(vz < 1e-9 * v0.abs(), "axial velocity not uniform: {vz}");
    // The centroid from the cell centres of the edge cells: a thousandth of a cell.
    assert!(
        (z1 - z0 - v0 * t).abs() < 1e-2 * H,
        "centroid moved {moved} of v t"
    );
}

#[test]
fn a_uniformly_compressed_can_is_in_equilibrium() {
    let grid = RzGrid::uniform([10, 10], 10.0 * H, [0.0, 10.0 * H]);
    let mut e = RzEulerSolver::new(
        grid,
        vec![testing::peek()],
        RzBoundaries::default(),
        EulerSettings::default(),
    )
    .unwrap();
    e.fill(0, |_| true, 1, init([0.0; 2])).unwrap();
    let rho0 = e.materials()[0].density;
    for d in e.cells_mut().materials[0].density.iter_mut() {
        *d = 1.01 * rho0;
    }
    e.refresh_nodes();
    let dt = e.stable_time_step().dt;
    for _ in 0..5 {
        e.step(dt).unwrap();
    }
    let vmax = e
        .velocities()
        .iter()
        .map(|v| v[0].abs().max(v[1].abs()))
        .fold(0.0, f64::max);
    // The pressure (about 60 MPa) would drive ~10 m/s within a step if unbalanced.
    eprintln!("compressed can: max |v| {vmax:.2e} m/s");
    assert!(vmax < 1e-9, "max velocity {vmax}");
}

/// PEEK made nearly stress free (moduli of 1 Pa, no cut-off): a tracer that the imposed
/// velocity carries, its waves so slow that the advection sets the step.
fn tracer() -> coldspray_material::Material {
    let mut m = testing::peek();
    m.youngs_modulus = 1.0;
    m.eos = coldspray_material::Eos::Linear { bulk_modulus: 1.0 };
    m.tensile_failure = None;
    m
}

/// A torus of tracer (tube radius `a` about the circle `r = rc` at height `zc`) in void,
/// advected with the velocity field `field` imposed at every step, for `steps` steps of
/// `dt`. Returns the solver.
fn advect_ring(
    n: [usize; 2],
    rc: f64,
    zc: f64,
    a: f64,
    field: impl Fn([f64; 2]) -> [f64; 2],
    dt: f64,
    steps: usize,
) -> (RzEulerSolver, f64) {
    let grid = RzGrid::uniform(n, n[0] as f64 * H, [0.0, n[1] as f64 * H]);
    let bc = RzBoundaries::all(Boundary::Outflow);
    let mut e = RzEulerSolver::new(grid, vec![tracer()], bc, EulerSettings::default()).unwrap();
    let inside = |x: [f64; 2]| (x[0] - rc).powi(2) + (x[1] - zc).powi(2) < a * a;
    e.fill(0, inside, 8, init([0.0; 2])).unwrap();
    let m0 = e.conservation().mass[0];
    for _ in 0..steps {
        e.set_velocity(&field);
        e.step(dt).unwrap();
    }
    (e, m0)
}

/// Where `Σ φ` falls through ½ along the line `r = r_at` upwards from `z_from` (m).
fn edge_along_z(e: &RzEulerSolver, i: usize, k_from: usize) -> f64 {
    let g = e.grid();
    let f = e.material_fraction();
    let nz = g.cells()[1];
    for k in k_from..nz - 1 {
        let (a, b) = (f[g.cell_index(i, k)], f[g.cell_index(i, k + 1)]);
        if a >= 0.5 && b < 0.5 {
            let (z0, z1) = (g.cell_center(i, k)[1], g.cell_center(i, k + 1)[1]);
            return z0 + (a - 0.5) / (a - b) * (z1 - z0);
        }
    }
    f64::NAN
}

/// Where `Σ φ` falls through ½ along the row `k` outwards from `i_from` (m).
fn edge_along_r(e: &RzEulerSolver, k: usize, i_from: usize) -> f64 {
    let g = e.grid();
    let f = e.material_fraction();
    let nr = g.cells()[0];
    for i in i_from..nr - 1 {
        let (a, b) = (f[g.cell_index(i, k)], f[g.cell_index(i + 1, k)]);
        if a >= 0.5 && b < 0.5 {
            let (r0, r1) = (g.cell_center(i, k)[0], g.cell_center(i + 1, k)[0]);
            return r0 + (a - 0.5) / (a - b) * (r1 - r0);
        }
    }
    f64::NAN
}

#[test]
fn a_ring_advected_along_z_keeps_its_mass_and_a_sharp_interface() {
    let (rc, zc, a) = (8.0 * H, 8.0 * H, 4.5 * H);
    let w = 100.0;
    // Courant number 0.3: 100 steps carry the ring 30 cells.
    let dt = 0.3 * H / w;
    let (e, m0) = advect_ring([20, 52], rc, zc, a, |_| [0.0, w], dt, 100);
    let travel = w * dt * 100.0;
    let c = e.conservation();
    let dm = (c.mass[0] + c.outflow_mass[0] - m0).abs() / m0;
    let (zbar, _) = mean_of(&e, |_, z| z);
    let (rbar, _) = mean_of(&e, |r, _| r);
    // The top of the tube above its centre circle, and its outer edge at its centre height.
    let top = edge_along_z(&e, (rc / H) as usize, ((zc + travel) / H) as usize);
    let outer = edge_along_r(&e, ((zc + travel) / H) as usize, (rc / H) as usize);
    let (top_err, outer_err) = (
        (top - (zc + travel + a)).abs() / H,
        (outer - (rc + a)).abs() / H,
    );
    eprintln!(
        "ring along z over {:.0} cells: mass error {dm:.1e}, centroid z error {:.3} cells, r error {:.3} cells, top edge {top_err:.2} cells, outer edge {outer_err:.2} cells off",
        travel / H,
        (zbar - zc - travel).abs() / H,
        (rbar - mean_of_initial_ring(rc, a)).abs() / H,
    );
    assert!(dm < 1e-13, "mass error {dm}");
    // Measured 0.06 and 0.08 cells; the issue asks for two cells.
    assert!(
        top_err < 0.5 && outer_err < 0.5,
        "interface {top_err}, {outer_err} cells off"
    );
    assert!((zbar - zc - travel).abs() < 0.1 * H);
    // The interface stays sharp: few mixed cells (a diffused tube would smear over many).
    let f = e.material_fraction();
    let mixed = f.iter().filter(|&&x| x > 0.01 && x < 0.99).count();
    let perimeter_cells = 2.0 * std::f64::consts::PI * a / H;
    eprintln!("mixed cells {mixed}, perimeter {perimeter_cells:.0} cells");
    assert!(
        (mixed as f64) < 2.5 * perimeter_cells,
        "{mixed} mixed cells"
    );
}

/// Mass-weighted mean radius of a torus of tube radius `a` about `rc`: `rc + a²/(4 rc)`.
fn mean_of_initial_ring(rc: f64, a: f64) -> f64 {
    rc + a * a / (4.0 * rc)
}

/// A ring carried outwards by the divergence-free radial flow `v_r = C / r` (linear inside
/// `r1`, where only void lies): every point moves as `r² = r0² + 2 C t`, so the mass-weighted
/// mean of `r²` grows by exactly `2 C t` and the outer edge of the tube at its centre height
/// lies at `sqrt((rc + a)² + 2 C t)`.
#[test]
fn a_ring_in_a_divergence_free_radial_flow_follows_it() {
    let (rc, zc, a) = (6.0 * H, 10.0 * H, 3.5 * H);
    let r1 = 2.0 * H;
    let cflow = 50.0 * H;
    // Courant number 0.3 where the flow is fastest (at r1).
    let dt = 0.3 * H / (cflow / r1);
    let steps = 88;
    let field = |x: [f64; 2]| [cflow * x[0] / x[0].max(r1).powi(2), 0.0];
    let grid = RzGrid::uniform([28, 20], 28.0 * H, [0.0, 20.0 * H]);
    let bc = RzBoundaries::all(Boundary::Outflow);
    let mut e = RzEulerSolver::new(grid, vec![tracer()], bc, EulerSettings::default()).unwrap();
    let inside = |x: [f64; 2]| (x[0] - rc).powi(2) + (x[1] - zc).powi(2) < a * a;
    e.fill(0, inside, 8, init([0.0; 2])).unwrap();
    let m0 = e.conservation().mass[0];
    let (r2_0, _) = mean_of(&e, |r, _| r * r);
    for _ in 0..steps {
        e.set_velocity(field);
        e.step(dt).unwrap();
    }
    let t = e.time();
    let c = e.conservation();
    let dm = (c.mass[0] + c.outflow_mass[0] - m0).abs() / m0;
    let (r2, _) = mean_of(&e, |r, _| r * r);
    let r2_exact = r2_0 + 2.0 * cflow * t;
    let out_exact = ((rc + a).powi(2) + 2.0 * cflow * t).sqrt();
    let outer = edge_along_r(&e, (zc / H) as usize, (out_exact / H) as usize - 3);
    let outer_err = (outer - out_exact).abs() / H;
    let mean_err = (r2.sqrt() - r2_exact.sqrt()).abs() / H;
    eprintln!(
        "ring in the radial flow ({:.1} cells outwards at its outer edge): mass error {dm:.1e}, rms radius error {mean_err:.3} cells, outer edge {outer_err:.2} cells off",
        (out_exact - rc - a) / H,
    );
    assert!(out_exact - rc - a > 4.0 * H);
    assert!(dm < 1e-13, "mass error {dm}");
    assert!(mean_err < 0.2, "rms radius {mean_err} cells off");
    // Measured below 0.01 cells; the issue asks for two cells.
    assert!(outer_err < 0.5, "outer edge {outer_err} cells off");
}

/// A copper slug driven into a PEEK substrate (two materials, mixed cells at the contact,
/// the PEEK cut-off active, a non-reflecting outer face, outflow at the top, fixed bottom):
/// each material's mass to round-off and the axial momentum against the ledger.
#[test]
fn a_copper_slug_into_peek_keeps_each_mass_and_the_axial_momentum_ledger() {
    let grid = RzGrid::uniform([24, 40], 24.0 * H, [-20.0 * H, 20.0 * H]);
    let bc = RzBoundaries::all(Boundary::NonReflecting)
        .with_bottom(Boundary::Fixed)
        .with_top(Boundary::Outflow);
    let mut e = RzEulerSolver::new(
        grid,
        vec![testing::peek(), testing::copper()],
        bc,
        EulerSettings::default(),
    )
    .unwrap();
    e.fill(0, |x| x[1] < 0.0, 4, init([0.0; 2])).unwrap();
    e.fill(
        1,
        |x| x[0] < 4.3 * H && x[1] > 0.2 * H && x[1] < 12.4 * H,
        4,
        init([0.0, -300.0]),
    )
    .unwrap();
    let c0 = e.conservation();
    for _ in 0..200 {
        let dt = e.stable_time_step().dt.min(e.last_stable_step().dt);
        e.step(dt).unwrap();
    }
    let c = e.conservation();
    let mass_err: [f64; 2] =
        std::array::from_fn(|m| (c.mass[m] + c.outflow_mass[m] - c0.mass[m]).abs() / c0.mass[m]);
    let p_err = (c.axial_momentum - c.expected_axial_momentum(c0.axial_momentum)).abs()
        / c0.axial_momentum.abs();
    let energy = (c.kinetic_energy
        + c.internal_energy
        + c.hourglass_work
        + c.remap_kinetic_loss
        + c.constraint_kinetic
        + c.outflow_energy
        - c.boundary_work
        - c0.kinetic_energy)
        / c0.kinetic_energy;
    let mixed = (0..e.grid().cell_count())
        .filter(|&cc| {
            let f = &e.cells().materials;
            f[0].volume_fraction[cc] > 1e-3 && f[1].volume_fraction[cc] > 1e-3
        })
        .count();
    eprintln!(
        "slug into PEEK: mass errors {:.1e} / {:.1e}, axial momentum error {p_err:.1e}, energy balance {:+.2} %, {mixed} cells holding both, {} torn last step, t = {:.1} ns",
        mass_err[0],
        mass_err[1],
        100.0 * energy,
        e.tensile_failures(),
        e.time() * 1e9
    );
    assert!(mixed > 0);
    assert!(
        mass_err.iter().all(|&x| x < 1e-13),
        "mass errors {mass_err:?}"
    );
    assert!(p_err < 1e-12, "axial momentum error {p_err}");
    assert!(energy.abs() < 0.05, "energy balance {energy}");
}

/// The same run on one and on two threads gives the same bits.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let grid = RzGrid::uniform([12, 20], 12.0 * H, [-10.0 * H, 10.0 * H]);
            let bc = RzBoundaries::all(Boundary::NonReflecting).with_top(Boundary::Outflow);
            let mut e = RzEulerSolver::new(
                grid,
                vec![testing::peek(), testing::copper()],
                bc,
                EulerSettings::default(),
            )
            .unwrap();
            e.fill(0, |x| x[1] < 0.0, 2, init([0.0; 2])).unwrap();
            e.fill(
                1,
                |x| x[0] < 3.3 * H && x[1] > 0.1 * H && x[1] < 6.4 * H,
                2,
                init([0.0, -300.0]),
            )
            .unwrap();
            for _ in 0..40 {
                let dt = e.stable_time_step().dt.min(e.last_stable_step().dt);
                e.step(dt).unwrap();
            }
            (e.cells().clone(), e.velocities().to_vec())
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.0 == b.0, "cell states differ");
    assert!(a.1 == b.1, "velocities differ");
}
