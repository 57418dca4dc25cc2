//! Tests of the case: examples, validation, overrides.

use super::*;

#[test]
fn the_taylor_example_parses_to_the_taylor_case() {
    let c = Case::from_ron(example("taylor").unwrap(), "taylor").unwrap();
    assert_eq!(c, Case::taylor());
    c.validate().unwrap();
}

#[test]
fn the_case_round_trips_through_ron() {
    let c = Case::taylor();
    assert_eq!(Case::from_ron(&c.to_ron(), "x").unwrap(), c);
}

#[test]
fn set_reaches_every_required_path() {
    let mut c = Case::taylor();
    for kv in [
        "particle.diameter_um=500",
        "particle.length_um=1500",
        "particle.velocity_m_s=250.5",
        "particle.temperature_c=150",
        "mesh.cells_per_diameter=6",
        "end_time_ns=1000",
        "mesh.symmetry=full",
        "target.gap_um=3",
        "solver.hourglass.form=Stiffness",
        "particle.material=peek",
    ] {
        c.set(kv).unwrap();
    }
    assert_eq!(c.particle.diameter_um, 500.0);
    assert_eq!(c.particle.length_um, Some(1500.0));
    assert_eq!(c.particle.velocity_m_s, 250.5);
    assert_eq!(c.particle.temperature_c, 150.0);
    assert_eq!(c.mesh.cells_per_diameter, 6);
    assert_eq!(c.end_time_ns, 1000.0);
    assert_eq!(c.mesh.symmetry, Symmetry::Full);
    assert_eq!(c.target, Target::RigidWall { gap_um: 3.0 });
    assert_eq!(c.particle.material, "peek");
}

#[test]
fn unknown_keys_and_bad_values_are_clear_errors() {
    let mut c = Case::taylor();
    let e = c.set("particle.velocity=3").unwrap_err().to_string();
    assert!(e.contains("particle.velocity_m_s"), "{e}");
    let e = c.set("particle.velocity_m_s=fast").unwrap_err().to_string();
    assert!(e.contains("fast"), "{e}");
    assert!(c.set("novalue").is_err());
    let e = c
        .set("mesh.cells_per_diameter=2.5")
        .unwrap_err()
        .to_string();
    assert!(e.contains("mesh.cells_per_diameter"), "{e}");
}

#[test]
fn out_of_range_values_name_the_field_and_range() {
    let mut c = Case::taylor();
    c.particle.velocity_m_s = -1.0;
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("particle.velocity_m_s") && e.contains("0 < v ≤ 2000 m/s"),
        "{e}"
    );
    let mut c = Case::taylor();
    c.mesh.cells_per_diameter = 1;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("mesh.cells_per_diameter")
    );
}

#[test]
fn section_times_default_to_none_and_are_checked_against_the_end_time() {
    let c = Case::default();
    assert!(c.output.section_times_ns.is_empty());
    let mut c = Case::default();
    c.set("output.section_times_ns=[0, 50, 300]").unwrap();
    assert_eq!(c.output.section_times_ns, vec![0.0, 50.0, 300.0]);
    c.validate().unwrap();
    assert_eq!(Case::from_ron(&c.to_ron(), "x").unwrap(), c);
    for bad in ["[301]", "[-1]"] {
        let mut c = Case::default();
        c.set(&format!("output.section_times_ns={bad}")).unwrap();
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("output.section_times_ns"), "{e}");
    }
}

#[test]
fn the_substrate_has_its_own_hourglass_and_bulk_viscosity() {
    let c = Case::default();
    // The example's numbers are the substrate's defaults and the solver's.
    assert_eq!(c.substrate, Substrate::default());
    let d = EulerSettings::default();
    assert_eq!(
        c.substrate_settings(),
        EulerSettings {
            cfl: c.solver.cfl,
            ..d
        }
    );
    let mut c = Case::default();
    c.set("substrate.hourglass.coefficient=0.05").unwrap();
    c.set("substrate.bulk_viscosity.quadratic=2").unwrap();
    c.validate().unwrap();
    let e = c.substrate_settings();
    assert_eq!((e.hourglass, e.quadratic_viscosity), (0.05, 2.0));
    assert_eq!(e.linear_viscosity, d.linear_viscosity);
    assert_eq!(c.solver.hourglass, Hourglass::default());
    assert_eq!(c.solver.bulk_viscosity, BulkViscosity::default());
    assert_eq!(Case::from_ron(&c.to_ron(), "x").unwrap(), c);
    // A coefficient left out in a file takes the substrate's default, not the particle's.
    let text = example("baseline").unwrap().replace(
        "bulk_viscosity: (linear: 0.06, quadratic: 1.5)",
        "bulk_viscosity: (linear: 0.1)",
    );
    let c = Case::from_ron(&text, "t.ron").unwrap();
    assert_eq!(c.substrate.bulk_viscosity.linear, 0.1);
    assert_eq!(c.substrate.bulk_viscosity.quadratic, 1.5);
    assert!(Case::from_ron(&text.replace("(linear: 0.1)", "(lin: 0.1)"), "t").is_err());
}

#[test]
fn the_substrate_takes_the_viscous_hourglass_form_only_and_checked_coefficients() {
    let mut c = Case::default();
    c.set("substrate.hourglass.form=Stiffness").unwrap();
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("substrate.hourglass.form = Stiffness") && e.contains("allowed Viscous"),
        "{e}"
    );
    for (kv, field) in [
        (
            "substrate.hourglass.coefficient=0.2",
            "substrate.hourglass.coefficient",
        ),
        (
            "substrate.hourglass.coefficient=-0.01",
            "substrate.hourglass.coefficient",
        ),
        (
            "substrate.bulk_viscosity.linear=2.5",
            "substrate.bulk_viscosity.linear",
        ),
        (
            "substrate.bulk_viscosity.quadratic=-1",
            "substrate.bulk_viscosity.quadratic",
        ),
    ] {
        let mut c = Case::default();
        c.set(kv).unwrap();
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("allowed ["), "{kv}: {e}");
    }
}

#[test]
fn unknown_fields_in_a_file_are_rejected() {
    let text = example("taylor")
        .unwrap()
        .replace("velocity_m_s:", "speed_m_s:");
    let e = Case::from_ron(&text, "t.ron").unwrap_err().to_string();
    assert!(e.contains("speed_m_s"), "{e}");
}

#[test]
fn the_particle_elements_default_to_the_cells_and_are_checked() {
    let mut c = Case::default();
    assert_eq!(c.mesh.particle_elements_per_diameter, None);
    assert_eq!(c.mesh.particle_elements(), c.mesh.cells_per_diameter);
    c.set("mesh.particle_elements_per_diameter=16").unwrap();
    assert_eq!(c.mesh.particle_elements(), 16);
    c.validate().unwrap();
    assert_eq!(Case::from_ron(&c.to_ron(), "x").unwrap(), c);
    c.set("mesh.particle_elements_per_diameter=null").unwrap();
    assert_eq!(c.mesh.particle_elements(), c.mesh.cells_per_diameter);
    for (case, value) in [
        (Case::default(), 1),
        (Case::default(), 401),
        (Case::taylor(), 8),
    ] {
        let mut c = case;
        c.mesh.particle_elements_per_diameter = Some(value);
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("mesh.particle_elements_per_diameter"), "{e}");
    }
}

#[test]
fn the_memory_estimate_splits_into_the_particle_and_the_grid() {
    let c = Case::default();
    let (body, grid) = c.memory_parts().unwrap();
    assert_eq!(c.memory_estimate().unwrap(), body + grid);
    assert!(body > 0.0 && grid > body, "{body} {grid}");
    // A fine particle over the default grid is the larger part, so the memory check names
    // its field.
    let mut fine = c.clone();
    fine.mesh.particle_elements_per_diameter = Some(200);
    let (fine_body, fine_grid) = fine.memory_parts().unwrap();
    assert_eq!(fine_grid, grid);
    assert!(fine_body > 1000.0 * body && fine_body > fine_grid);
    assert!(Case::taylor().memory_parts().unwrap().1 == 0.0);
}
