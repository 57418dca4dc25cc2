//! `coldspray run` of a body on a rigid wall: a Lagrangian body (continued from a
//! checkpoint too) or a rod modelled as Eulerian material.

use std::path::Path;

use anyhow::Result;
use coldspray::Model;
use coldspray::case::Case;
use coldspray::run::{RodLoopState, run_model_with};

use crate::progress::{self, with_bar};
use crate::results;

/// Run (or continue, from `resume`) a body on a rigid wall into `out`.
pub fn continue_rod(
    model: Model,
    out: &Path,
    every: Option<f64>,
    resume: Option<RodLoopState>,
) -> Result<()> {
    progress::catch_ctrl_c();
    let result = with_bar(|bar| run_model_with(model, Some(out), bar, every, resume));
    let (summary, _) = result.map_err(|e| progress::stopped(e, out))?;
    results::print_run(&summary, out)
}

/// `coldspray run` of a rod modelled as Eulerian material.
pub fn euler_rod(case: &Case, out: &Path) -> Result<()> {
    progress::catch_ctrl_c();
    let s = with_bar(|bar| coldspray::euler_rod::run_euler_rod(case, Some(out), bar))
        .map_err(|e| progress::stopped_without_checkpoint(e, out))?;
    results::print_run(&s, out)
}
