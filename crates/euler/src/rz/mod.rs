//! The axisymmetric r–z counterpart of the Eulerian solver: the same multi-material
//! Lagrange + remap scheme (D. J. Benson, CMAME 99 (1992) 235–394) on the fixed r–z grid
//! [`coldspray_mesh::RzGrid`], for bodies of revolution about the axis `r = 0`.
//!
//! - State: velocities `[v_r, v_z]` at the nodes, each material's state at the cell
//!   centres ([`RzCellState`]: volume fraction, density, internal energy, equivalent plastic
//!   strain, temperature, the deviatoric stress `[s_rr, s_zz, s_θθ, s_rz]` with its hoop
//!   component); void is the part of a cell no material fills. Volumes, masses, momenta,
//!   forces and energies are those of the whole body of revolution (the full 2π).
//! - Lagrangian phase ([`lagrangian`]): the volume-weighted axisymmetric cell, nodal forces
//!   as the virtual power of the cell stress with the hoop term, the viscous hourglass
//!   control and the bulk viscosity of the 3D cell, lumped ring-weighted nodal masses.
//! - Remap ([`remap`]): directionally split (r then z, then z then r), fluxes through the
//!   faces' swept ring volumes, van Leer slopes, volume fractions moved with Youngs' PLIC
//!   in r–z ([`plic`]: the line cutting the cell's ring volume fraction), the staggered
//!   momentum remap of both velocity components with the ring-weighted node masses.
//! - Boundaries ([`RzBoundaries`]): the axis (`v_r = 0`, a face of zero area), and on the
//!   outer radius, the bottom and the top the conditions of [`crate::Boundary`].
//!
//! ```
//! use coldspray_euler::rz::{RzBoundaries, RzEulerSolver, RzInitialState};
//! use coldspray_euler::{Boundary, EulerSettings};
//! let grid = coldspray_mesh::RzGrid::uniform([8, 8], 4e-3, [-4e-3, 4e-3]);
//! let bc = RzBoundaries::all(Boundary::Symmetry).with_top(Boundary::Outflow);
//! let peek = coldspray_euler::testing::peek();
//! let mut euler = RzEulerSolver::new(grid, vec![peek], bc, EulerSettings::default()).unwrap();
//! let init = RzInitialState { velocity: [0.0, 0.0], temperature: 298.15 };
//! euler.fill(0, |x| x[1] < 0.0, 2, init).unwrap();
//! let dt = euler.stable_time_step().dt;
//! euler.step(dt).unwrap();
//! assert!((euler.surface_height(0).unwrap()).abs() < 1e-6);
//! ```

mod boundary;
mod diagnostics;
mod failure;
pub mod lagrangian;
pub mod plic;
pub mod remap;
mod snapshot;
mod solver;
mod state;

pub use boundary::RzBoundaries;
pub use diagnostics::RzConservation;
pub use lagrangian::{hourglass_coefficient, ring_weights, swept_axial, swept_radial};
pub use plic::RingLine;
pub use snapshot::RzSnapshot;
pub use solver::{RzEulerSolver, RzInitialState};
pub use state::{RZ_SPECIFIC, RzCellState, RzMaterialFields, RzNodeState};
