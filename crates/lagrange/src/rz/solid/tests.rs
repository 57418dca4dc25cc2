use super::*;
use crate::settings::StressRate;
use coldspray_mesh::{half_disk, rod_section};

fn copper() -> Material {
    coldspray_material::library::get("copper").unwrap()
}

#[test]
fn a_restored_body_steps_on_exactly_as_the_original() {
    let mesh = rod_section(1e-3, 3e-3, 0.4e-3).unwrap();
    let build = || {
        let mut s = RzSolid::new(&mesh, copper(), SolverSettings::default()).unwrap();
        s.set_velocity([0.0, -200.0]);
        s.set_rigid_wall(Some(RigidWall::new([0.0; 3], [0.0, 0.0, 1.0]).unwrap()))
            .unwrap();
        s
    };
    let mut a = build();
    for _ in 0..20 {
        let e = a.compute_forces().unwrap();
        a.advance(0.5 * e.dt).unwrap();
    }
    let mut b = build();
    b.restore(a.state()).unwrap();
    for _ in 0..20 {
        let (ea, eb) = (a.compute_forces().unwrap(), b.compute_forces().unwrap());
        assert_eq!(ea, eb);
        a.advance(0.5 * ea.dt).unwrap();
        b.advance(0.5 * eb.dt).unwrap();
    }
    assert_eq!(a.state(), b.state());
    let mut other = RzSolid::new(
        &rod_section(1e-3, 1e-3, 1e-3).unwrap(),
        copper(),
        SolverSettings::default(),
    )
    .unwrap();
    assert!(matches!(
        other.restore(a.state()),
        Err(LagrangeError::SnapshotSize {
            what: "positions",
            ..
        })
    ));
}

#[test]
fn green_naghdi_and_jaumann_agree_on_a_short_impact() {
    // Small rotations: the two objective rates give nearly the same plastic work.
    let mesh = half_disk(1e-3, 0.2e-3).unwrap();
    let run = |rate| {
        let settings = SolverSettings {
            stress_rate: rate,
            ..SolverSettings::default()
        };
        let mut s = RzSolid::new(&mesh, copper(), settings).unwrap();
        s.set_velocity([0.0, -100.0]);
        s.set_rigid_wall(Some(
            RigidWall::new([0.0, 0.0, -1e-3], [0.0, 0.0, 1.0]).unwrap(),
        ))
        .unwrap();
        for _ in 0..150 {
            let dt = 0.8 * s.compute_forces().unwrap().dt;
            s.advance(dt).unwrap();
        }
        s.energies().plastic_work
    };
    let (j, g) = (run(StressRate::Jaumann), run(StressRate::GreenNaghdi));
    assert!(j > 0.0 && (j - g).abs() < 0.02 * j, "{j} {g}");
}
