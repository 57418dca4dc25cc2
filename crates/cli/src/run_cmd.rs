//! `coldspray run`, `coldspray example` and `coldspray check`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use clap::Args;
use coldspray::case::{self, Case, Formulation, Target};
use coldspray::run::{RodLoopState, run_model_with};
use coldspray::{Model, Progress, ProgressInfo};
use indicatif::ProgressStyle;
use tracing::{Span, info, info_span};
use tracing_indicatif::span_ext::IndicatifSpanExt;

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

/// The case of `path` (or the default case) with `overrides` applied, validated.
pub(crate) fn load(path: Option<&Path>, overrides: &[String]) -> Result<Case> {
    let mut case = match path {
        None => Case::default(),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read case file {}", p.display()))?;
            Case::from_ron(&text, &p.display().to_string())?
        }
    };
    for s in overrides {
        case.set(s)?;
    }
    case.validate()?;
    Ok(case)
}

/// Set by Ctrl-C: the running loop stops at the end of its step.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The error of a run that ended early: a run stopped by Ctrl-C says where its checkpoint
/// and outputs are and how to continue; any other error passes through.
pub(crate) fn stopped(e: coldspray::DriverError, out: &Path) -> anyhow::Error {
    if let coldspray::DriverError::Stopped { time_ns } = e {
        println!(
            "stopped at t = {time_ns:.3} ns; the checkpoint and the outputs so far are in {}",
            out.display()
        );
        println!("continue with: coldspray run --restart {}", out.display());
        anyhow::anyhow!("stopped by Ctrl-C before the end time")
    } else {
        e.into()
    }
}

/// On the first Ctrl-C ask the run to stop (it writes a checkpoint and its outputs); on a
/// second one, leave at once.
pub(crate) fn catch_ctrl_c() {
    let installed = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    if let Err(e) = installed {
        tracing::warn!("Ctrl-C will not write a checkpoint: {e}");
    }
}

/// A progress bar on the run's tracing span: simulated time, step, time step, time left.
pub(crate) struct Bar {
    span: Span,
    last: std::time::Instant,
}

impl Progress for Bar {
    fn update(&mut self, p: &ProgressInfo) -> bool {
        if INTERRUPTED.load(Ordering::Relaxed) {
            return false;
        }
        let now = std::time::Instant::now();
        if now.duration_since(self.last).as_millis() >= 100 || p.time >= p.end_time {
            self.last = now;
            self.span
                .pb_set_position((1000.0 * p.time / p.end_time).round() as u64);
            self.span.pb_set_message(&format!(
                "t {:.3} µs / {:.3} µs  step {}  dt {:.3} ns",
                p.time * 1e6,
                p.end_time * 1e6,
                p.cycle,
                p.dt * 1e9
            ));
        }
        true
    }
}

/// The tracing span that carries a run's progress bar (simulated time in thousandths).
pub(crate) fn progress_span() -> Span {
    styled(info_span!("run"))
}

/// A run's progress bar under `parent` (one case of a study), labelled `name`.
pub(crate) fn progress_span_in(parent: &Span, name: &str) -> Span {
    styled(info_span!(parent: parent, "case", name))
}

fn styled(span: Span) -> Span {
    span.pb_set_style(
        &ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% {msg} (left {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    span.pb_set_length(1000);
    span
}

impl Bar {
    /// A bar drawing on `span`.
    pub(crate) fn new(span: &Span) -> Bar {
        Bar {
            span: span.clone(),
            last: std::time::Instant::now(),
        }
    }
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
        return crate::impact_cmd::restart(dir, every);
    }
    let case = load(args.case.as_deref(), &args.set)?;
    let out = args
        .out
        .unwrap_or_else(|| Path::new("out").join(&case.name));
    if case.target == Target::Substrate {
        return crate::impact_cmd::run(&case, &out, every);
    }
    if case.particle.formulation == Formulation::Eulerian {
        if every.is_some() {
            anyhow::bail!(
                "--checkpoint-every-ns: checkpoints are made of impacts and Lagrangian bodies only"
            );
        }
        return euler_rod(&case, &out);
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
    continue_rod(model, &out, every, None)
}

/// Run (or continue, from `resume`) a body on a rigid wall into `out`.
pub(crate) fn continue_rod(
    model: Model,
    out: &Path,
    every: Option<f64>,
    resume: Option<RodLoopState>,
) -> Result<()> {
    catch_ctrl_c();
    let span = progress_span();
    let entered = span.enter();
    let mut bar = Bar::new(&span);
    let result = run_model_with(model, Some(out), &mut bar, every, resume);
    drop(entered);
    drop(span);
    let (summary, _) = result.map_err(|e| stopped(e, out))?;
    println!(
        "{}: {} elements, {} steps in {:.1} s ({:.2e} element-cycles/s on {} threads)",
        summary.case,
        summary.elements,
        summary.cycles,
        summary.wall_s,
        summary.element_cycles_per_s,
        summary.threads
    );
    println!(
        "final length {:.3} mm (from {:.3} mm), foot diameter {:.3} mm, max plastic strain {:.3}, max temperature {:.1} °C, energy error {:.2e}",
        summary.final_length_mm,
        summary.initial_length_mm,
        summary.final_foot_diameter_mm,
        summary.max_equivalent_plastic_strain,
        summary.max_temperature_c,
        summary.energy_error
    );
    println!("results in {}", out.display());
    Ok(())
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
    if case.target == Target::Substrate {
        return crate::impact_cmd::check(&case);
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

/// `coldspray run` of a rod modelled as Eulerian material.
fn euler_rod(case: &Case, out: &Path) -> Result<()> {
    let span = progress_span();
    let entered = span.enter();
    let mut bar = Bar::new(&span);
    let result = coldspray::euler_rod::run_euler_rod(case, Some(out), &mut bar);
    drop(entered);
    drop(span);
    let s = result?;
    println!(
        "{}: {} cells, {} steps in {:.1} s ({:.2e} cell-cycles/s on {} threads)",
        s.case, s.cells, s.cycles, s.wall_s, s.cell_cycles_per_s, s.threads
    );
    println!(
        "final length {:.3} mm (from {:.3} mm), foot diameter {:.3} mm, max plastic strain {:.3}, mass error {:.1e}, energy error {:.2e}",
        s.final_length_mm,
        s.initial_length_mm,
        s.final_foot_diameter_mm,
        s.max_equivalent_plastic_strain,
        s.mass_error,
        s.energy_error
    );
    println!("results in {}", out.display());
    Ok(())
}
