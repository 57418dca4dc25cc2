//! The axisymmetric (r–z) impact (`mesh.symmetry: axisymmetric`) end to end: the default
//! case in r–z against the 3D quarter model at the same resolution, its conservation, its
//! outputs and the cases it refuses.

use coldspray::case::{CaseError, Target};
use coldspray::mesh::MeshError;
use coldspray::rz_impact_run::{RzImpactRun, run_rz_impact};
use coldspray::{Case, DriverError, ImpactRun, Model, Outcome, Silent, run_impact};

/// The default case with `mesh.symmetry = axisymmetric` and the overrides `kv`.
fn rz_case(kv: &[&str]) -> Case {
    let mut c = Case::default();
    c.set("mesh.symmetry=axisymmetric").unwrap();
    for s in kv {
        c.set(s).unwrap();
    }
    c
}

/// The 3D quarter model's default case (10 cells per diameter, 300 ns), from
/// `tests/impact.rs` (`the_default_case_keeps_its_crater_penetration_and_outcome`):
/// crater, deepest penetration (µm), its time (ns), rebound (m/s).
const QUARTER: [f64; 4] = [9.9066, 13.7846, 71.10, 107.53];

/// The default case in r–z (10 cells per diameter, 300 ns, the particle subcycled) against
/// the 3D quarter model: the same outcome, and crater, penetration, its time and rebound
/// within bands of about twice the measured differences (crater −6.4 %, max penetration
/// −3.6 %, its time −3.0 %, rebound +4.5 %; at 20 cells −1.5 %, −1.0 %, +0.4 %, +2.4 % and
/// at 50 cells +0.6 %, +0.4 %, +0.5 %, −6.9 % against the README's 3D series); the axial
/// momentum to round-off (measured 2e-14 of the particle's); the energy within the 3D
/// model's band (measured 9e-4 at most). About 3 s in debug.
#[test]
fn the_default_case_in_rz_matches_the_quarter_model() {
    let run = RzImpactRun::build(&rz_case(&[])).unwrap();
    let p0 = run.model.axial_momentum().0;
    let (result, run) = run_rz_impact(run, None, &mut Silent).unwrap();
    let s = &result.summary.impact;
    let rz = [
        s.crater_depth_um,
        s.max_penetration_um,
        s.time_of_max_penetration_ns,
        s.rebound_velocity_m_s,
    ];
    println!("                 crater µm  max pen µm  at ns   rebound m/s  outcome");
    println!(
        "quarter (3D)     {:9.4}  {:10.4}  {:6.2}  {:11.2}  rebounded",
        QUARTER[0], QUARTER[1], QUARTER[2], QUARTER[3]
    );
    println!(
        "axisymmetric     {:9.4}  {:10.4}  {:6.2}  {:11.2}  {:?}",
        rz[0], rz[1], rz[2], rz[3], s.outcome
    );
    let rel: Vec<f64> = rz.iter().zip(QUARTER).map(|(a, b)| a / b - 1.0).collect();
    println!(
        "difference       {:+8.2} %  {:+9.2} %  {:+5.2} %  {:+10.2} %",
        100.0 * rel[0],
        100.0 * rel[1],
        100.0 * rel[2],
        100.0 * rel[3]
    );
    println!(
        "energy error {:.3e} (max {:.3e}), {} cells, {} elements, {} steps",
        s.energy_error, s.max_energy_error, s.cells, s.elements, s.cycles
    );
    assert_eq!(result.summary.model, "axisymmetric");
    assert_eq!(s.outcome, Outcome::Rebounded);
    for (what, r, band) in [
        ("crater", rel[0], 0.13),
        ("max penetration", rel[1], 0.07),
        ("its time", rel[2], 0.05),
        ("rebound", rel[3], 0.08),
    ] {
        assert!(r.abs() < band, "{what}: {:+.2} %", 100.0 * r);
    }
    assert!(s.energy_error < 0.02, "energy error {}", s.energy_error);
    assert!(s.max_energy_error < 0.005, "{}", s.max_energy_error);
    let (now, expected) = run.model.axial_momentum();
    println!("axial momentum: initial {p0:e}, now {now:e}, expected {expected:e}");
    assert!(
        (now - expected).abs() < 1e-12 * p0.abs(),
        "axial momentum {now:e} against {expected:e} (initial {p0:e})"
    );
    assert!(s.embedded_fraction >= 0.0 && s.embedded_fraction < 0.5);
    assert!(s.max_leakage_fraction < 0.1, "{}", s.max_leakage_fraction);
    assert!(result.history.len() > 10);
}

/// The particle subcycled inside the substrate's step (5 substeps) gives the impact of one
/// common step: measured at 10 cells per diameter crater +0.9 %, max penetration −0.2 %,
/// rebound +0.1 %, the energy error 9.1e-4 against 3.5e-3 (as the 3D model's multi-rate
/// step). About 7 s in debug.
#[test]
fn the_subcycled_particle_gives_the_rz_impact_of_one_common_step() {
    let solve = |subcycling: &str| {
        let c = rz_case(&[&format!("solver.subcycling={subcycling}")]);
        let run = RzImpactRun::build(&c).unwrap();
        let p0 = run.model.axial_momentum().0;
        let (result, run) = run_rz_impact(run, None, &mut Silent).unwrap();
        let (now, expected) = run.model.axial_momentum();
        assert!(
            (now - expected).abs() < 1e-12 * p0.abs(),
            "{now:e} {expected:e}"
        );
        result.summary.impact
    };
    let (a, o) = (solve("auto"), solve("off"));
    println!(
        "auto: crater {} pen {} rebound {} error {} steps {} / {}",
        a.crater_depth_um,
        a.max_penetration_um,
        a.rebound_velocity_m_s,
        a.max_energy_error,
        a.cycles,
        a.particle_cycles
    );
    println!(
        "off:  crater {} pen {} rebound {} error {} steps {} / {}",
        o.crater_depth_um,
        o.max_penetration_um,
        o.rebound_velocity_m_s,
        o.max_energy_error,
        o.cycles,
        o.particle_cycles
    );
    assert_eq!(o.cycles, o.particle_cycles);
    assert!(
        a.particle_cycles > 3 * a.cycles,
        "{} {}",
        a.particle_cycles,
        a.cycles
    );
    let close = |x: f64, y: f64, band: f64| ((x - y) / y).abs() < band;
    assert!(close(a.crater_depth_um, o.crater_depth_um, 0.03));
    assert!(close(a.max_penetration_um, o.max_penetration_um, 0.01));
    assert!(close(a.rebound_velocity_m_s, o.rebound_velocity_m_s, 0.01));
    assert_eq!(a.outcome, o.outcome);
    assert!(a.max_energy_error < 0.003, "{}", a.max_energy_error);
}

/// The r–z run writes the 3D impact's outputs: `summary.json` with the same keys plus
/// `model`, `history.csv` with the same columns, and the ParaView series.
#[test]
fn the_rz_run_writes_the_outputs_of_the_3d_impact() {
    let dir = tempfile::tempdir().unwrap();
    let rz_dir = dir.path().join("rz");
    let quarter_dir = dir.path().join("quarter");
    let short = [
        "mesh.cells_per_diameter=4",
        "end_time_ns=4",
        "output.interval_ns=2",
    ];
    let run = RzImpactRun::build(&rz_case(&short)).unwrap();
    run_rz_impact(run, Some(&rz_dir), &mut Silent).unwrap();
    let mut c = Case::default();
    for s in short {
        c.set(s).unwrap();
    }
    run_impact(
        ImpactRun::build(&c).unwrap(),
        Some(&quarter_dir),
        &mut Silent,
    )
    .unwrap();
    let keys = |d: &std::path::Path| {
        let text = std::fs::read_to_string(d.join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        (k, v)
    };
    let (mut rz_keys, v) = keys(&rz_dir);
    let (quarter_keys, _) = keys(&quarter_dir);
    assert_eq!(v["model"], "axisymmetric");
    assert_eq!(v["status"], "completed");
    rz_keys.retain(|k| k != "model");
    assert_eq!(rz_keys, quarter_keys);
    let header = |d: &std::path::Path| {
        std::fs::read_to_string(d.join("history.csv"))
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    assert_eq!(header(&rz_dir), header(&quarter_dir));
    for f in [
        "particle.pvd",
        "substrate.pvd",
        "particle_00002.vtu",
        "substrate_00002.vtu",
    ] {
        assert!(rz_dir.join(f).exists(), "{f}");
    }
}

/// Every 3D path refuses the axisymmetric symmetry with an error naming it, and the r–z
/// model refuses what it does not model (a rigid wall, a 3D symmetry).
#[test]
fn the_3d_models_refuse_the_axisymmetric_case_and_it_refuses_theirs() {
    let c = rz_case(&["mesh.cells_per_diameter=4"]);
    match ImpactRun::build(&c) {
        Err(DriverError::Mesh(MeshError::Axisymmetric { .. })) => {}
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("the 3D impact accepted the axisymmetric case"),
    }
    let mut wall = rz_case(&[]);
    wall.target = Target::RigidWall { gap_um: 1.0 };
    match wall.validate() {
        Err(CaseError::OutOfRange { field, .. }) => assert_eq!(field, "mesh.symmetry"),
        other => panic!("{other:?}"),
    }
    assert!(Model::build(&wall).is_err());
    let quarter = Case::default();
    assert!(RzImpactRun::build(&quarter).is_err());
    // The memory estimate of the r–z case is that of its r–z grid: far below the 3D one's.
    let rz = rz_case(&[]).memory_estimate().unwrap();
    let q = quarter.memory_estimate().unwrap();
    assert!(rz > 0.0 && rz < 0.1 * q, "{rz} against {q}");
}

/// `mesh.particle_elements_per_diameter` meshes the half-disk apart from the grid: the same
/// cells, about 2² times the ring elements at twice the elements per diameter.
#[test]
fn the_half_disk_is_meshed_apart_from_the_cells_when_asked() {
    let mut coarse = RzImpactRun::build(&rz_case(&[])).unwrap();
    let mut fine =
        RzImpactRun::build(&rz_case(&["mesh.particle_elements_per_diameter=20"])).unwrap();
    let (c, f) = (coarse.info().unwrap(), fine.info().unwrap());
    assert_eq!(c.cells, f.cells);
    let ratio = f.elements as f64 / c.elements as f64;
    assert!((3.0..5.0).contains(&ratio), "{ratio}");
}
