//! Heat in the axisymmetric (r–z) impact: the coupled temperature–displacement mode (friction
//! heat, gap conductance, conduction in both bodies) and the cooling after the impact, on
//! coarse meshes, against the adiabatic r–z model, the heat account and the 3D quarter
//! model. The r–z kernels' analytic checks (cylindrical conduction, second order; enthalpy
//! conservation; implicit against explicit) are unit tests of `crates/thermal`.

use coldspray::case::ThermalMode;
use coldspray::material::ZERO_CELSIUS_K;
use coldspray::{Case, ImpactRun, ImpactSummary, RzImpactRun, Silent, run_impact, run_rz_impact};

/// The default case with the overrides `kv`.
fn case(kv: &[&str]) -> Case {
    let mut c = Case::default();
    c.set("output.interval_ns=10").unwrap();
    c.set("output.paraview=false").unwrap();
    for s in kv {
        c.set(s).unwrap();
    }
    c
}

/// The r–z summary of the default case with the overrides `kv`.
fn rz(kv: &[&str]) -> ImpactSummary {
    let mut c = case(kv);
    c.set("mesh.symmetry=axisymmetric").unwrap();
    let run = RzImpactRun::build(&c).unwrap();
    run_rz_impact(run, None, &mut Silent)
        .unwrap()
        .0
        .summary
        .impact
}

/// With conduction (and so friction heating) off, the coupled r–z model is the adiabatic
/// one with fixed outer faces, to the bit; with it on, heat crosses the gap and the
/// particle's hottest element changes.
#[test]
fn coupled_rz_without_conduction_is_the_adiabatic_rz_model() {
    let base = [
        "mesh.cells_per_diameter=6",
        "end_time_ns=60",
        "substrate.boundary=fixed",
    ];
    let ah = rz(&base);
    let mut off = base.to_vec();
    off.extend(["thermal.mode=coupled", "thermal.conduction=false"]);
    let ctd_off = rz(&off);
    assert_eq!(ctd_off.thermal_mode, ThermalMode::Coupled);
    for (name, a, b) in [
        ("crater", ah.crater_depth_um, ctd_off.crater_depth_um),
        (
            "penetration",
            ah.max_penetration_um,
            ctd_off.max_penetration_um,
        ),
        (
            "velocity",
            ah.rebound_velocity_m_s,
            ctd_off.rebound_velocity_m_s,
        ),
        (
            "substrate temperature",
            ah.max_substrate_temperature_c,
            ctd_off.max_substrate_temperature_c,
        ),
        (
            "particle temperature",
            ah.max_particle_temperature_c,
            ctd_off.max_particle_temperature_c,
        ),
        ("energy", ah.energies.initial_j, ctd_off.energies.initial_j),
    ] {
        assert_eq!(a.to_bits(), b.to_bits(), "{name}: {a} vs {b}");
    }
    assert_eq!(ctd_off.heat.gap_to_particle_j, 0.0);
    let mut on = base.to_vec();
    on.push("thermal.mode=coupled");
    let ctd = rz(&on);
    assert!(ctd.heat.gap_to_particle_j != 0.0);
    assert!(
        (ctd.max_particle_temperature_c - ah.max_particle_temperature_c).abs() > 0.1,
        "conduction changes the particle's hottest element: {} vs {}",
        ctd.max_particle_temperature_c,
        ah.max_particle_temperature_c
    );
}

/// A substrate preheated to 11 K below PEEK's melting point: with plain Coulomb friction the
/// friction heat takes the contact past Tm and melts a volume; with the friction traction
/// limited to the PEEK's shear flow stress (the default) it stops at Tm. Either way every
/// joule the coupling dissipates in friction is deposited, shared between the bodies, to
/// round-off (measured 1e-15 of it).
#[test]
fn rz_friction_heat_is_all_deposited_and_passes_tm_only_without_the_shear_limit() {
    let base = [
        "mesh.cells_per_diameter=6",
        "substrate.temperature_c=330",
        "end_time_ns=100",
        "thermal.mode=coupled",
    ];
    let mut coulomb = base.to_vec();
    coulomb.push("contact.shear_limit_factor=0");
    let free = rz(&coulomb);
    let limited = rz(&base);
    let tm = free.substrate_melting_temperature_c;
    for (s, name) in [(&free, "Coulomb"), (&limited, "shear-limited")] {
        let h = &s.heat;
        // The heat of points in empty cells is part of the particle's.
        let deposited = h.friction_to_particle_j + h.friction_to_substrate_j;
        let dissipated = s.energies.friction_j;
        println!(
            "{name}: friction {dissipated:e} J, deposited {deposited:e} J, hottest {:.2} °C, melted {:.3} µm³",
            s.max_substrate_temperature_c, s.melted_volume_um3
        );
        assert!(h.friction_to_substrate_j > 0.0 && h.friction_to_particle_j > 0.0);
        assert!(
            (deposited - dissipated).abs() <= 1e-12 * dissipated,
            "{name}: {deposited} J deposited of {dissipated} J"
        );
    }
    assert!(
        free.max_substrate_temperature_c > tm,
        "{} <= Tm",
        free.max_substrate_temperature_c
    );
    assert!(free.melted_volume_um3 > 0.0 && free.time_above_tm_ns > 0.0);
    assert!(
        limited.max_substrate_temperature_c <= tm,
        "{} > Tm",
        limited.max_substrate_temperature_c
    );
    assert_eq!(limited.melted_volume_um3, 0.0);
}

/// Cooling after the r–z impact: the hot spots relax, nothing new is created, the impact
/// itself is the same run, and the time above the glass transition grows with the cooling
/// (the particle at 150 °C keeps the crater floor above PEEK's Tg of 145 °C).
#[test]
fn rz_cooling_relaxes_the_hot_spots_and_extends_the_time_above_tg() {
    let base = [
        "mesh.cells_per_diameter=6",
        "particle.velocity_m_s=550",
        "end_time_ns=80",
        "thermal.mode=coupled",
    ];
    let hot = rz(&base);
    let mut cooled = base.to_vec();
    cooled.push("thermal.cooling_time_us=2");
    let cold = rz(&cooled);
    let report = cold.cooling.expect("a cooling phase ran");
    println!("{report:#?}");
    assert!(report.steps >= 10);
    assert!((report.duration_s - 2e-6).abs() < 1e-15);
    let final_c = report.final_max_temperature_k - ZERO_CELSIUS_K;
    let hottest = hot
        .max_substrate_temperature_c
        .max(hot.max_particle_temperature_c);
    assert!(final_c < hottest, "{final_c} >= {hottest}");
    assert!(final_c > cold.substrate_temperature_c);
    assert_eq!(
        hot.crater_depth_um.to_bits(),
        cold.crater_depth_um.to_bits()
    );
    let (tg_hot, tg_cold) = (
        hot.time_above_tg_ns.unwrap(),
        cold.time_above_tg_ns.unwrap(),
    );
    assert!(tg_cold > tg_hot + 100.0, "{tg_hot} -> {tg_cold}");
    // Heat flows from the hotter particle into the substrate across the last contact.
    assert!(
        report.gap_to_particle_j < 0.0,
        "{}",
        report.gap_to_particle_j
    );
}

/// The coupled impact in r–z against the 3D quarter model at 6 cells per diameter (80 ns):
/// the temperature rise of the hottest PEEK, the heat across the gap (the quarter's times
/// four) and the crater within bands of about 1.5 times the measured differences (rise
/// −12 %, gap heat +12 %, crater −8 %; at 10 cells and 300 ns −6 %, +23 %, −10 %). The
/// friction heat differs more at this resolution (−33 %, −18 % at 10 cells): the faceted
/// 3D sphere slides with more friction than the r–z outline (docs/validation.md).
#[test]
fn coupled_rz_follows_the_coupled_quarter_model() {
    let kv = [
        "mesh.cells_per_diameter=6",
        "end_time_ns=80",
        "thermal.mode=coupled",
    ];
    let r = rz(&kv);
    let run = ImpactRun::build(&case(&kv)).unwrap();
    let q = run_impact(run, None, &mut Silent).unwrap().0.summary;
    let t0 = q.substrate_temperature_c;
    let rise = |s: &ImpactSummary| s.max_substrate_temperature_c - t0;
    let rel = |a: f64, b: f64| a / b - 1.0;
    let d_rise = rel(rise(&r), rise(&q));
    let d_gap = rel(r.heat.gap_to_particle_j, 4.0 * q.heat.gap_to_particle_j);
    let d_crater = rel(r.crater_depth_um, q.crater_depth_um);
    println!("rise {d_rise:+.3}, gap {d_gap:+.3}, crater {d_crater:+.3}");
    assert!(d_rise.abs() < 0.18, "{d_rise}");
    assert!(d_gap.abs() < 0.18, "{d_gap}");
    assert!(d_crater.abs() < 0.12, "{d_crater}");
}
