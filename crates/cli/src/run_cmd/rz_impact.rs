//! `coldspray run` and `coldspray check` for an impact case with `mesh.symmetry:
//! axisymmetric`: the r–z model (with its checkpoints, and continued from one by `--restart`),
//! its pictures (the 3D run's files, the r–z plane mirrored about the axis) and its summary
//! on the terminal.

use std::path::Path;

use anyhow::Result;
use coldspray::case::Case;
use coldspray::rz_impact_run::{RzImpactRun, RzLoopState, run_rz_impact_with};
use tracing::info;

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
    info!(
        cells = facts.cells,
        elements = facts.elements,
        dt_ns = facts.time_step_ns,
        steps = facts.estimated_steps,
        "axisymmetric model built"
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
    println!("case {} is valid", case.name);
    println!(
        "  particle        {} µm {} sphere at {} m/s, axisymmetric (r–z) model",
        case.particle.diameter_um, model.particle_material.name, case.particle.velocity_m_s,
    );
    println!("  substrate       {}", model.substrate_material.name);
    println!(
        "  grid            {} × {} = {} r–z cells, refined size {:.3} µm",
        i.grid[0], i.grid[1], i.cells, i.cell_size_um
    );
    println!(
        "  particle        {} ring elements, {} nodes",
        i.elements, i.nodes
    );
    println!("  coupling points {}", i.coupling_points);
    match case.solver.subcycling {
        coldspray::case::Subcycling::Auto => println!(
            "  time step       {:.4} ns substrate, {:.4} ns particle × {} substeps (cfl {}, subcycling auto)",
            i.time_step_ns, i.particle_step_ns, i.substeps, case.solver.cfl
        ),
        coldspray::case::Subcycling::Off => println!(
            "  time step       {:.4} ns, one for both (cfl {}, subcycling off)",
            i.time_step_ns, case.solver.cfl
        ),
    }
    println!("  steps to end    about {}", i.estimated_steps);
    println!("  memory          {:.1} MB", i.memory_mb);
    Ok(())
}
