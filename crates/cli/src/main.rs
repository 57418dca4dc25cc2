//! The `coldspray` command: runs cases, studies and look-ups of the coupled
//! Eulerian–Lagrangian cold-spray model.

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

// The commands; each depends only on the shared modules below, never on another command.
mod collect_cmd;
mod material_cmd;
mod report_cmd;
mod run_cmd;
mod sweep_cmd;
mod vint_cmd;

// What the commands share.
mod case_input;
mod cluster;
mod folders;
#[cfg(feature = "mpi")]
mod mpi_sweep;
mod pictures;
mod plots;
mod progress;
mod report;
mod results;
mod study;
mod sweep;
mod vint;

/// Simulate a cold-sprayed metal particle hitting a polymer substrate (coupled Eulerian–Lagrangian FE).
#[derive(Parser, Debug)]
#[command(name = "coldspray", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Look up the material library: list, show, flow-stress curves.
    Material(material_cmd::MaterialArgs),
    /// Run a case (default: the paper's baseline impact) and write results to a folder.
    Run(run_cmd::RunArgs),
    /// Print a complete, commented example case.
    Example(run_cmd::ExampleArgs),
    /// Validate a case and print the model it would build.
    Check(run_cmd::CheckArgs),
    /// Run a parameter study: the product of `--set KEY=V1,V2,...` lists, in parallel.
    Sweep(sweep_cmd::SweepArgs),
    /// Find the minimum interlocking velocity V_int by bisection on the outcome.
    Vint(vint_cmd::VintArgs),
    /// Collect a planned study (`sweep --plan`): table, plots and report of the finished cases.
    Collect(collect_cmd::CollectArgs),
    /// Write a self-contained HTML report of a run, sweep or vint folder.
    Report(report_cmd::ReportArgs),
}

/// Logs through `tracing` (filter from `RUST_LOG`, default `info`), written through the
/// progress bars' writer so that bars and log lines do not tear.
fn init_logging() {
    use tracing_subscriber::layer::SubscriberExt as _;
    use tracing_subscriber::util::SubscriberInitExt as _;
    let bars = tracing_indicatif::IndicatifLayer::new();
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::registry()
        .with(filter)
        .with(
            tracing_subscriber::fmt::layer()
                .with_writer(bars.get_stderr_writer())
                .with_target(false),
        )
        .with(bars)
        .try_init();
}

/// The version line: the crate version and the instruction set the vector kernels chose
/// on this processor at run time.
fn version() -> &'static str {
    let v = format!(
        "{} (kernels: {})",
        env!("CARGO_PKG_VERSION"),
        coldspray_simd::kernels()
    );
    v.leak()
}

fn main() -> std::process::ExitCode {
    let matches = Cli::command().version(version()).get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    init_logging();
    let result = match cli.command {
        Command::Material(args) => material_cmd::run(args),
        Command::Run(args) => run_cmd::run(args),
        Command::Example(args) => run_cmd::example(args),
        Command::Check(args) => run_cmd::check(args),
        Command::Sweep(args) => sweep_cmd::run(args),
        Command::Vint(args) => vint_cmd::run(args),
        Command::Report(args) => report_cmd::run(args),
        Command::Collect(args) => collect_cmd::collect(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            std::process::ExitCode::from(2)
        }
    }
}

/// The error and its causes in one line, each cause once: a cause whose text the message
/// already holds (an error that prints its source) is not repeated.
fn message(e: &anyhow::Error) -> String {
    let mut m = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !m.contains(&c) {
            m.push_str(": ");
            m.push_str(&c);
        }
    }
    m
}

#[cfg(test)]
mod message_tests {
    use super::message;
    use anyhow::Context;

    #[test]
    fn a_cause_the_message_prints_already_is_not_repeated() {
        let mesh = coldspray::mesh::MeshError::NonPositive {
            field: "particle.radius",
            value: 0.0,
        };
        let e = anyhow::Error::from(coldspray::DriverError::from(mesh));
        assert_eq!(
            message(&e),
            "mesh: particle.radius must be positive and finite, got 0"
        );
        // A context that does not print its cause still gets it.
        let io: Result<(), std::io::Error> = Err(std::io::Error::other("disk full"));
        let e = io.context("cannot write out/summary.json").unwrap_err();
        assert_eq!(message(&e), "cannot write out/summary.json: disk full");
    }
}
