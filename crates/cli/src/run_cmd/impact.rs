//! `coldspray run` and `coldspray check` for a case whose target is the substrate: the
//! coupled impact, its summary on the terminal and its pictures.

use std::path::Path;

use anyhow::Result;
use coldspray::case::Case;
use coldspray::impact_run::{ImpactRun, RunOptions, run_impact_with};

use super::impact_text::{CheckReport, log_built, print_check};
use crate::folders;
use crate::pictures;
use crate::progress::{self, with_bar};
use crate::results;

/// Run an impact case into `out`, then draw its plots there.
pub fn run(case: &Case, out: &Path, checkpoint_every: Option<f64>) -> Result<()> {
    let mut model = ImpactRun::build(case)?;
    folders::create_with_case(out, case)?;
    let facts = model.info()?;
    log_built(
        facts.cells,
        facts.elements,
        facts.time_step_ns,
        facts.estimated_steps,
        "model built",
    );
    let options = RunOptions {
        checkpoint_every,
        resume: None,
    };
    drive(model, out, options)
}

/// Run (or continue, as `options` say) the impact `run` into `out`, then draw its pictures
/// and print its results.
pub fn drive(run: ImpactRun, out: &Path, options: RunOptions) -> Result<()> {
    progress::catch_ctrl_c();
    let result = with_bar(|bar| run_impact_with(run, Some(out), bar, options));
    let (result, run) = result.map_err(|e| progress::stopped(e, out))?;
    pictures::draw(&result, &run.case, out)?;
    results::print_run(&result.summary, out)
}

/// `coldspray check` of an impact case.
pub fn check(case: &Case) -> Result<()> {
    let mut model = ImpactRun::build(case)?;
    let i = model.info()?;
    let model_name = format!("{:?}", case.mesh.symmetry);
    let report = CheckReport {
        model: &model_name,
        particle_material: &model.particle_material.name,
        substrate_material: &model.substrate_material.name,
        grid: format!(
            "{} × {} × {} = {} cells",
            i.grid[0], i.grid[1], i.grid[2], i.cells
        ),
        cell_size_um: i.cell_size_um,
        elements: format!("{} elements", i.elements),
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
