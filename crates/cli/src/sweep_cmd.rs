//! `coldspray sweep`: run the Cartesian product of `--set KEY=V1,V2,...` overrides in
//! parallel, each case into its own folder, then write the table, the index and the plots.
//! The plan, folder names, resume check and tables are in [`crate::sweep`].

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use clap::Args;
use coldspray::case::{Case, Target};
use coldspray::impact_run::{ImpactRun, run_impact};
use coldspray::output::write_atomic;
use indicatif::ProgressStyle;
use serde_json::Value;
use tracing::{Span, info, info_span, warn};
use tracing_indicatif::span_ext::IndicatifSpanExt;

use crate::plots::{self, Marked, Series};
use crate::run_cmd::{Bar, load, progress_span_in};
use crate::sweep::{self, Finished, Plan, Status};

/// Arguments of `coldspray sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Base case file (RON); without it, the built-in default case. With `--case`, the
    /// folder of a plan.
    case: Option<PathBuf>,
    /// `KEY=V1,V2,...` varies a field over the listed values (the sweep is the Cartesian
    /// product of every list); `KEY=V` fixes it for every case.
    #[arg(
        long = "set",
        value_name = "KEY=V1,V2,...",
        required_unless_present = "case_index"
    )]
    set: Vec<String>,
    /// Output folder (default `out/<case name>_sweep`).
    #[arg(long, conflicts_with = "plan")]
    out: Option<PathBuf>,
    /// Cases run at once (default: the number of cores); each gets cores / jobs threads.
    #[arg(long, conflicts_with = "plan")]
    jobs: Option<usize>,
    /// Write the study into DIR for a Slurm cluster (case folders, plan.json, sweep.sbatch,
    /// collect.sbatch, submit.sh) without running it.
    #[arg(long, value_name = "DIR")]
    plan: Option<PathBuf>,
    /// With `--plan`: wall-time limit of each case's task (HH:MM:SS).
    #[arg(
        long,
        value_name = "HH:MM:SS",
        requires = "plan",
        default_value = "01:00:00"
    )]
    time: String,
    /// With `--plan`: cores of each case's task.
    #[arg(long, value_name = "N", requires = "plan", default_value_t = 1)]
    cpus_per_task: usize,
    /// With `--plan`: the Slurm partition (default: the cluster's).
    #[arg(long, value_name = "P", requires = "plan")]
    partition: Option<String>,
    /// Run case I of the plan in the folder given instead of a case file (`sweep --case I DIR`).
    #[arg(
        long = "case",
        value_name = "I",
        conflicts_with_all = ["set", "plan", "out", "jobs"]
    )]
    case_index: Option<usize>,
}

/// Cores of this machine.
pub(crate) fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Run `case` into `folder` on a rayon pool of `threads`, or reuse the results already there
/// for an identical case. Writes `case.ron` first (after removing a stale `summary.json`),
/// then the run writes `summary.json` and `history.csv`, then the pictures are drawn.
pub(crate) fn run_case(case: &Case, folder: &Path, threads: usize, span: &Span) -> Finished {
    if let Some(summary) = sweep::reusable(folder, case) {
        return Finished {
            summary,
            crater_history: sweep::read_crater_history(folder),
            status: Status::Reused,
        };
    }
    let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_fresh(case, folder, threads, span)
    }));
    let failed = |e: String| {
        let _ = write_atomic(&folder.join("error.txt"), e.as_bytes());
        Finished {
            summary: Value::Null,
            crater_history: Vec::new(),
            status: Status::Failed(e),
        }
    };
    match attempt {
        Ok(Ok(f)) => f,
        Ok(Err(e)) => failed(format!("{e:#}")),
        Err(_) => failed("the run panicked".into()),
    }
}

/// Make `folder` ready for a fresh run of `case`: create it, remove a stale `summary.json`
/// or `error.txt`, write `case.ron`.
pub(crate) fn prepare_folder(case: &Case, folder: &Path) -> Result<()> {
    std::fs::create_dir_all(folder)
        .with_context(|| format!("cannot create {}", folder.display()))?;
    for stale in ["summary.json", "error.txt"] {
        let p = folder.join(stale);
        if p.exists() {
            std::fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
        }
    }
    write_atomic(&folder.join("case.ron"), case.to_ron().as_bytes())?;
    Ok(())
}

fn run_fresh(case: &Case, folder: &Path, threads: usize, span: &Span) -> Result<Finished> {
    prepare_folder(case, folder)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the threads of a case")?;
    let result = pool.install(|| -> Result<_> {
        let model = ImpactRun::build(case)?;
        let _entered = span.enter();
        let mut bar = Bar::new(span);
        let (result, _) = run_impact(model, Some(folder), &mut bar)?;
        Ok(result)
    })?;
    crate::impact_cmd::draw(&result, case, folder)?;
    let summary = serde_json::to_value(&result.summary)?;
    Ok(Finished {
        summary,
        crater_history: result
            .history
            .iter()
            .map(|r| (r.time_ns, r.crater_depth_um))
            .collect(),
        status: Status::Ran,
    })
}

/// `coldspray sweep`.
pub fn run(args: SweepArgs) -> Result<()> {
    if let Some(index) = args.case_index {
        let Some(dir) = args.case.as_deref() else {
            bail!("--case {index}: give the folder of the plan (sweep --case I DIR)");
        };
        return crate::cluster_cmd::run_one(dir, index);
    }
    let resources = match &args.plan {
        Some(_) => Some(crate::cluster_cmd::Resources::new(
            &args.time,
            args.cpus_per_task,
            args.partition.as_deref(),
        )?),
        None => None,
    };
    let base = load(args.case.as_deref(), &[])?;
    let plan = planned(&base, &args.set)?;
    if let (Some(dir), Some(res)) = (&args.plan, &resources) {
        return crate::cluster_cmd::write_plan(&plan, &args.set, dir, res);
    }
    if let Some(0) = args.jobs {
        bail!("--jobs 0: need at least one case at a time");
    }
    let out = args
        .out
        .unwrap_or_else(|| Path::new("out").join(format!("{}_sweep", base.name)));
    let n = plan.cases.len();
    let jobs = args.jobs.unwrap_or_else(cores).clamp(1, n.max(1));
    let threads = (cores() / jobs).max(1);
    #[cfg(feature = "mpi")]
    {
        // Under MPI a rank runs one case at a time: on `--jobs`' share of the cores, or one.
        let per_rank = args.jobs.map_or(1, |_| threads);
        if let Some(done) = crate::mpi_sweep::sweep(&plan, &out, per_rank) {
            return done;
        }
    }
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    write_atomic(&out.join("case.ron"), plan.base.to_ron().as_bytes())?;
    info!(cases = n, jobs, threads, "sweep");

    let overall = info_span!("sweep");
    overall.pb_set_style(
        &ProgressStyle::with_template("[{elapsed_precise}] {wide_bar} {pos}/{len} cases {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    overall.pb_set_length(n as u64);
    let entered = overall.enter();
    let finished = run_all(&plan, &out, jobs, threads, &overall);
    drop(entered);
    drop(overall);

    write_outputs(&plan, &finished, &out)?;
    let failed = print_results(&plan, &finished);
    println!("sweep of {n} cases in {}", out.display());
    if failed > 0 {
        bail!("{failed} of {n} cases failed; their errors are in sweep.csv");
    }
    Ok(())
}

/// One line per case on stdout; the number of cases without results.
pub(crate) fn print_results(plan: &Plan, finished: &[Finished]) -> usize {
    for (p, f) in plan.cases.iter().zip(finished) {
        let s = &f.summary;
        match &f.status {
            Status::Failed(e) => println!("{:<48} failed: {e}", p.folder),
            Status::Missing => println!("{:<48} missing: {}", p.folder, f.status.error()),
            st => println!(
                "{:<48} crater {:>6.2} µm  {:<9}  {:>5.1} s  {}",
                p.folder,
                s["crater_depth_um"].as_f64().unwrap_or(f64::NAN),
                s["outcome"].as_str().unwrap_or("?"),
                s["wall_s"].as_f64().unwrap_or(f64::NAN),
                st.label()
            ),
        }
    }
    finished.iter().filter(|f| !f.status.has_results()).count()
}

/// The sweep of `base` over `sets`, checked to be an impact on the substrate.
pub(crate) fn planned(base: &Case, sets: &[String]) -> Result<Plan> {
    let plan = sweep::plan(base, sets)?;
    if plan.base.target != Target::Substrate {
        bail!("sweep: the case's target must be Substrate (an impact on the substrate)");
    }
    Ok(plan)
}

/// Run every case of `plan`, `jobs` at a time, each on its own pool of `threads`.
fn run_all(plan: &Plan, out: &Path, jobs: usize, threads: usize, overall: &Span) -> Vec<Finished> {
    let next = AtomicUsize::new(0);
    let done: Vec<Mutex<Option<Finished>>> = plan.cases.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(p) = plan.cases.get(i) else { break };
                    let span = progress_span_in(overall, &p.folder);
                    let f = run_case(&p.case, &out.join(&p.folder), threads, &span);
                    drop(span);
                    if let Status::Failed(e) = &f.status {
                        warn!("{} failed: {e}", p.folder);
                    }
                    overall.pb_inc(1);
                    if let Ok(mut slot) = done[i].lock() {
                        *slot = Some(f);
                    }
                }
            });
        }
    });
    done.into_iter()
        .map(|m| {
            m.into_inner().ok().flatten().unwrap_or(Finished {
                summary: Value::Null,
                crater_history: Vec::new(),
                status: Status::Failed("the case did not finish".into()),
            })
        })
        .collect()
}

/// `sweep.csv`, `sweep.json` and the two plots.
pub(crate) fn write_outputs(plan: &Plan, finished: &[Finished], out: &Path) -> Result<()> {
    write_atomic(
        &out.join("sweep.csv"),
        sweep::table_csv(plan, finished)?.as_bytes(),
    )?;
    let index = serde_json::to_string_pretty(&sweep::index_json(plan, finished))?;
    write_atomic(&out.join("sweep.json"), index.as_bytes())?;

    let xi = sweep::x_axis(plan);
    let x_key = xi.map_or("case", |i| plan.axes[i].key.as_str());
    let outcomes: Vec<String> = finished
        .iter()
        .map(|f| f.summary["outcome"].as_str().unwrap_or("").to_string())
        .collect();
    let points: Vec<Marked<'_>> = plan
        .cases
        .iter()
        .zip(finished)
        .zip(&outcomes)
        .filter(|((_, f), _)| f.status.has_results())
        .map(|((p, f), o)| Marked {
            x: xi
                .and_then(|i| p.values[i].parse().ok())
                .unwrap_or(p.index as f64),
            y: f.summary["crater_depth_um"].as_f64().unwrap_or(f64::NAN),
            category: o,
        })
        .collect();
    plots::scatter_plot(
        &out.join("sweep_crater_depth.png"),
        &format!("Final crater depth and outcome, {}", plan.base.name),
        x_key,
        "final crater depth (µm)",
        &points,
        plots::DEFAULT_SIZE,
    )?;
    let labels: Vec<String> = plan.cases.iter().map(|p| sweep::label(plan, p)).collect();
    let series: Vec<Series<'_>> = labels
        .iter()
        .zip(finished)
        .filter(|(_, f)| !f.crater_history.is_empty())
        .map(|(l, f)| Series {
            name: l,
            points: &f.crater_history,
        })
        .collect();
    plots::line_plot(
        &out.join("sweep_crater_history.png"),
        &format!("Crater depth against time, {}", plan.base.name),
        "time (ns)",
        "crater depth below the original surface (µm)",
        &series,
        plots::DEFAULT_SIZE,
    )?;
    Ok(())
}
