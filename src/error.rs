//! Errors of the driver.

use std::path::PathBuf;

use thiserror::Error;

use crate::case::CaseError;

/// Why a run could not be set up, finished or written.
#[derive(Debug, Error)]
pub enum DriverError {
    /// The case is invalid.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// The material could not be found or read.
    #[error("particle.material: {0}")]
    Material(#[from] coldspray_material::MaterialError),
    /// The mesh could not be built.
    #[error("mesh: {0}")]
    Mesh(#[from] coldspray_mesh::MeshError),
    /// The solver could not be set up.
    #[error("solver setup: {0}")]
    Setup(coldspray_lagrange::LagrangeError),
    /// The solver failed during the run.
    #[error("step {cycle} at t = {time_ns:.3} ns: {source}")]
    Step {
        /// Step at which it failed.
        cycle: u64,
        /// Simulated time (ns).
        time_ns: f64,
        /// What went wrong, with the element.
        source: coldspray_lagrange::LagrangeError,
    },
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's reason.
        source: std::io::Error,
    },
    /// A ParaView file could not be written.
    #[error(transparent)]
    Vtk(#[from] coldspray_mesh::VtkError),
    /// The coupled impact model could not be set up.
    #[error("model setup: {0}")]
    ImpactSetup(crate::impact::ImpactError),
    /// The coupled impact model failed during the run.
    #[error("step {cycle} at t = {time_ns:.3} ns: {source}")]
    ImpactStep {
        /// Step at which it failed.
        cycle: u64,
        /// Simulated time (ns).
        time_ns: f64,
        /// What went wrong and where.
        source: crate::impact::ImpactError,
    },
    /// Building the axisymmetric (r–z) impact model failed.
    #[error("model setup: {0}")]
    RzModel(Box<crate::rz_impact::RzImpactError>),
    /// A step of the axisymmetric (r–z) impact model failed.
    #[error("step {cycle} at t = {time_ns:.3} ns: {source}")]
    RzStep {
        /// Step at which it failed.
        cycle: u64,
        /// Simulated time (ns).
        time_ns: f64,
        /// What went wrong and where.
        source: Box<crate::rz_impact::RzImpactError>,
    },
    /// A model was asked to run a case with another kind of target.
    #[error("target: this model needs target {expected}")]
    TargetKind {
        /// The target the model needs.
        expected: &'static str,
    },
    /// The substrate grid could not be set up or measured.
    #[error("substrate: {0}")]
    Substrate(#[from] coldspray_euler::EulerError),
    /// The material of one field could not be found or read.
    #[error("{field} = {name:?}: {reason}{hint}")]
    MaterialOf {
        /// The case field (`substrate.material`).
        field: &'static str,
        /// The name or path given.
        name: String,
        /// Why it could not be loaded.
        reason: Box<coldspray_material::MaterialError>,
        /// More to say (a path that does not exist), or empty.
        hint: &'static str,
    },
    /// A run-time guard stopped the run (the last state was written for inspection).
    #[error("step {cycle} at t = {time_ns:.3} ns: {cause}")]
    Guard {
        /// Step at which it stopped.
        cycle: u64,
        /// Simulated time (ns).
        time_ns: f64,
        /// What the guard saw, and where.
        cause: Guard,
    },
    /// A checkpoint could not be written, read or used.
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The run was stopped by the caller.
    #[error("stopped at t = {time_ns:.3} ns")]
    Stopped {
        /// Simulated time (ns).
        time_ns: f64,
    },
}

/// What a run-time guard of the time loop saw.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum Guard {
    /// A position, velocity or energy is NaN or infinite.
    #[error("{what} of {place} is not finite")]
    NonFinite {
        /// The quantity.
        what: &'static str,
        /// Where (`particle node 12`, `substrate node 4031`, `the model`).
        place: String,
    },
    /// The time step fell below the allowed fraction of the first one.
    #[error(
        "the time step fell to {dt:.3e} s, below solver.min_dt_fraction = {fraction} of the first step {first:.3e} s; the smallest stable step is at {place}"
    )]
    TimeStepCollapse {
        /// The step taken (s).
        dt: f64,
        /// The first step of the run (s).
        first: f64,
        /// `solver.min_dt_fraction`.
        fraction: f64,
        /// The element or cell that limits the step.
        place: String,
    },
    /// The energy balance error passed the allowed limit at an output time.
    #[error("the energy balance error {error:.3e} exceeds solver.max_energy_error = {limit}")]
    EnergyBalance {
        /// The relative error (–).
        error: f64,
        /// `solver.max_energy_error`.
        limit: f64,
    },
}
