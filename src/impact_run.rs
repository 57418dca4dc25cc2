//! The run of an impact: the coupled model of [`crate::impact_setup`] as a [`Simulation`]
//! of the time loop, with the mid-plane sections it takes on the way and the cooling
//! phase after the end time. [`run_impact_with`] builds it, runs the loop and gathers the
//! result.

use std::path::Path;

use coldspray_mesh::vtk::PvdEntry;

use crate::error::{DriverError, Guard};
use crate::heat::CoolingPlan;
use crate::impact_loop::{collapse_guard, energy_guard, take_due_sections};
use crate::output::impact_history_csv;
use crate::progress::Progress;
pub use crate::run_state::{ImpactTally, LoopState};
use crate::time_loop::{self, RecordOf, Schedule, Simulation, at_end};

pub use crate::impact_setup::{ImpactInfo, ImpactRun};
pub use crate::impact_summary::{ImpactSummary, Outcome};
pub use crate::output::ImpactRow;
pub use crate::section::SectionData;
pub use crate::time_loop::RunStatus;

/// The result of an impact run: its summary, its history and the sections.
pub struct ImpactResult {
    /// `summary.json`.
    pub summary: ImpactSummary,
    /// `history.csv`, one row per output interval.
    pub history: Vec<ImpactRow>,
    /// Mid-plane section at the end of the impact.
    pub section: SectionData,
    /// Mid-plane section after the cooling phase, when there was one.
    pub cooled_section: Option<SectionData>,
    /// Mid-plane sections at `output.section_times_ns` (in increasing time, duplicates
    /// once), each taken at the first step at or after its time.
    pub sections: Vec<SectionData>,
}

/// How [`run_impact_with`] runs besides the case.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Write a checkpoint into the output folder every this much simulated time (s).
    pub checkpoint_every: Option<f64>,
    /// Continue from this loop state (the model restored from the same checkpoint).
    pub resume: Option<LoopState>,
}

impl LoopState {
    /// The loop state at the start of a run.
    pub fn start(run: &ImpactRun) -> LoopState {
        LoopState::new(ImpactTally::start(run.max_substrate_temperature()))
    }
}

/// Run an impact to the case's end time, writing `summary.json`, `history.csv` and the
/// ParaView files into `out` when given.
pub fn run_impact(
    run: ImpactRun,
    out: Option<&Path>,
    progress: &mut dyn Progress,
) -> Result<(ImpactResult, ImpactRun), DriverError> {
    run_impact_with(run, out, progress, RunOptions::default())
}

/// [`run_impact`] with checkpoints and restart. With an output folder, a stop by the
/// caller writes a checkpoint and a summary marked `stopped`; a solver error or a
/// run-time guard writes the ParaView frame (when enabled) and a summary marked `failed`.
pub fn run_impact_with(
    run: ImpactRun,
    out: Option<&Path>,
    progress: &mut dyn Progress,
    options: RunOptions,
) -> Result<(ImpactResult, ImpactRun), DriverError> {
    let mut sim = ImpactLoop::new(run);
    let every = options.checkpoint_every;
    let (summary, record) = time_loop::run(&mut sim, out, progress, every, options.resume)?;
    Ok(sim.result(summary, record))
}

/// The impact in the time loop, with the sections it takes on the way.
struct ImpactLoop {
    run: ImpactRun,
    /// `output.section_times_ns`, sorted (ns).
    section_times: Vec<f64>,
    /// The next of them to take.
    next_section: usize,
    /// The sections taken.
    sections: Vec<SectionData>,
    /// The section at the end of the impact and the one after cooling, once finished.
    end_sections: Option<(SectionData, Option<SectionData>)>,
}

impl ImpactLoop {
    fn new(run: ImpactRun) -> ImpactLoop {
        let section_times = run.case.output.sorted_section_times();
        // A restarted run has taken the sections before its start already (they are not in
        // the checkpoint): it records only those still ahead.
        let next_section =
            section_times.partition_point(|&ts| run.model.time() > ts * 1e-9 * (1.0 + 1e-12));
        ImpactLoop {
            sections: Vec::with_capacity(section_times.len()),
            section_times,
            next_section,
            end_sections: None,
            run,
        }
    }

    fn result(self, summary: ImpactSummary, record: LoopState) -> (ImpactResult, ImpactRun) {
        let (section, cooled_section) = self.end_sections.unwrap_or_default();
        let result = ImpactResult {
            summary,
            history: record.history,
            section,
            cooled_section,
            sections: self.sections,
        };
        (result, self.run)
    }

    fn impact_error(&self, source: crate::impact::ImpactError) -> DriverError {
        DriverError::ImpactStep {
            cycle: self.run.model.cycle(),
            time_ns: self.run.model.time() * 1e9,
            source,
        }
    }
}

impl Simulation for ImpactLoop {
    type Row = ImpactRow;
    type Tally = ImpactTally;
    type Frames = [Vec<PvdEntry>; 2];
    type Summary = ImpactSummary;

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
        LoopState::start(&self.run).tally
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
            || run.section(),
        )?;
        tally.note_penetration(self.run.model.particle_penetration(), t);
        Ok(at_end(t, end))
    }

    /// The row, and the extremes kept at the output times: temperatures, energy error,
    /// leakage, melt depth.
    fn record(&mut self, tally: &mut ImpactTally) -> Result<ImpactRow, DriverError> {
        let run = &mut self.run;
        let substrate_temperature = run.max_substrate_temperature();
        let e = run.model.energies();
        let leakage = run.model.leakage_fraction();
        tally.note_output(
            substrate_temperature,
            run.model.solid.element_temperatures(),
            e.error,
            leakage,
        );
        let m = &mut run.model;
        if let Err(e) = m.heat.melt_depth_now(&m.substrate) {
            return Err(self.impact_error(e.into()));
        }
        let tmax = tally.max_substrate_temperature;
        Ok(self.run.row(&e, tally.dt, tmax, leakage))
    }

    fn check_output(&self, row: &ImpactRow) -> Result<(), Guard> {
        finite_guard(&self.run)?;
        energy_guard(row.energy_error, self.run.case.solver.max_energy_error)
    }

    fn write_frames(
        &self,
        dir: &Path,
        time: f64,
        frames: &mut [Vec<PvdEntry>; 2],
    ) -> Result<(), DriverError> {
        let [particle, substrate] = frames;
        self.run.write_frame(dir, time, particle, substrate)
    }

    fn history_csv(rows: &[ImpactRow]) -> Result<String, DriverError> {
        impact_history_csv(rows)
    }

    /// One coupled step, of the model's own stable length.
    fn advance(&mut self, _end: f64, tally: &mut ImpactTally) -> Result<f64, DriverError> {
        let step = match self.run.model.step() {
            Ok(step) => step,
            Err(source) => return Err(self.impact_error(source)),
        };
        tally.note_step(step.dt, step.particle_dt);
        Ok(step.dt)
    }

    fn check_step(&self, tally: &ImpactTally) -> Result<(), Guard> {
        step_guards(&self.run, tally)
    }

    fn checkpoint(
        &self,
        record: &LoopState,
        every: Option<f64>,
    ) -> Result<Option<Vec<u8>>, DriverError> {
        self.run.checkpoint_bytes(record, every).map(Some)
    }

    fn unfinished_summary(
        &mut self,
        record: &LoopState,
        status: RunStatus,
        failure: Option<String>,
    ) -> Result<Option<ImpactSummary>, DriverError> {
        self.run.summary(record, status, failure, None).map(Some)
    }

    /// The section at the end of the impact, then the cooling phase when asked for (its
    /// frame stamped at the end of the cooling, and its section).
    fn finish(
        &mut self,
        record: &mut RecordOf<Self>,
        out: Option<&Path>,
    ) -> Result<ImpactSummary, DriverError> {
        let section = self.run.section()?;
        let cooling_time = self.run.case.thermal.cooling_time_us * 1e-6;
        let (cooling, cooled_section) = if cooling_time > 0.0 {
            let report = match self.run.model.cool(CoolingPlan::new(cooling_time)) {
                Ok(report) => report,
                Err(source) => return Err(self.impact_error(source)),
            };
            if let Some(dir) = out
                && self.run.case.output.paraview
            {
                let t = self.run.model.time() + report.duration_s;
                let [particle, substrate] = &mut record.frames;
                self.run.write_frame(dir, t, particle, substrate)?;
            }
            let mut cooled = self.run.section()?;
            cooled.time_ns += report.duration_s * 1e9;
            (Some(report), Some(cooled))
        } else {
            (None, None)
        };
        self.end_sections = Some((section, cooled_section));
        self.run
            .summary(record, RunStatus::Completed, None, cooling)
    }
}

/// Finite particle positions and velocities and substrate node velocities; the error
/// names the first node that is not.
fn finite_guard(run: &ImpactRun) -> Result<(), Guard> {
    let m = &run.model;
    let finite = |v: &[f64; 3]| v.iter().all(|c| c.is_finite());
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

/// After every step: [`finite_guard`], and neither the step nor the particle's substep
/// collapsed below `solver.min_dt_fraction` of its first.
fn step_guards(run: &ImpactRun, st: &ImpactTally) -> Result<(), Guard> {
    finite_guard(run)?;
    let m = &run.model;
    let [nx, ny, _] = m.substrate.grid().cells();
    collapse_guard(
        st,
        run.case.solver.min_dt_fraction,
        run.case.solver.cfl,
        m.solid.element_stable_steps(),
        m.substrate.last_stable_step(),
        |c| {
            let (i, j, k) = (c % nx, (c / nx) % ny, c / (nx * ny));
            format!("substrate cell {c} (i, j, k = {i}, {j}, {k})")
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    fn tiny() -> ImpactRun {
        let mut case = Case::default();
        case.mesh.cells_per_diameter = 4;
        case.end_time_ns = 5.0;
        case.output.interval_ns = 1.0;
        ImpactRun::build(&case).unwrap()
    }

    #[test]
    fn the_particle_is_meshed_apart_from_the_cells_when_asked() {
        let mut case = Case::default();
        case.mesh.cells_per_diameter = 4;
        let mut coarse = ImpactRun::build(&case).unwrap();
        case.mesh.particle_elements_per_diameter = Some(8);
        let mut fine = ImpactRun::build(&case).unwrap();
        let (c, f) = (coarse.info().unwrap(), fine.info().unwrap());
        // The same grid; about 2³ times the elements.
        assert_eq!(c.cells, f.cells);
        let ratio = f.elements as f64 / c.elements as f64;
        assert!((6.0..10.0).contains(&ratio), "{ratio}");
        assert_eq!(c.cell_size_um, f.cell_size_um);
    }

    #[test]
    fn the_step_guards_name_the_node_and_the_limiting_place() {
        let mut run = tiny();
        let mut st = LoopState::start(&run).tally;
        st.first_dt = 1e-12;
        st.dt = 1e-12;
        assert_eq!(step_guards(&run, &st), Ok(()));
        st.dt = 0.5e-15;
        match step_guards(&run, &st) {
            Err(Guard::TimeStepCollapse { place, .. }) => {
                assert!(
                    place.starts_with("particle element") || place.starts_with("substrate cell")
                )
            }
            other => panic!("{other:?}"),
        }
        st.dt = 1e-12;
        run.model.substrate.velocities_mut()[123][1] = f64::INFINITY;
        assert_eq!(
            step_guards(&run, &st),
            Err(Guard::NonFinite {
                what: "velocity",
                place: "substrate node 123".into()
            })
        );
    }

    #[test]
    fn the_energy_guard_refuses_a_non_finite_or_large_error() {
        assert_eq!(energy_guard(0.01, 0.05), Ok(()));
        assert!(matches!(
            energy_guard(0.06, 0.05),
            Err(Guard::EnergyBalance { .. })
        ));
        assert!(matches!(
            energy_guard(f64::NAN, 0.05),
            Err(Guard::NonFinite { .. })
        ));
    }
}
