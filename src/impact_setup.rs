//! The paper's impact built from a case: the particle, the Eulerian substrate and their
//! coupling ([`ImpactRun`]), what `check` reports of it, and what the time loop reads of
//! it at an output time (the history row, the frames, the checkpoint).

use std::path::Path;

use coldspray_euler::{Boundaries, Boundary};
use coldspray_material::{Material, ZERO_CELSIUS_K};
use coldspray_mesh::sphere;
use coldspray_mesh::vtk::PvdEntry;
use coldspray_thermal::GapConductance;
use serde::Serialize;

use crate::case::{Case, SubstrateBoundary, Target, ThermalMode};
use crate::error::DriverError;
use crate::frames::{write_grid_frame, write_solid_frame};
use crate::heat::{HOT_CELL_FRACTION, HeatSettings};
use crate::impact::{ImpactModel, ImpactSetup, ModelEnergies};
use crate::materials::load_material_for;
use crate::output::ImpactRow;
use crate::run_state::{Checkpoint, LoopState, RunState};

/// What `check` reports about an impact model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImpactInfo {
    /// Substrate grid cells `[nx, ny, nz]`.
    pub grid: [usize; 3],
    /// Substrate cells.
    pub cells: usize,
    /// Particle elements.
    pub elements: usize,
    /// Particle nodes.
    pub nodes: usize,
    /// Coupling points.
    pub coupling_points: usize,
    /// Refined cell size (µm).
    pub cell_size_um: f64,
    /// First time step of the coupled model, the substrate's (ns).
    pub time_step_ns: f64,
    /// First step of the particle (ns): its substep when subcycling.
    pub particle_step_ns: f64,
    /// Particle substeps in the first step (1 without subcycling).
    pub substeps: u64,
    /// Steps to the end time at that step (–).
    pub estimated_steps: u64,
    /// Approximate memory of the solvers (MB).
    pub memory_mb: f64,
}

/// A case with a substrate target, built into the coupled model.
pub struct ImpactRun {
    /// The case.
    pub case: Case,
    /// The coupled model.
    pub model: ImpactModel,
    /// Particle material.
    pub particle_material: Material,
    /// Substrate material.
    pub substrate_material: Material,
    /// Refined cell size (m).
    pub cell_size: f64,
}

impl ImpactRun {
    /// Validate the case and build the particle, the substrate and their coupling.
    pub fn build(case: &Case) -> Result<ImpactRun, DriverError> {
        case.validate()?;
        let (particle_material, substrate_material) = impact_materials(case)?;
        let p = &case.particle;
        let s = &case.substrate;
        let dp = p.diameter_um * 1e-6;
        let rp = 0.5 * dp;
        let n = case.mesh.cells_per_diameter as f64;
        let h = dp / n;
        let symmetry = case.mesh.symmetry;
        let particle = sphere(rp, dp / case.mesh.particle_elements() as f64, symmetry)?;
        let grid = case.grid_spec().build()?;
        let outer = outer_boundary(case);
        // Bottom and sides as asked, the top lets material and void out, symmetry planes
        // at x = 0 and y = 0 where the model is cut.
        let mut boundaries = Boundaries::all(outer).with(2, 1, Boundary::Outflow);
        if symmetry.has_x0() {
            boundaries = boundaries.with(0, 0, Boundary::Symmetry);
        }
        if symmetry.has_y0() {
            boundaries = boundaries.with(1, 0, Boundary::Symmetry);
        }
        let euler = case.substrate_settings();
        let setup = ImpactSetup {
            particle,
            particle_material: particle_material.clone(),
            velocity: p.velocity_m_s,
            particle_temperature: p.temperature_c + ZERO_CELSIUS_K,
            grid,
            substrate_material: substrate_material.clone(),
            substrate_box: None,
            substrate_temperature: s.temperature_c + ZERO_CELSIUS_K,
            symmetry,
            gap: 0.25 * h,
            cfl: case.solver.cfl,
            subcycling: case.solver.subcycling == crate::case::Subcycling::Auto,
            lagrange: case.solver.lagrange(),
            euler,
            boundaries,
            coupling: case.contact.settings(),
            heat: heat_settings(case),
        };
        let mut model = ImpactModel::new(setup).map_err(DriverError::ImpactSetup)?;
        first_step_fits(&mut model, case)?;
        Ok(ImpactRun {
            case: case.clone(),
            model,
            particle_material,
            substrate_material,
            cell_size: h,
        })
    }

    /// Size, first step and memory of the model.
    pub fn info(&mut self) -> Result<ImpactInfo, DriverError> {
        let m = &mut self.model;
        let plan = m.planned_steps().map_err(DriverError::ImpactSetup)?;
        let dt = plan.substrate_dt;
        let grid = m.substrate.grid().cells();
        let cells = m.substrate.grid().cell_count();
        // About 60 doubles per cell and 40 per node of the substrate's state and scratch.
        let substrate_bytes = (cells * 60 + m.substrate.grid().node_count() * 40) * 8;
        Ok(ImpactInfo {
            grid,
            cells,
            elements: m.solid.element_count(),
            nodes: m.solid.node_count(),
            coupling_points: m.coupling().point_count(),
            cell_size_um: self.cell_size * 1e6,
            time_step_ns: dt * 1e9,
            particle_step_ns: plan.particle_dt * 1e9,
            substeps: plan.substeps,
            estimated_steps: (self.case.end_time_ns * 1e-9 / dt).ceil() as u64,
            memory_mb: (m.solid.memory_bytes() + substrate_bytes) as f64 / 1e6,
        })
    }

    pub(crate) fn max_substrate_temperature(&self) -> f64 {
        let cells = self.model.substrate.cells();
        let phi = self.model.substrate.material_fraction();
        let mut tmax = f64::NEG_INFINITY;
        for (c, &f) in phi.iter().enumerate() {
            if f >= HOT_CELL_FRACTION {
                let (mut a, mut b) = (0.0, 0.0);
                for fm in &cells.materials {
                    let m = fm.density[c] * fm.volume_fraction[c];
                    a += m * fm.temperature[c];
                    b += m;
                }
                if b > 0.0 {
                    tmax = tmax.max(a / b);
                }
            }
        }
        tmax
    }

    pub(crate) fn row(
        &mut self,
        energies: &ModelEnergies,
        dt: f64,
        tmax_sub: f64,
        leakage: f64,
    ) -> ImpactRow {
        let m = &self.model;
        let c = m.last_coupling();
        ImpactRow {
            time_ns: m.time() * 1e9,
            cycle: m.cycle(),
            dt_ns: dt * 1e9,
            crater_depth_um: m.crater_depth() * 1e6,
            penetration_um: m.particle_penetration() * 1e6,
            particle_velocity_z_m_s: m.particle_velocity()[2],
            contact_points: c.active_points,
            normal_force_n: c.normal_force,
            leakage_fraction: leakage,
            max_substrate_temperature_c: tmax_sub - ZERO_CELSIUS_K,
            melted_volume_um3: m.heat.melted_volume_now(&m.substrate) * self.volume_scale(),
            particle_kinetic_j: energies.particle_kinetic_j,
            particle_internal_j: energies.particle_internal_j,
            substrate_kinetic_j: energies.substrate_kinetic_j,
            substrate_internal_j: energies.substrate_internal_j,
            contact_j: energies.contact_j,
            boundary_work_j: energies.boundary_work_j,
            particle_plastic_j: energies.particle_plastic_j,
            particle_hourglass_j: energies.particle_hourglass_j,
            particle_bulk_viscosity_j: energies.particle_bulk_viscosity_j,
            substrate_plastic_j: energies.substrate_plastic_j,
            substrate_hourglass_j: energies.substrate_hourglass_j,
            substrate_remap_loss_j: energies.substrate_remap_loss_j,
            outflow_j: energies.outflow_j,
            friction_j: energies.friction_j,
            heat_j: energies.heat_j,
            initial_j: energies.initial_j,
            energy_error: energies.error,
        }
    }

    /// Factor from the modelled part's volumes to the whole impact's, in µm³.
    pub(crate) fn volume_scale(&self) -> f64 {
        1e18 / self.case.mesh.symmetry.fraction()
    }

    pub(crate) fn write_frame(
        &self,
        dir: &Path,
        time: f64,
        pvd_particle: &mut Vec<PvdEntry>,
        pvd_substrate: &mut Vec<PvdEntry>,
    ) -> Result<(), DriverError> {
        write_solid_frame(dir, "particle", &self.model.solid, time, pvd_particle)?;
        write_grid_frame(dir, "substrate", &self.model.substrate, time, pvd_substrate)
    }
}

impl ImpactRun {
    /// The bytes of a checkpoint of the run with loop state `st`.
    pub fn checkpoint_bytes(
        &self,
        st: &LoopState,
        checkpoint_every: Option<f64>,
    ) -> Result<Vec<u8>, DriverError> {
        let model = self.model.state().map_err(DriverError::ImpactSetup)?;
        let (cycle, time) = (model.cycle, model.time);
        Checkpoint {
            case_ron: self.case.to_ron(),
            state: RunState::Impact {
                model: Box::new(model),
                loop_state: st.clone(),
            },
            checkpoint_every,
        }
        .encode(cycle, time)
    }
}

/// The end time must allow at least one step: checked on the built model, whose first
/// stable step is known exactly.
fn first_step_fits(model: &mut ImpactModel, case: &Case) -> Result<(), DriverError> {
    let dt = model
        .planned_steps()
        .map_err(DriverError::ImpactSetup)?
        .substrate_dt;
    end_time_fits(case, dt)
}

/// The end time holds at least the model's first time step `dt` (s), or the error naming
/// `end_time_ns`.
pub(crate) fn end_time_fits(case: &Case, dt: f64) -> Result<(), DriverError> {
    if case.end_time_ns * 1e-9 < dt {
        return Err(crate::case::CaseError::OutOfRange {
            field: "end_time_ns".into(),
            value: case.end_time_ns.to_string(),
            allowed: format!("at least one time step of this model, {:.4} ns", dt * 1e9),
        }
        .into());
    }
    Ok(())
}

/// The particle's and the substrate's materials of an impact case (a substrate target),
/// each loaded and checked to start below its melting point.
pub(crate) fn impact_materials(case: &Case) -> Result<(Material, Material), DriverError> {
    if case.target != Target::Substrate {
        return Err(DriverError::TargetKind {
            expected: "Substrate",
        });
    }
    let p = &case.particle;
    let s = &case.substrate;
    let particle_material = load_material_for("particle.material", &p.material)?;
    let substrate_material = load_material_for("substrate.material", &s.material)?;
    for (field, t, m) in [
        (
            "particle.temperature_c",
            p.temperature_c,
            &particle_material,
        ),
        (
            "substrate.temperature_c",
            s.temperature_c,
            &substrate_material,
        ),
    ] {
        let tm = m.melting_temperature() - ZERO_CELSIUS_K;
        if t >= tm {
            return Err(crate::case::CaseError::OutOfRange {
                field: field.into(),
                value: t.to_string(),
                allowed: format!("below the melting point of {}, {tm} °C", m.name),
            }
            .into());
        }
    }
    Ok((particle_material, substrate_material))
}

/// The substrate's outer faces: as `substrate.boundary` asks, fixed in coupled mode, as the
/// paper (non-reflecting faces would let heat and material leave unaccounted).
pub(crate) fn outer_boundary(case: &Case) -> Boundary {
    match (case.thermal.mode, case.substrate.boundary) {
        (ThermalMode::Coupled, _) | (_, SubstrateBoundary::Fixed) => Boundary::Fixed,
        (_, SubstrateBoundary::NonReflecting) => Boundary::NonReflecting,
    }
}

/// The heat paths of `case`: in coupled mode (with `thermal.conduction`) conduction,
/// friction heat and the gap conductance, the outer faces at the substrate's temperature.
pub(crate) fn heat_settings(case: &Case) -> HeatSettings {
    let on = case.thermal.mode == ThermalMode::Coupled && case.thermal.conduction;
    let symmetry = case.mesh.symmetry;
    HeatSettings {
        conduction: on,
        friction_heating: on,
        gap: GapConductance {
            conductance: case.thermal.gap_conductance_w_m2k,
            ..GapConductance::default()
        },
        friction_to_particle: case.thermal.friction_heat_to_particle,
        outer_temperature: case.substrate.temperature_c + ZERO_CELSIUS_K,
        symmetry_x0: symmetry.has_x0(),
        symmetry_y0: symmetry.has_y0(),
    }
}
