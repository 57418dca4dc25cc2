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
pub mod checkpoint_file;
pub mod error;
pub mod euler_rod;
mod frames;
pub mod heat;
mod heat_book;
pub mod impact;
mod impact_loop;
pub mod impact_run;
pub mod impact_setup;
pub mod impact_summary;
mod materials;
pub mod output;
pub mod progress;
pub mod run;
pub mod run_state;
pub mod rz_heat;
pub mod rz_impact;
pub mod rz_impact_run;
mod rz_section;
pub mod section;
mod subcycle;
pub mod time_loop;

pub use case::{Case, CaseError};
pub use error::{DriverError, Guard};
pub use impact_run::{
    ImpactResult, ImpactRun, ImpactSummary, LoopState, Outcome, RunOptions, RunStatus, run_impact,
    run_impact_with,
};
pub use progress::{Progress, ProgressInfo, Silent};
pub use run::{Model, ModelInfo, Summary, run, run_model};
pub use rz_impact_run::{RzImpactRun, RzImpactSummary, run_rz_impact};
pub use time_loop::Simulation;
