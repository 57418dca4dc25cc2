//! What every running command shares: the progress bar on a tracing span, and Ctrl-C (the
//! first asks the run to stop at the end of its step, after a checkpoint and its outputs;
//! the second leaves at once).

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use coldspray::{Progress, ProgressInfo};
use indicatif::ProgressStyle;
use tracing::{Span, info_span};
use tracing_indicatif::span_ext::IndicatifSpanExt;

/// Set by Ctrl-C: the running loop stops at the end of its step.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The error of a run that ended early: a run stopped by Ctrl-C says where its checkpoint
/// and outputs are and how to continue; any other error passes through.
pub fn stopped(e: coldspray::DriverError, out: &Path) -> anyhow::Error {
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

/// The error of a run that takes no checkpoints and ended early: stopped by Ctrl-C, it says
/// where the outputs so far are; any other error passes through.
pub fn stopped_without_checkpoint(e: coldspray::DriverError, out: &Path) -> anyhow::Error {
    if let coldspray::DriverError::Stopped { time_ns } = e {
        println!(
            "stopped at t = {time_ns:.3} ns; the outputs so far are in {} (this model takes no checkpoints)",
            out.display()
        );
        anyhow::anyhow!("stopped by Ctrl-C before the end time")
    } else {
        e.into()
    }
}

/// On the first Ctrl-C ask the run to stop (it writes a checkpoint and its outputs); on a
/// second one, leave at once.
pub fn catch_ctrl_c() {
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
pub struct Bar {
    span: Span,
    last: std::time::Instant,
}

impl Bar {
    /// A bar drawing on `span`.
    pub fn new(span: &Span) -> Bar {
        Bar {
            span: span.clone(),
            last: std::time::Instant::now(),
        }
    }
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
pub fn progress_span() -> Span {
    styled(info_span!("run"))
}

/// A run's progress bar under `parent` (one case of a study), labelled `name`.
pub fn progress_span_in(parent: &Span, name: &str) -> Span {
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

/// Run `f` with a progress bar on a fresh run span, entered while `f` runs.
pub fn with_bar<T>(f: impl FnOnce(&mut Bar) -> T) -> T {
    let span = progress_span();
    let entered = span.enter();
    let mut bar = Bar::new(&span);
    let result = f(&mut bar);
    drop(entered);
    drop(span);
    result
}
