//! coldspray-lagrange: an explicit Lagrangian solid of 8-node hexahedra for the particle
//! (or any Lagrangian body).
//!
//! One-point integration with the uniform-strain gradient and orthogonal hourglass control of
//! Flanagan & Belytschko (1981), an objective stress rate (Jaumann or Green–Naghdi), J2
//! plasticity through [`coldspray_material::radial_return()`], pressure from the material's
//! equation of state, linear + quadratic bulk viscosity, lumped mass, central differences
//! with velocities at half steps, symmetry planes, adiabatic heating and a rigid wall.
//! Reference for the explicit machinery: D. J. Benson, CMAME 99 (1992) 235–394.
//!
//! The step is split so that a coupling can act between the force pass and the update:
//! [`Solid::compute_forces`], [`Solid::external_forces_mut`], [`Solid::advance`].

// Index loops mirror the tensor notation of the kernels; `!(x > 0.0)` deliberately rejects NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod bulk_viscosity;
pub mod element;
mod element_lanes;
pub mod energy;
pub mod error;
pub mod hex8;
pub mod hourglass;
mod node_update;
pub mod rigid_wall;
pub mod rz;
pub mod settings;
pub mod solid;
pub mod stress_rate;
#[cfg(test)]
mod testing;

pub use element::ElementEnergy;
pub use energy::Energies;
pub use error::LagrangeError;
pub use rigid_wall::RigidWall;
pub use rz::{RzComponent, RzSolid};
pub use settings::{BulkViscosity, Hourglass, HourglassForm, SolverSettings, StressRate};
pub use solid::{Axis, Solid, SolidState, StepEstimate};
