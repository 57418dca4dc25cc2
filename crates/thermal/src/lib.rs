//! Heat conduction kernels of coldspray: explicit conduction in a Lagrangian hexahedral body
//! and on the Eulerian grid, the heat at the contact of the two (pairing of coupling points
//! with cells, friction heat split, exchange through a gap conductance), heat in mixed cells,
//! implicit (backward Euler, sparse Cholesky) conduction for the cooling after the impact,
//! and melt bookkeeping (per cell, and followed over a run).
//!
//! Every kernel stores heat as enthalpy (`H = M h(T)`, `h = ∫ c_p dT`) so that a
//! temperature-dependent heat capacity conserves energy exactly; every explicit kernel returns
//! its own stable time step; explicit steps never allocate and give the same bits on any
//! number of threads. SI units throughout (m, kg, s, J, W, K).

// Index loops mirror the equations (K_ab, cells i, j) in the kernels and tests.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

mod cell_kernel;
pub mod contact_heat;
pub mod error;
pub mod gap_conductance;
pub mod grid_conduction;
pub mod hex_conduction;
pub mod implicit;
pub mod melt;
pub mod melt_watch;
pub mod mixed_cells;
mod nodal_kernel;
pub mod properties;
pub mod quad_conduction;
pub mod rz_conduction;
pub mod rz_melt;

#[cfg(test)]
mod rz_test_support;
#[cfg(test)]
mod test_support;

pub use contact_heat::{
    BodySide, CellSide, ContactHeat, ContactPairs, ContactRule, ContactTotals, PairState,
    RzBodySide, RzContactPairs,
};
pub use error::{Result, ThermalError};
pub use gap_conductance::{
    GapConductance, GapIntegration, GapPair, effusivity_fraction, split_friction_heat,
};
pub use grid_conduction::{
    FaceCondition, GridBoundary, GridConduction, GridConductionSettings, GridFace, GridStepReport,
    MaterialField,
};
pub use hex_conduction::{HexConduction, HexStepReport};
pub use implicit::{
    ImplicitGridConduction, ImplicitHexConduction, ImplicitQuadConduction, ImplicitReport,
    ImplicitRzGridConduction, ImplicitSettings, JacobianUpdate,
};
pub use melt::{
    MeltProfile, TimeAbove, grid_volume_above, max_temperature, melt_profile, volume_above,
};
pub use melt_watch::{MeltState, MeltWatch};
pub use mixed_cells::{
    CellMaterial, CellMaterialMut, MixtureChange, heat_mixed_cells, mixture_temperature_into,
};
pub use properties::{MAX_MATERIALS, ThermalMaterial};
pub use quad_conduction::{QuadConduction, QuadStepReport};
pub use rz_conduction::{RzBoundary, RzFace, RzGridConduction};
pub use rz_melt::{RzLine, rz_grid_volume_above, rz_melt_profile};
