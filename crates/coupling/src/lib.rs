//! Coupling of a Lagrangian body with Eulerian material: penalty forces between the
//! body's outer surface and the material on a fixed rectilinear grid, with Coulomb
//! friction, exact momentum exchange and energy bookkeeping.
//!
//! The crate knows neither solver: it reads surface positions and velocities and the
//! grid's velocities and volume fractions through plain slices ([`LagrangeSide`],
//! [`EulerSide`]) and writes nodal forces, so either side can be swapped.

// Small fixed-size index loops over corners and axes read as the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod leakage;
pub mod locate;
pub mod penalty;
pub mod rz_leakage;
pub mod rz_locate;
pub mod rz_penalty;
mod tally;

pub use leakage::{Leakage, material_volume_inside};
pub use locate::{CellLocation, interpolate_cell_field, interpolate_cells};
pub use penalty::{
    CellValues, CouplingEnergies, CouplingError, CouplingSettings, CouplingState, CouplingStep,
    EulerSide, LagrangeSide, PenaltyCoupling, PointState, PointView, Window,
};
pub use rz_leakage::{rz_cell_overlaps, rz_material_volume_inside};
pub use rz_locate::{RzCellLocation, interpolate_rz_cells};
pub use rz_penalty::{
    RzCouplingState, RzEulerSide, RzLagrangeSide, RzPenaltyCoupling, RzPointState, RzPointView,
    orient_outline,
};
