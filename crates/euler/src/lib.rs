//! The Eulerian multi-material substrate solver of coldspray: material flows through a
//! fixed rectilinear grid, so the polymer can deform without limit.
//!
//! Each step is a Lagrangian phase on the grid ([`lagrangian_phase`]) followed by a
//! remap back to it ([`cell_remap`], [`momentum_remap`]): directionally split,
//! second-order van Leer advection ([`van_leer`]), material volumes moved with Youngs'
//! PLIC interface reconstruction ([`youngs_plic`]) and momentum remapped on the
//! staggered grid (D. J. Benson, "Computational methods in Lagrangian and Eulerian
//! hydrocodes", CMAME 99 (1992) 235–394). Velocities live at the nodes, the state of
//! each material at the cell centres; void is the part of a cell no material fills.
//!
//! ```
//! use coldspray_euler::{Boundaries, Boundary, EulerSettings, EulerSolver, InitialState};
//! # fn peek() -> coldspray_material::Material { coldspray_euler::testing::peek() }
//! let grid = coldspray_mesh::RectilinearGrid::uniform([8, 8, 8], [0.0; 3], [1e-3; 3]);
//! let bc = Boundaries::all(Boundary::Symmetry).with(2, 1, Boundary::Outflow);
//! let mut euler = EulerSolver::new(grid, vec![peek()], bc, EulerSettings::default()).unwrap();
//! euler
//!     .fill(0, |x| x[2] < 0.6e-3, 2, InitialState { velocity: [0.0; 3], temperature: 298.15 })
//!     .unwrap();
//! let dt = euler.stable_time_step().dt;
//! // A coupling would add its forces here: euler.external_forces_mut()[n] = [fx, fy, fz];
//! euler.lagrangian_phase(dt).unwrap();
//! euler.remap().unwrap();
//! assert!(euler.surface_height(0, 0).unwrap() > 0.5e-3);
//! ```

#![warn(missing_docs)]
// Numerical kernels index several parallel arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

pub mod boundary;
pub mod cell_remap;
pub mod diagnostics;
#[cfg(test)]
mod equivalence;
pub mod error;
mod geometry;
pub mod lagrangian_phase;
mod mixture;
mod model;
pub mod momentum_remap;
mod par;
mod pure_rows;
mod quiet;
pub mod remap;
pub mod rz;
mod scratch;
pub mod settings;
pub mod snapshot;
pub mod solver;
pub mod state;
mod step;
mod sweep;
pub mod tensile_failure;
pub mod testing;
pub mod van_leer;
mod vector;
pub mod youngs_plic;

pub use boundary::{Boundaries, Boundary};
pub use diagnostics::Conservation;
pub use error::EulerError;
pub use settings::EulerSettings;
pub use snapshot::EulerSnapshot;
pub use solver::{CouplingParts, EulerSolver, InitialState, MaterialTemperatures, StableStep};
pub use state::{CellState, MAX_MATERIALS, MaterialFields, NodeState};
