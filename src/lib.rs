//! coldspray: the driver of the coupled Eulerian–Lagrangian model of a cold-sprayed
//! particle hitting a polymer substrate. It assembles the physics crates into a
//! model from a case file and runs the time loop; it owns nothing physical itself.
//!
//! The physics crates are re-exported so that a program needs only this one.

pub use coldspray_coupling as coupling;
pub use coldspray_euler as euler;
pub use coldspray_lagrange as lagrange;
pub use coldspray_material as material;
pub use coldspray_mesh as mesh;
pub use coldspray_thermal as thermal;

pub mod case;
pub mod checkpoint;
pub mod error;
pub mod euler_rod;
mod frames;
pub mod heat;
pub mod impact;
pub mod impact_run;
pub mod output;
pub mod run;

pub use case::{Case, CaseError};
pub use error::{DriverError, Guard};
pub use impact_run::{
    ImpactResult, ImpactRun, ImpactSummary, LoopState, Outcome, RunOptions, RunStatus, run_impact,
    run_impact_with,
};
pub use run::{Model, ModelInfo, Progress, ProgressInfo, Silent, Summary, run, run_model};
