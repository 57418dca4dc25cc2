//! `coldspray run` and `coldspray check` for an impact case with `mesh.symmetry:
//! axisymmetric`: the r–z model (with its checkpoints, and continued from one by `--restart`),
//! its pictures (the 3D run's files, the r–z plane mirrored about the axis) and its summary
//! on the terminal.

use std::path::Path;

use anyhow::Result;
use coldspray::case::Case;
use coldspray::rz_impact_run::{RzImpactRun, RzLoopState, run_rz_impact_with};

use super::impact_text::{CheckReport, log_built, print_check};
use crate::folders;
use crate::pictures;
use crate::progress::{self, with_bar};
use crate::results;

/// Run an r–z impact case into `out`, with a checkpoint every `checkpoint_every` of
/// simulated time (s), draw its pictures there and print its results.
pub fn run(case: &Case, out: &Path, checkpoint_every: Option<f64>) -> Result<()> {
    let mut model = RzImpactRun::build(case)?;
    folders::create_with_case(out, case)?;
    let facts = model.info()?;
    log_built(
        facts.cells,
        facts.elements,
        facts.time_step_ns,
        facts.estimated_steps,
        "axisymmetric model built",
    );
    drive(model, out, checkpoint_every, None)
}

/// Run (or continue, from `resume`) the r–z impact `run` into `out` and print its results;
/// Ctrl-C stops it with a checkpoint and says how to continue.
pub fn drive(
    run: RzImpactRun,
    out: &Path,
    checkpoint_every: Option<f64>,
    resume: Option<RzLoopState>,
) -> Result<()> {
    progress::catch_ctrl_c();
    let result = with_bar(|bar| run_rz_impact_with(run, Some(out), bar, checkpoint_every, resume));
    let (result, run) = result.map_err(|e| progress::stopped(e, out))?;
    pictures::draw_rz(&result, &run.case, out)?;
    results::print_run(&result.summary, out)
}

/// `coldspray check` of an r–z impact case.
pub fn check(case: &Case) -> Result<()> {
    let mut model = RzImpactRun::build(case)?;
    let i = model.info()?;
    let report = CheckReport {
        model: "axisymmetric (r–z)",
        particle_material: &model.particle_material.name,
        substrate_material: &model.substrate_material.name,
        grid: format!("{} × {} = {} r–z cells", i.grid[0], i.grid[1], i.cells),
        cell_size_um: i.cell_size_um,
        elements: format!("{} ring elements", i.elements),
        nodes: i.nodes,
        coupling_points: i.coupling_points,
        time_step_ns: i.time_step_ns,
        particle_step_ns: i.particle_step_ns,
        substeps: i.substeps,
        estimated_steps: i.estimated_steps,
        memory_mb: i.memory_mb,
    };
    print_check(case, &report);
    Ok(())
}
