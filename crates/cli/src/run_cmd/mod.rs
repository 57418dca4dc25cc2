//! `coldspray run`, `coldspray example` and `coldspray check`: the case decides the model
//! (an impact on the substrate, a Lagrangian body or an Eulerian rod on a wall), whose
//! runner is a sub-module.

mod impact;
mod impact_text;
mod rod;
mod rz_impact;

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use coldspray::Model;
use coldspray::case::{self, Formulation, Target};
use coldspray::checkpoint;
use coldspray::impact_run::RunOptions;
use tracing::info;

use crate::case_input::load;
use crate::folders;

/// Arguments of `coldspray run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Case file (RON); without it, the built-in default case (the paper's baseline impact).
    case: Option<PathBuf>,
    /// Output folder (default `out/<case name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a field of the case by its path, e.g. `--set particle.velocity_m_s=250`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Write a checkpoint into the output folder every this much simulated time (ns),
    /// alternating between checkpoint_A.bin and checkpoint_B.bin (impact cases).
    #[arg(long, value_name = "NS")]
    checkpoint_every_ns: Option<f64>,
    /// Continue the run whose output folder is DIR from its newest valid checkpoint; the
    /// outputs are continued in DIR (the case comes from the checkpoint).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["case", "out", "set"])]
    restart: Option<PathBuf>,
}

/// Arguments of `coldspray check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Case file (RON).
    case: PathBuf,
    /// Override a field of the case by its path before checking.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

/// Arguments of `coldspray example`.
#[derive(Args, Debug)]
pub struct ExampleArgs {
    /// Name of the example (`taylor`); `--list` shows them all.
    name: Option<String>,
    /// List the examples.
    #[arg(long)]
    list: bool,
}

/// `coldspray run`.
pub fn run(args: RunArgs) -> Result<()> {
    let every = match args.checkpoint_every_ns {
        Some(t) if !(t > 0.0 && t.is_finite()) => {
            anyhow::bail!("--checkpoint-every-ns {t}: allowed a positive number of ns")
        }
        t => t.map(|t| t * 1e-9),
    };
    if let Some(dir) = &args.restart {
        return restart(dir, every);
    }
    let case = load(args.case.as_deref(), &args.set)?;
    let out = args
        .out
        .unwrap_or_else(|| folders::default_out(&case.name, ""));
    if case.target == Target::Substrate && case.mesh.symmetry.is_axisymmetric() {
        return rz_impact::run(&case, &out, every);
    }
    if case.target == Target::Substrate {
        return impact::run(&case, &out, every);
    }
    if case.particle.formulation == Formulation::Eulerian {
        if every.is_some() {
            anyhow::bail!(
                "--checkpoint-every-ns: checkpoints are made of impacts and Lagrangian bodies only"
            );
        }
        return rod::euler_rod(&case, &out);
    }
    let model = Model::build(&case)?;
    let facts = model.info()?;
    info!(
        elements = facts.elements,
        nodes = facts.nodes,
        dt_ns = facts.time_step_ns,
        steps = facts.estimated_steps,
        "model built"
    );
    rod::continue_rod(model, &out, every, None)
}

/// Continue the run of the output folder `dir` from its newest valid checkpoint, a 3D or an
/// axisymmetric (r–z) impact or a body on a wall, each in its own model (the checkpoint says
/// which); `checkpoint_every` replaces the checkpoint's own interval.
fn restart(dir: &Path, checkpoint_every: Option<f64>) -> Result<()> {
    let (path, header, ck) = checkpoint::read_latest(dir)?;
    info!(
        file = %path.display(),
        cycle = header.cycle,
        t_ns = header.time * 1e9,
        "restarting"
    );
    match checkpoint::resume(ck)? {
        (checkpoint::Resumed::Impact(run, state), every) => {
            let options = RunOptions {
                checkpoint_every: checkpoint_every.or(every),
                resume: Some(state),
            };
            impact::drive(*run, dir, options)
        }
        (checkpoint::Resumed::Rod(model, state), every) => {
            rod::continue_rod(*model, dir, checkpoint_every.or(every), Some(state))
        }
        (checkpoint::Resumed::RzImpact(run, state), every) => {
            rz_impact::drive(*run, dir, checkpoint_every.or(every), Some(state))
        }
    }
}

/// `coldspray example`.
pub fn example(args: ExampleArgs) -> Result<()> {
    if args.list || args.name.is_none() {
        for n in case::example_names() {
            println!("{n}");
        }
        return Ok(());
    }
    print!(
        "{}",
        case::example(args.name.as_deref().unwrap_or_default())?
    );
    Ok(())
}

/// `coldspray check`.
pub fn check(args: CheckArgs) -> Result<()> {
    let case = load(Some(&args.case), &args.set)?;
    if case.target == Target::Substrate && case.mesh.symmetry.is_axisymmetric() {
        return rz_impact::check(&case);
    }
    if case.target == Target::Substrate {
        return impact::check(&case);
    }
    if case.particle.formulation == Formulation::Eulerian {
        let (e, material) = coldspray::euler_rod::build(&case)?;
        let g = e.grid().cells();
        println!("case {} is valid", case.name);
        println!(
            "  body            Eulerian {:?} of {}, {:?} model",
            case.particle.shape, material.name, case.mesh.symmetry
        );
        println!(
            "  grid            {} × {} × {} = {} cells",
            g[0],
            g[1],
            g[2],
            e.grid().cell_count()
        );
        println!("  time step       {:.4} ns", e.stable_time_step().dt * 1e9);
        return Ok(());
    }
    let model = Model::build(&case)?;
    let i = model.info()?;
    println!("case {} is valid", case.name);
    println!(
        "  body            {:?} of {}, {:?} model",
        case.particle.shape, model.material.name, case.mesh.symmetry
    );
    println!("  elements        {}", i.elements);
    println!("  nodes           {}", i.nodes);
    println!("  element size    {:.2} µm", i.element_size_um);
    println!("  mass (model)    {:.4} mg", i.mass_mg);
    println!(
        "  time step       {:.4} ns (cfl {})",
        i.time_step_ns, case.solver.cfl
    );
    println!("  steps to end    about {}", i.estimated_steps);
    println!("  memory          {:.1} MB", i.memory_mb);
    Ok(())
}
