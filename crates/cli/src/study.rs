//! The study runner every study shares (`sweep`, its cluster and MPI forms, `vint`,
//! `collect`): one case run into its folder or reused from it, what a case folder holds,
//! the line of each case on the terminal and the study's table, index and plots.

use std::path::Path;

use anyhow::{Context, Result, bail};
use coldspray::case::{Case, Target};
use coldspray::impact_run::{ImpactRun, run_impact};
use coldspray::output::write_atomic;
use coldspray::rz_impact_run::{RzImpactRun, run_rz_impact};
use serde_json::Value;
use tracing::Span;

use crate::folders;
use crate::pictures;
use crate::plots::{self, Marked, Series};
use crate::progress::Bar;
use crate::sweep::{self, Finished, Plan, Status};

/// Cores of this machine.
pub fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Run `case` into `folder` on a rayon pool of `threads`, or reuse the results already there
/// for an identical case. Writes `case.ron` first (after removing a stale `summary.json`),
/// then the run writes `summary.json` and `history.csv`, then the pictures are drawn.
pub fn run_case(case: &Case, folder: &Path, threads: usize, span: &Span) -> Finished {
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

fn run_fresh(case: &Case, folder: &Path, threads: usize, span: &Span) -> Result<Finished> {
    folders::prepare_for_run(case, folder)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the threads of a case")?;
    let (summary, history) = pool.install(|| -> Result<_> {
        let _entered = span.enter();
        let mut bar = Bar::new(span);
        if case.mesh.symmetry.is_axisymmetric() {
            let model = RzImpactRun::build(case)?;
            let (result, _) = run_rz_impact(model, Some(folder), &mut bar)?;
            pictures::draw_rz(&result, case, folder)?;
            return Ok((serde_json::to_value(&result.summary)?, result.history));
        }
        let model = ImpactRun::build(case)?;
        let (result, _) = run_impact(model, Some(folder), &mut bar)?;
        pictures::draw(&result, case, folder)?;
        Ok((serde_json::to_value(&result.summary)?, result.history))
    })?;
    Ok(Finished {
        summary,
        crater_history: history
            .iter()
            .map(|r| (r.time_ns, r.crater_depth_um))
            .collect(),
        status: Status::Ran,
    })
}

/// One line per case on stdout; the number of cases without results.
pub fn print_results(plan: &Plan, finished: &[Finished]) -> usize {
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
pub fn planned(base: &Case, sets: &[String]) -> Result<Plan> {
    let plan = sweep::plan(base, sets)?;
    if plan.base.target != Target::Substrate {
        bail!("sweep: the case's target must be Substrate (an impact on the substrate)");
    }
    Ok(plan)
}

/// A case with no results yet.
pub fn missing() -> Finished {
    Finished {
        summary: Value::Null,
        crater_history: Vec::new(),
        status: Status::Missing,
    }
}

/// What the folder of `case` holds: results written for it, an error, or nothing yet.
pub fn collected(folder: &Path, case: &Case) -> Finished {
    if let Some(summary) = sweep::reusable(folder, case) {
        if summary["status"] == "failed" {
            let e = summary["error"].as_str().unwrap_or("summary status failed");
            return Finished {
                status: Status::Failed(e.to_string()),
                ..missing()
            };
        }
        return Finished {
            summary,
            crater_history: sweep::read_crater_history(folder),
            status: Status::Ran,
        };
    }
    match std::fs::read_to_string(folder.join("error.txt")) {
        Ok(e) => Finished {
            status: Status::Failed(e.trim().to_string()),
            ..missing()
        },
        Err(_) => missing(),
    }
}

/// `sweep.csv`, `sweep.json` and the two plots.
pub fn write_outputs(plan: &Plan, finished: &[Finished], out: &Path) -> Result<()> {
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
