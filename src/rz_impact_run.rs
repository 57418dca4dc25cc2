//! The run of an axisymmetric impact (`mesh.symmetry: axisymmetric`): the r–z model of
//! [`crate::rz_impact`] built from the case, what `check` reports of it, and its
//! [`Simulation`] for the time loop, which writes the 3D impact's `history.csv`,
//! `summary.json` (the same keys, plus `model: "axisymmetric"`) and ParaView frames.

use std::path::Path;

use coldspray_euler::Boundary;
use coldspray_euler::rz::RzBoundaries;
use coldspray_material::{Material, ZERO_CELSIUS_K};
use coldspray_mesh::vtk::PvdEntry;
use coldspray_mesh::{half_disk, write_vtu_quads};
use serde::Serialize;

use crate::case::{Case, CaseError};
use crate::error::{DriverError, Guard};
use crate::frames::{
    celsius, grid_cell_fields, grid_node_fields, push, solid_element_fields, solid_node_fields,
};
use crate::heat::{CoolingPlan, CoolingReport};
use crate::impact::ModelEnergies;
use crate::impact_loop::{collapse_guard, energy_guard, take_due_sections};
use crate::impact_setup::{end_time_fits, heat_settings, impact_materials, outer_boundary};
use crate::impact_summary::{ImpactSummary, ModelEnd, impact_summary};
use crate::output::{ImpactRow, impact_history_csv};
use crate::progress::Progress;
use crate::run_state::{Checkpoint, ImpactTally, RunState};
use crate::rz_impact::{RzImpactError, RzImpactModel, RzImpactSetup};
use crate::section::SectionData;
use crate::time_loop::{self, RecordOf, RunStatus, Schedule, Simulation, at_end};

/// What `check` reports about an r–z impact model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RzImpactInfo {
    /// Substrate grid cells `[nr, nz]`.
    pub grid: [usize; 2],
    /// Substrate cells.
    pub cells: usize,
    /// Particle ring elements.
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

/// `summary.json` of an r–z impact: the 3D impact's summary, marked with its model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RzImpactSummary {
    /// `"axisymmetric"`.
    pub model: &'static str,
    /// The results and facts of the run, as the 3D impact's (energies and volumes of the
    /// whole body of revolution).
    #[serde(flatten)]
    pub impact: ImpactSummary,
}

pub use crate::run_state::RzLoopState;

/// The result of an r–z impact run: its summary, its history and the sections of the r–z
/// plane ([`RzImpactRun::section`]).
pub struct RzImpactResult {
    /// `summary.json`.
    pub summary: RzImpactSummary,
    /// `history.csv`, one row per output interval.
    pub history: Vec<ImpactRow>,
    /// Section at the end of the impact.
    pub section: SectionData,
    /// Section after the cooling phase, when there was one.
    pub cooled_section: Option<SectionData>,
    /// Sections at `output.section_times_ns` (in increasing time, duplicates once), each
    /// taken at the first step at or after its time.
    pub sections: Vec<SectionData>,
}

/// A case with `mesh.symmetry: axisymmetric`, built into the r–z model.
pub struct RzImpactRun {
    /// The case.
    pub case: Case,
    /// The coupled model.
    pub model: RzImpactModel,
    /// Particle material.
    pub particle_material: Material,
    /// Substrate material.
    pub substrate_material: Material,
    /// Refined cell size (m).
    pub cell_size: f64,
}

impl RzImpactRun {
    /// Validate the case and build the particle's half-section, the r–z substrate and
    /// their coupling, with the heat paths of `thermal.mode`.
    pub fn build(case: &Case) -> Result<RzImpactRun, DriverError> {
        case.validate()?;
        if !case.mesh.symmetry.is_axisymmetric() {
            return Err(CaseError::OutOfRange {
                field: "mesh.symmetry".into(),
                value: format!("{:?}", case.mesh.symmetry).to_lowercase(),
                allowed: "axisymmetric for the r–z model".into(),
            }
            .into());
        }
        let (particle_material, substrate_material) = impact_materials(case)?;
        let p = &case.particle;
        let s = &case.substrate;
        let dp = p.diameter_um * 1e-6;
        let h = dp / case.mesh.cells_per_diameter as f64;
        let particle = half_disk(0.5 * dp, dp / case.mesh.particle_elements() as f64)?;
        let grid = case.grid_spec().build_rz()?;
        // The outer radius and the bottom as asked, the top lets material and void out (as
        // the 3D model's faces).
        let boundaries = RzBoundaries::all(outer_boundary(case)).with_top(Boundary::Outflow);
        let setup = RzImpactSetup {
            particle,
            particle_material: particle_material.clone(),
            velocity: p.velocity_m_s,
            particle_temperature: p.temperature_c + ZERO_CELSIUS_K,
            grid,
            substrate_material: substrate_material.clone(),
            substrate_temperature: s.temperature_c + ZERO_CELSIUS_K,
            gap: 0.25 * h,
            cfl: case.solver.cfl,
            subcycling: case.solver.subcycling == crate::case::Subcycling::Auto,
            lagrange: case.solver.lagrange(),
            euler: case.substrate_settings(),
            boundaries,
            coupling: case.contact.settings(),
            heat: heat_settings(case),
        };
        let mut model = RzImpactModel::new(setup).map_err(setup_error)?;
        let (dt, _) = model.planned_step().map_err(setup_error)?;
        end_time_fits(case, dt)?;
        Ok(RzImpactRun {
            case: case.clone(),
            model,
            particle_material,
            substrate_material,
            cell_size: h,
        })
    }

    /// Size, first step and memory of the model.
    pub fn info(&mut self) -> Result<RzImpactInfo, DriverError> {
        let (dt, particle_dt) = self.model.planned_step().map_err(setup_error)?;
        let m = &self.model;
        let g = m.substrate.grid();
        let cells = g.cell_count();
        // About 60 doubles per cell and 40 per node of the substrate's state and scratch,
        // 110 per element and 30 per node of the particle's.
        let bytes = (cells * 60 + g.node_count() * 40) * 8
            + (m.solid.element_count() * 110 + m.solid.node_count() * 30) * 8;
        Ok(RzImpactInfo {
            grid: g.cells(),
            cells,
            elements: m.solid.element_count(),
            nodes: m.solid.node_count(),
            coupling_points: m.coupling().point_count(),
            cell_size_um: self.cell_size * 1e6,
            time_step_ns: dt * 1e9,
            particle_step_ns: particle_dt * 1e9,
            substeps: (dt / particle_dt).ceil().max(1.0) as u64,
            estimated_steps: (self.case.end_time_ns * 1e-9 / dt).ceil() as u64,
            memory_mb: bytes as f64 / 1e6,
        })
    }

    fn row(&self, e: &ModelEnergies, dt: f64, tmax: f64, leakage: f64, melted: f64) -> ImpactRow {
        let m = &self.model;
        let c = m.last_coupling();
        ImpactRow {
            time_ns: m.time() * 1e9,
            cycle: m.cycle(),
            dt_ns: dt * 1e9,
            crater_depth_um: m.crater_depth() * 1e6,
            penetration_um: m.particle_penetration() * 1e6,
            particle_velocity_z_m_s: m.particle_velocity(),
            contact_points: c.active_points,
            normal_force_n: c.normal_force,
            leakage_fraction: leakage,
            max_substrate_temperature_c: tmax - ZERO_CELSIUS_K,
            melted_volume_um3: melted * 1e18,
            particle_kinetic_j: e.particle_kinetic_j,
            particle_internal_j: e.particle_internal_j,
            substrate_kinetic_j: e.substrate_kinetic_j,
            substrate_internal_j: e.substrate_internal_j,
            contact_j: e.contact_j,
            boundary_work_j: e.boundary_work_j,
            particle_plastic_j: e.particle_plastic_j,
            particle_hourglass_j: e.particle_hourglass_j,
            particle_bulk_viscosity_j: e.particle_bulk_viscosity_j,
            substrate_plastic_j: e.substrate_plastic_j,
            substrate_hourglass_j: e.substrate_hourglass_j,
            substrate_remap_loss_j: e.substrate_remap_loss_j,
            outflow_j: e.outflow_j,
            friction_j: e.friction_j,
            heat_j: e.heat_j,
            initial_j: e.initial_j,
            energy_error: e.error,
        }
    }

    /// The summary of the run as it stands, from the loop's accumulators.
    fn summary(
        &self,
        st: &RzLoopState,
        status: RunStatus,
        failure: Option<String>,
        cooling: Option<CoolingReport>,
    ) -> RzImpactSummary {
        let m = &self.model;
        let max = |v: &[f64]| v.iter().fold(0.0f64, |a, &b| a.max(b));
        let end = ModelEnd {
            status,
            failure,
            cooling,
            crater_depth: m.crater_depth(),
            rebound_velocity: m.particle_velocity(),
            contact: m.last_coupling().active_points,
            embedded_fraction: m.embedded_fraction(),
            melt: m.melt(),
            volume_scale: 1e18,
            heat: m.heat_account(),
            max_plastic_strain: [
                max(&m.substrate_plastic_strain()),
                max(m.solid.element_eqps()),
            ],
            energies: m.energies(),
            end_time: m.time(),
            cells: m.substrate.grid().cell_count(),
            elements: m.solid.element_count(),
            cycles: m.cycle(),
            particle_cycles: m.solid.cycle(),
            wall_s: st.wall_s,
        };
        let impact = impact_summary(
            &self.case,
            &self.particle_material,
            &self.substrate_material,
            &st.tally,
            end,
        );
        RzImpactSummary {
            model: "axisymmetric",
            impact,
        }
    }

    /// Write the ParaView frames of the present state stamped `time` (s), with the 3D
    /// frames' fields: the particle's quads and the substrate's r–z grid as quads (points
    /// `[r, z, 0]`, vectors `[v_r, v_z, 0]`), each added to its `.pvd` series.
    fn write_frame(
        &self,
        dir: &Path,
        time: f64,
        frames: &mut [Vec<PvdEntry>; 2],
    ) -> Result<(), DriverError> {
        let m = &self.model;
        let [particle, substrate] = frames;
        let plane =
            |v: &[[f64; 2]]| -> Vec<[f64; 3]> { v.iter().map(|v| [v[0], v[1], 0.0]).collect() };
        let displacement: Vec<[f64; 3]> = m
            .solid
            .positions()
            .iter()
            .zip(m.solid.reference_positions())
            .map(|(x, x0)| [x[0] - x0[0], x[1] - x0[1], 0.0])
            .collect();
        let mut von_mises = vec![0.0; m.solid.element_count()];
        m.solid.von_mises_into(&mut von_mises);
        let file = format!("particle_{:05}.vtu", particle.len());
        write_vtu_quads(
            &dir.join(&file),
            m.solid.positions(),
            m.connectivity(),
            &solid_node_fields(&displacement, &plane(m.solid.velocities())),
            &solid_element_fields(
                m.solid.element_eqps(),
                &celsius(m.solid.element_temperatures()),
                &von_mises,
                &m.solid.pressures(),
            ),
        )?;
        push(dir, "particle", time, file, particle)?;

        let g = m.substrate.grid();
        let nr = g.cells()[0];
        let points: Vec<[f64; 2]> = (0..g.node_count())
            .map(|n| m.substrate.node_position(n))
            .collect();
        let quads: Vec<[usize; 4]> = (0..g.cell_count())
            .map(|c| {
                let (i, k) = (c % nr, c / nr);
                [
                    g.node_index(i, k),
                    g.node_index(i + 1, k),
                    g.node_index(i + 1, k + 1),
                    g.node_index(i, k + 1),
                ]
            })
            .collect();
        let phi = m.substrate.material_fraction();
        // Temperature of the material, NaN in void (as the 3D grid frames).
        let fields = &m.substrate.cells().materials[0];
        let temperature: Vec<f64> = fields
            .temperature
            .iter()
            .zip(&fields.volume_fraction)
            .map(|(&t, &f)| {
                if f > 0.0 {
                    t - ZERO_CELSIUS_K
                } else {
                    f64::NAN
                }
            })
            .collect();
        let file = format!("substrate_{:05}.vtu", substrate.len());
        write_vtu_quads(
            &dir.join(&file),
            &points,
            &quads,
            &grid_node_fields(&plane(m.substrate.velocities())),
            &grid_cell_fields(&phi, &m.substrate_plastic_strain(), &temperature),
        )?;
        push(dir, "substrate", time, file, substrate)
    }
}

/// Add `file` at `time` (s) to the series `stem` and rewrite its `.pvd`.
/// A set-up failure of the r–z model as a driver error.
fn setup_error(e: RzImpactError) -> DriverError {
    DriverError::RzModel(Box::new(e))
}

/// The r–z run as a [`Simulation`] of the time loop.
struct RzImpactLoop {
    run: RzImpactRun,
    /// `output.section_times_ns`, sorted (ns).
    section_times: Vec<f64>,
    /// The next of them to take.
    next_section: usize,
    /// The sections taken.
    sections: Vec<SectionData>,
    /// The section at the end of the impact, once finished.
    end_section: Option<SectionData>,
    /// The section after the cooling phase, once finished with one.
    cooled_section: Option<SectionData>,
}

impl RzImpactLoop {
    fn step_error(&self, source: RzImpactError) -> DriverError {
        DriverError::RzStep {
            cycle: self.run.model.cycle(),
            time_ns: self.run.model.time() * 1e9,
            source: Box::new(source),
        }
    }
}

impl Simulation for RzImpactLoop {
    type Row = ImpactRow;
    type Tally = ImpactTally;
    type Frames = [Vec<PvdEntry>; 2];
    type Summary = RzImpactSummary;

    fn time(&self) -> f64 {
        self.run.model.time()
    }

    fn cycle(&self) -> u64 {
        self.run.model.cycle()
    }

    fn schedule(&self) -> Schedule {
        Schedule::of(&self.run.case)
    }

    fn start_tally(&self) -> ImpactTally {
        ImpactTally::start(self.run.model.max_substrate_temperature())
    }

    /// The sections that are due and the deepest penetration, every step.
    fn begin_step(&mut self, end: f64, tally: &mut ImpactTally) -> Result<bool, DriverError> {
        let t = self.run.model.time();
        let run = &self.run;
        take_due_sections(
            t,
            &self.section_times,
            &mut self.next_section,
            &mut self.sections,
            || Ok(run.section()),
        )?;
        tally.note_penetration(self.run.model.particle_penetration(), t);
        Ok(at_end(t, end))
    }

    /// The row, and the extremes kept at the output times.
    fn record(&mut self, tally: &mut ImpactTally) -> Result<ImpactRow, DriverError> {
        let m = &mut self.run.model;
        let substrate_temperature = m.max_substrate_temperature();
        let e = m.energies();
        let leakage = m.leakage_fraction();
        tally.note_output(
            substrate_temperature,
            m.solid.element_temperatures(),
            e.error,
            leakage,
        );
        let melted = m.melted_volume_now();
        if let Err(source) = m.melt_depth_now() {
            return Err(self.step_error(source));
        }
        let tmax = tally.max_substrate_temperature;
        Ok(self.run.row(&e, tally.dt, tmax, leakage, melted))
    }

    fn check_output(&self, row: &ImpactRow) -> Result<(), Guard> {
        finite_guard(&self.run.model)?;
        energy_guard(row.energy_error, self.run.case.solver.max_energy_error)
    }

    fn write_frames(
        &self,
        dir: &Path,
        time: f64,
        frames: &mut [Vec<PvdEntry>; 2],
    ) -> Result<(), DriverError> {
        self.run.write_frame(dir, time, frames)
    }

    fn history_csv(rows: &[ImpactRow]) -> Result<String, DriverError> {
        impact_history_csv(rows)
    }

    /// One coupled step, of the model's own stable length.
    fn advance(&mut self, _end: f64, tally: &mut ImpactTally) -> Result<f64, DriverError> {
        let step = match self.run.model.step() {
            Ok(step) => step,
            Err(source) => return Err(self.step_error(source)),
        };
        tally.note_step(step.dt, step.particle_dt);
        Ok(step.dt)
    }

    /// Finite state, and the step not collapsed below `solver.min_dt_fraction` of its first.
    fn check_step(&self, tally: &ImpactTally) -> Result<(), Guard> {
        let m = &self.run.model;
        finite_guard(m)?;
        let nr = m.substrate.grid().cells()[0];
        collapse_guard(
            tally,
            self.run.case.solver.min_dt_fraction,
            self.run.case.solver.cfl,
            m.solid.element_stable_steps(),
            m.substrate.last_stable_step(),
            |c| format!("substrate cell {c} (i, k = {}, {})", c % nr, c / nr),
        )
    }

    /// The r–z checkpoint ([`RzImpactRun::checkpoint_bytes`]), taken after the outputs of
    /// its time as the 3D impact's.
    fn checkpoint(
        &self,
        record: &RzLoopState,
        every: Option<f64>,
    ) -> Result<Option<Vec<u8>>, DriverError> {
        self.run.checkpoint_bytes(record, every).map(Some)
    }

    fn unfinished_summary(
        &mut self,
        record: &RzLoopState,
        status: RunStatus,
        failure: Option<String>,
    ) -> Result<Option<RzImpactSummary>, DriverError> {
        Ok(Some(self.run.summary(record, status, failure, None)))
    }

    /// The section at the end of the impact, then the cooling phase when asked for (its
    /// frame stamped at the end of the cooling, and its section).
    fn finish(
        &mut self,
        record: &mut RecordOf<Self>,
        out: Option<&Path>,
    ) -> Result<RzImpactSummary, DriverError> {
        self.end_section = Some(self.run.section());
        let cooling_time = self.run.case.thermal.cooling_time_us * 1e-6;
        let cooling = if cooling_time > 0.0 {
            let report = match self.run.model.cool(CoolingPlan::new(cooling_time)) {
                Ok(report) => report,
                Err(source) => return Err(self.step_error(source)),
            };
            if let Some(dir) = out
                && self.run.case.output.paraview
            {
                let t = self.run.model.time() + report.duration_s;
                self.run.write_frame(dir, t, &mut record.frames)?;
            }
            let mut cooled = self.run.section();
            cooled.time_ns += report.duration_s * 1e9;
            self.cooled_section = Some(cooled);
            Some(report)
        } else {
            None
        };
        Ok(self
            .run
            .summary(record, RunStatus::Completed, None, cooling))
    }
}

/// Finite particle positions and velocities and substrate node velocities; the error names
/// the first node that is not.
fn finite_guard(m: &RzImpactModel) -> Result<(), Guard> {
    let finite = |v: &[f64; 2]| v.iter().all(|c| c.is_finite());
    for (what, values) in [
        ("position", m.solid.positions()),
        ("velocity", m.solid.velocities()),
    ] {
        if let Some(n) = values.iter().position(|v| !finite(v)) {
            return Err(Guard::NonFinite {
                what,
                place: format!("particle node {n}"),
            });
        }
    }
    if let Some(n) = m.substrate.velocities().iter().position(|v| !finite(v)) {
        return Err(Guard::NonFinite {
            what: "velocity",
            place: format!("substrate node {n}"),
        });
    }
    Ok(())
}

/// Run an r–z impact to the case's end time, writing `summary.json`, `history.csv` and the
/// ParaView files into `out` when given. A stop by the caller writes a checkpoint and the
/// summary marked `stopped`, a failure the summary marked `failed`.
pub fn run_rz_impact(
    run: RzImpactRun,
    out: Option<&Path>,
    progress: &mut dyn Progress,
) -> Result<(RzImpactResult, RzImpactRun), DriverError> {
    run_rz_impact_with(run, out, progress, None, None)
}

/// [`run_rz_impact`] with a checkpoint into `out` every `checkpoint_every` of simulated time
/// (s), continuing from `resume` when given (the model restored from the same checkpoint,
/// [`crate::checkpoint::resume`]): the history and the ParaView series go on in `out`.
pub fn run_rz_impact_with(
    run: RzImpactRun,
    out: Option<&Path>,
    progress: &mut dyn Progress,
    checkpoint_every: Option<f64>,
    resume: Option<RzLoopState>,
) -> Result<(RzImpactResult, RzImpactRun), DriverError> {
    let section_times = run.case.output.sorted_section_times();
    // A restarted run has taken the sections before its start already (they are not in
    // the checkpoint): it records only those still ahead.
    let next_section =
        section_times.partition_point(|&ts| run.model.time() > ts * 1e-9 * (1.0 + 1e-12));
    let mut sim = RzImpactLoop {
        run,
        next_section,
        sections: Vec::with_capacity(section_times.len()),
        section_times,
        end_section: None,
        cooled_section: None,
    };
    let (summary, record) = time_loop::run(&mut sim, out, progress, checkpoint_every, resume)?;
    Ok((
        RzImpactResult {
            summary,
            history: record.history,
            section: sim.end_section.unwrap_or_default(),
            cooled_section: sim.cooled_section,
            sections: sim.sections,
        },
        sim.run,
    ))
}

impl RzImpactRun {
    /// The bytes of a checkpoint of this run with loop record `st`: the case, the model's
    /// [`crate::rz_impact::RzImpactSnapshot`] and the record, as
    /// [`RunState::RzImpact`].
    pub fn checkpoint_bytes(
        &self,
        st: &RzLoopState,
        checkpoint_every: Option<f64>,
    ) -> Result<Vec<u8>, DriverError> {
        let model = self.model.state().map_err(setup_error)?;
        let (cycle, time) = (model.cycle, model.time);
        Checkpoint {
            case_ron: self.case.to_ron(),
            state: RunState::RzImpact {
                model: Box::new(model),
                loop_state: st.clone(),
            },
            checkpoint_every,
        }
        .encode(cycle, time)
    }
}
