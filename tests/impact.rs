//! The paper's impact end to end (a 20 µm copper particle on PEEK, quarter model) at a
//! coarse resolution that keeps the suite fast. The paper's own numbers (Abaqus CEL at
//! 50 cells per diameter) are compared in the README, not asserted here: these tests check
//! the mechanics the model must get right at any resolution.

// Index loops over the three axes read as the formulas they implement.
#![allow(clippy::needless_range_loop)]

use coldspray::coupling::CouplingSettings;
use coldspray::euler::{Boundaries, Boundary, EulerSettings};
use coldspray::heat::HeatSettings;
use coldspray::impact::{ImpactModel, ImpactSetup};
use coldspray::lagrange::SolverSettings;
use coldspray::material::{ZERO_CELSIUS_K, library};
use coldspray::mesh::{RectilinearGrid, Symmetry, sphere};
use coldspray::{Case, ImpactRun, ImpactSummary, Outcome, Silent, run_impact};

/// The baseline case at `cells` per diameter, `velocity` m/s, to `end_ns`.
fn case(cells: u32, velocity: f64, end_ns: f64) -> Case {
    let mut c = Case::default();
    for kv in [
        format!("mesh.cells_per_diameter={cells}"),
        format!("particle.velocity_m_s={velocity}"),
        format!("end_time_ns={end_ns}"),
        "output.interval_ns=10".to_string(),
    ] {
        c.set(&kv).unwrap();
    }
    c
}

fn solve(c: &Case) -> ImpactSummary {
    let run = ImpactRun::build(c).unwrap();
    run_impact(run, None, &mut Silent).unwrap().0.summary
}

#[test]
fn the_default_case_is_the_papers_baseline() {
    let c = Case::default();
    c.validate().unwrap();
    assert_eq!(c.particle.diameter_um, 20.0);
    assert_eq!(c.particle.velocity_m_s, 400.0);
    assert_eq!(c.particle.temperature_c, 150.0);
    assert_eq!(c.substrate.temperature_c, 25.0);
    assert_eq!(c.substrate.material, "peek");
    assert_eq!(c.contact.friction, 0.35);
    assert_eq!(c.mesh.symmetry, Symmetry::Quarter);
}

/// At 400 m/s the particle penetrates, stops, rebounds and leaves a crater (paper, Fig 2).
#[test]
fn baseline_rebounds_and_leaves_a_crater() {
    let s = solve(&case(6, 400.0, 220.0));
    println!("{s:#?}");
    assert_eq!(s.outcome, Outcome::Rebounded, "{s:?}");
    assert!(s.rebound_velocity_m_s > 0.0);
    assert!(s.crater_depth_um > 0.2 * s.diameter_um && s.crater_depth_um < s.diameter_um);
    assert!(
        s.max_penetration_um > s.crater_depth_um,
        "elastic recovery of the crater"
    );
    assert!(s.time_of_max_penetration_ns > 30.0 && s.time_of_max_penetration_ns < 150.0);
    // Adiabatic heating warms the polymer but the Johnson–Cook law caps it at Tm = 341 °C.
    assert!(s.max_substrate_temperature_c > 40.0 && s.max_substrate_temperature_c <= 341.0 + 1e-9);
    assert!(s.energy_error < 0.02, "energy error {}", s.energy_error);
    // Material hardly flows into the particle: the least overlap the cells allow (7.2 % of
    // the particle volume at 10 cells per diameter, more at this coarse 6) stays bounded.
    assert!(
        s.max_leakage_fraction < 0.2,
        "leakage {}",
        s.max_leakage_fraction
    );
}

/// The crater deepens with the impact velocity (paper, Fig 5).
#[test]
fn crater_depth_grows_with_velocity() {
    let slow = solve(&case(6, 300.0, 120.0));
    let fast = solve(&case(6, 500.0, 120.0));
    println!(
        "crater 300 m/s {:.2} µm, 500 m/s {:.2} µm",
        slow.crater_depth_um, fast.crater_depth_um
    );
    assert!(fast.max_penetration_um > slow.max_penetration_um + 2.0);
}

/// The same run on one and on two threads gives the same bits.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let c = case(6, 400.0, 30.0);
    let on = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| solve(&c))
    };
    let (a, b) = (on(1), on(2));
    assert_eq!(a.crater_depth_um.to_bits(), b.crater_depth_um.to_bits());
    assert_eq!(
        a.max_penetration_um.to_bits(),
        b.max_penetration_um.to_bits()
    );
    assert_eq!(
        a.rebound_velocity_m_s.to_bits(),
        b.rebound_velocity_m_s.to_bits()
    );
    assert_eq!(a.energies, b.energies);
}

/// A full (unsymmetric) particle hits a free PEEK block floating in void: no boundary
/// touches the material, so the momentum of particle plus substrate is conserved, up to
/// what the substrate's mass cut-off records, with the particle subcycled or not.
#[test]
fn coupled_impact_on_a_free_block_conserves_momentum() {
    for subcycling in [true, false] {
        free_block_momentum(subcycling);
    }
}

fn free_block_momentum(subcycling: bool) {
    let dp = 20e-6;
    let h = dp / 5.0;
    let grid = RectilinearGrid::uniform(
        [14, 14, 12],
        [-28e-6, -28e-6, -24e-6],
        [28e-6, 28e-6, 24e-6],
    );
    let setup = ImpactSetup {
        particle: sphere(0.5 * dp, h, Symmetry::Full).unwrap(),
        particle_material: library::get("copper").unwrap(),
        velocity: 300.0,
        particle_temperature: 25.0 + ZERO_CELSIUS_K,
        grid,
        substrate_material: library::get("peek").unwrap(),
        substrate_box: Some([[-20e-6, -20e-6, -16e-6], [20e-6, 20e-6, 0.0]]),
        substrate_temperature: 25.0 + ZERO_CELSIUS_K,
        symmetry: Symmetry::Full,
        gap: 0.25 * h,
        cfl: 0.6,
        subcycling,
        lagrange: SolverSettings::default(),
        euler: EulerSettings::default(),
        boundaries: Boundaries::all(Boundary::Outflow),
        coupling: CouplingSettings::default(),
        heat: HeatSettings::adiabatic(),
    };
    let mut m = ImpactModel::new(setup).unwrap();
    let momentum = |m: &mut ImpactModel| {
        let mut p = [0.0; 3];
        for (mi, v) in m.solid.masses().iter().zip(m.solid.velocities()) {
            for d in 0..3 {
                p[d] += mi * v[d];
            }
        }
        let c = m.substrate.conservation();
        let flight = m.momentum_in_flight();
        for d in 0..3 {
            p[d] += c.momentum[d] + c.cutoff_momentum[d] + c.outflow_momentum[d] + flight[d];
        }
        p
    };
    let p0 = momentum(&mut m);
    let (mut contact, mut substeps) = (0, 0);
    while m.time() < 40e-9 {
        let step = m.step().unwrap();
        contact = contact.max(step.coupling.active_points);
        substeps = substeps.max(step.substeps);
    }
    assert!(contact > 0, "the particle reached the block");
    assert_eq!(substeps > 1, subcycling, "{substeps} substeps");
    let p1 = momentum(&mut m);
    let scale = p0[2].abs();
    for d in 0..3 {
        assert!(
            (p1[d] - p0[d]).abs() <= 1e-9 * scale,
            "axis {d}: {} vs {}",
            p1[d],
            p0[d]
        );
    }
}

#[test]
fn the_outcome_criterion_separates_rebound_anchorage_and_too_short_runs() {
    assert_eq!(Outcome::classify(0, 150.0, 400.0), Outcome::Rebounded);
    assert_eq!(Outcome::classify(12, 0.5, 400.0), Outcome::Anchored);
    assert_eq!(Outcome::classify(12, -3.0, 400.0), Outcome::Anchored);
    assert_eq!(Outcome::classify(12, 50.0, 600.0), Outcome::Undecided);
}

/// Regression: a particle touching no material and not moving away (still on its way in,
/// or at rest beside the crater) was classed `anchored`, though nothing held it.
#[test]
fn anchored_means_held_by_material() {
    assert_eq!(Outcome::classify(0, 0.0, 400.0), Outcome::Undecided);
    assert_eq!(Outcome::classify(0, -200.0, 400.0), Outcome::Undecided);
    assert_eq!(Outcome::classify(1, 0.0, 400.0), Outcome::Anchored);
}

/// A quarter model with symmetry planes and a half model with one give the same impact.
#[test]
fn quarter_model_equals_half_model() {
    let quarter = case(6, 400.0, 40.0);
    let mut half = quarter.clone();
    half.set("mesh.symmetry=half").unwrap();
    let (q, h) = (solve(&quarter), solve(&half));
    println!(
        "quarter: penetration {:.4} µm, crater {:.4} µm, vz {:.3} m/s; half: {:.4}, {:.4}, {:.3}",
        q.max_penetration_um,
        q.crater_depth_um,
        q.rebound_velocity_m_s,
        h.max_penetration_um,
        h.crater_depth_um,
        h.rebound_velocity_m_s
    );
    // Measured at 40 ns: penetration 0.05 %, crater 0.3 %, velocity 0.02 % apart (the two
    // sphere meshes and grids are built separately, and sums run in another order).
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * a.abs().max(b.abs());
    assert!(close(q.max_penetration_um, h.max_penetration_um, 0.01));
    assert!(close(q.crater_depth_um, h.crater_depth_um, 0.01));
    assert!(close(q.rebound_velocity_m_s, h.rebound_velocity_m_s, 0.01));
    // The half model holds twice the quarter's energy.
    assert!(close(
        2.0 * q.energies.initial_j,
        h.energies.initial_j,
        1e-6
    ));
}

/// The default case (`coldspray run`: 400 m/s, 10 cells per diameter, 300 ns, the particle
/// subcycled) keeps its answer: results are the same bits on any machine and thread count, so a band of
/// 0.05 µm, about 2–3 % of the change from 10 to 20 cells per diameter, catches any later
/// change (a speed change among them) that moves the crater or the penetration.
#[test]
fn the_default_case_keeps_its_crater_penetration_and_outcome() {
    let s = solve(&Case::default());
    println!("{s:#?}");
    assert_eq!(s.outcome, Outcome::Rebounded);
    assert!(
        (s.crater_depth_um - 9.9066).abs() < 0.05,
        "crater {} µm",
        s.crater_depth_um
    );
    assert!(
        (s.max_penetration_um - 13.7846).abs() < 0.05,
        "max penetration {} µm",
        s.max_penetration_um
    );
    assert!(
        (s.time_of_max_penetration_ns - 71.10).abs() < 1.0,
        "at {} ns",
        s.time_of_max_penetration_ns
    );
    assert!(
        (s.rebound_velocity_m_s - 107.53).abs() < 1.0,
        "rebound {} m/s",
        s.rebound_velocity_m_s
    );
}

/// The particle subcycled inside the substrate's step (5 substeps at the default
/// resolution) gives the impact of one common step: measured at 8 cells per diameter,
/// crater +0.10 %, penetration −0.66 %, rebound +0.12 %; the energy error 0.17 % against
/// 0.37 % (at 10 cells: +0.21 %, −0.48 %, +0.03 %). Without the centring of the impulses
/// and the predicted substrate velocities the rebound moved by 1.0 % and the energy error
/// was 0.50 %.
#[test]
fn the_subcycled_particle_gives_the_impact_of_one_common_step() {
    let auto = case(8, 400.0, 220.0);
    let mut off = auto.clone();
    off.set("solver.subcycling=off").unwrap();
    let (a, o) = (solve(&auto), solve(&off));
    println!(
        "auto: crater {:.4} µm, penetration {:.4} µm, rebound {:.3} m/s, energy {:.2e}, \
         {} steps, {} particle steps; off: {:.4}, {:.4}, {:.3}, {:.2e}, {} steps",
        a.crater_depth_um,
        a.max_penetration_um,
        a.rebound_velocity_m_s,
        a.max_energy_error,
        a.cycles,
        a.particle_cycles,
        o.crater_depth_um,
        o.max_penetration_um,
        o.rebound_velocity_m_s,
        o.max_energy_error,
        o.cycles
    );
    assert_eq!(o.cycles, o.particle_cycles);
    assert!(
        5 * a.cycles < o.cycles,
        "the substrate takes its own, larger step"
    );
    let close = |x: f64, y: f64| (x - y).abs() <= 0.01 * y.abs();
    assert!(close(a.crater_depth_um, o.crater_depth_um));
    assert!(close(a.max_penetration_um, o.max_penetration_um));
    assert!(close(a.rebound_velocity_m_s, o.rebound_velocity_m_s));
    assert_eq!(a.outcome, o.outcome);
    assert!(a.max_energy_error < 0.005, "{}", a.max_energy_error);
}
