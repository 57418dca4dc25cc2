//! ParaView frames of the two kinds of body, the same fields whichever run writes them:
//! a Lagrangian solid as `.vtu`, an Eulerian grid as `.vtr`, each frame added to its
//! `.pvd` series (rewritten after every frame, so a run that stops leaves a series that
//! opens).

use std::path::Path;

use coldspray_euler::EulerSolver;
use coldspray_lagrange::Solid;
use coldspray_material::ZERO_CELSIUS_K;
use coldspray_mesh::vtk::{Field, NamedField, PvdEntry, write_pvd, write_vtr, write_vtu};

use crate::error::DriverError;

/// Write frame `series.len()` of a solid as `{stem}_NNNNN.vtu` in `dir` at `time` (s) and
/// add it to `{stem}.pvd`. Nodes: displacement (m), velocity (m/s); elements: equivalent
/// plastic strain, temperature (°C), von Mises stress and pressure (Pa).
pub(crate) fn write_solid_frame(
    dir: &Path,
    stem: &str,
    solid: &Solid,
    time: f64,
    series: &mut Vec<PvdEntry>,
) -> Result<(), DriverError> {
    let file = format!("{stem}_{:05}.vtu", series.len());
    let displacement: Vec<[f64; 3]> = solid
        .positions()
        .iter()
        .zip(solid.reference_positions())
        .map(|(x, x0)| [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]])
        .collect();
    let temperature_c = celsius(solid.element_temperatures());
    write_vtu(
        &dir.join(&file),
        solid.positions(),
        solid.connectivity(),
        &solid_node_fields(&displacement, solid.velocities()),
        &solid_element_fields(
            solid.element_eqps(),
            &temperature_c,
            &solid.von_mises(),
            &solid.pressures(),
        ),
    )?;
    push(dir, stem, time, file, series)
}

/// Write frame `series.len()` of an Eulerian grid as `{stem}_NNNNN.vtr` in `dir` at
/// `time` (s) and add it to `{stem}.pvd`. Nodes: velocity (m/s); cells: material volume
/// fraction `Σ φ_m`, volume-averaged equivalent plastic strain, mass-averaged
/// temperature (°C, NaN in void).
pub(crate) fn write_grid_frame(
    dir: &Path,
    stem: &str,
    euler: &EulerSolver,
    time: f64,
    series: &mut Vec<PvdEntry>,
) -> Result<(), DriverError> {
    let file = format!("{stem}_{:05}.vtr", series.len());
    let n = euler.grid().cell_count();
    let (mut eqps, mut temp) = (vec![0.0; n], vec![0.0; n]);
    euler.plastic_strain_into(&mut eqps)?;
    euler.temperature_into(&mut temp, f64::NAN)?;
    let temperature_c = celsius(&temp);
    write_vtr(
        &dir.join(&file),
        euler.grid(),
        &grid_node_fields(euler.velocities()),
        &grid_cell_fields(euler.material_fraction(), &eqps, &temperature_c),
    )?;
    push(dir, stem, time, file, series)
}

/// The node fields of a solid frame: displacement (m) and velocity (m/s).
pub(crate) fn solid_node_fields<'a>(
    displacement: &'a [[f64; 3]],
    velocity: &'a [[f64; 3]],
) -> [NamedField<'a>; 2] {
    [
        NamedField {
            name: "displacement_m",
            field: Field::Vector(displacement),
        },
        NamedField {
            name: "velocity_m_s",
            field: Field::Vector(velocity),
        },
    ]
}

/// The element fields of a solid frame: equivalent plastic strain, temperature (°C), von
/// Mises stress and pressure (Pa).
pub(crate) fn solid_element_fields<'a>(
    eqps: &'a [f64],
    temperature_c: &'a [f64],
    von_mises: &'a [f64],
    pressure: &'a [f64],
) -> [NamedField<'a>; 4] {
    [
        NamedField {
            name: "equivalent_plastic_strain",
            field: Field::Scalar(eqps),
        },
        NamedField {
            name: "temperature_c",
            field: Field::Scalar(temperature_c),
        },
        NamedField {
            name: "von_mises_pa",
            field: Field::Scalar(von_mises),
        },
        NamedField {
            name: "pressure_pa",
            field: Field::Scalar(pressure),
        },
    ]
}

/// The node field of a grid frame: velocity (m/s).
pub(crate) fn grid_node_fields(velocity: &[[f64; 3]]) -> [NamedField<'_>; 1] {
    [NamedField {
        name: "velocity_m_s",
        field: Field::Vector(velocity),
    }]
}

/// The cell fields of a grid frame: material volume fraction, equivalent plastic strain
/// and temperature (°C, NaN in void).
pub(crate) fn grid_cell_fields<'a>(
    volume_fraction: &'a [f64],
    eqps: &'a [f64],
    temperature_c: &'a [f64],
) -> [NamedField<'a>; 3] {
    [
        NamedField {
            name: "volume_fraction",
            field: Field::Scalar(volume_fraction),
        },
        NamedField {
            name: "equivalent_plastic_strain",
            field: Field::Scalar(eqps),
        },
        NamedField {
            name: "temperature_c",
            field: Field::Scalar(temperature_c),
        },
    ]
}

/// Kelvin to degrees Celsius.
pub(crate) fn celsius(kelvin: &[f64]) -> Vec<f64> {
    kelvin.iter().map(|t| t - ZERO_CELSIUS_K).collect()
}

/// Add frame `file` at `time` (s) to the series and rewrite `{stem}.pvd` in `dir`.
pub(crate) fn push(
    dir: &Path,
    stem: &str,
    time: f64,
    file: String,
    series: &mut Vec<PvdEntry>,
) -> Result<(), DriverError> {
    series.push(PvdEntry {
        time,
        part: 0,
        file,
    });
    write_pvd(&dir.join(format!("{stem}.pvd")), series)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use coldspray_euler::{Boundaries, Boundary, EulerSettings, InitialState, testing};
    use coldspray_lagrange::SolverSettings;
    use coldspray_mesh::{HexMesh, RectilinearGrid};

    use super::*;

    /// The `DataArray` names of a VTK XML file, in order.
    fn array_names(path: &Path) -> Vec<String> {
        let text = std::fs::read_to_string(path).unwrap();
        text.split("<DataArray")
            .skip(1)
            .filter_map(|a| a.split("Name=\"").nth(1))
            .map(|a| a.split('"').next().unwrap().to_string())
            .collect()
    }

    #[test]
    fn frames_carry_every_field_and_extend_their_series() {
        let dir = tempfile::tempdir().unwrap();
        let mesh = HexMesh::block([2, 2, 2], [1e-3; 3]);
        let copper = coldspray_material::library::get("copper").unwrap();
        let solid = Solid::new(&mesh, copper, SolverSettings::default()).unwrap();
        let mut series = Vec::new();
        for time in [0.0, 1e-9] {
            write_solid_frame(dir.path(), "particle", &solid, time, &mut series).unwrap();
        }
        let names = array_names(&dir.path().join("particle_00001.vtu"));
        for field in [
            "displacement_m",
            "velocity_m_s",
            "equivalent_plastic_strain",
            "temperature_c",
            "von_mises_pa",
            "pressure_pa",
        ] {
            assert!(names.iter().any(|n| n == field), "{field} in {names:?}");
        }
        let pvd = std::fs::read_to_string(dir.path().join("particle.pvd")).unwrap();
        assert!(pvd.contains("particle_00000.vtu") && pvd.contains("particle_00001.vtu"));

        let grid = RectilinearGrid::uniform([4; 3], [0.0; 3], [4e-6; 3]);
        let bc = Boundaries::all(Boundary::Symmetry);
        let mut euler =
            EulerSolver::new(grid, vec![testing::peek()], bc, EulerSettings::default()).unwrap();
        let rest = InitialState {
            velocity: [0.0; 3],
            temperature: 296.15,
        };
        euler.fill(0, |x| x[2] < 2e-6, 2, rest).unwrap();
        let mut series = Vec::new();
        write_grid_frame(dir.path(), "substrate", &euler, 0.0, &mut series).unwrap();
        let names = array_names(&dir.path().join("substrate_00000.vtr"));
        for field in [
            "velocity_m_s",
            "volume_fraction",
            "equivalent_plastic_strain",
            "temperature_c",
        ] {
            assert!(names.iter().any(|n| n == field), "{field} in {names:?}");
        }
        let pvd = std::fs::read_to_string(dir.path().join("substrate.pvd")).unwrap();
        assert!(pvd.contains("substrate_00000.vtr"));
    }
}
