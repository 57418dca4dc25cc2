//! The axisymmetric (r–z) Lagrangian solid: 4-node ring elements with one-point integration
//! (the volume-weighted form of Benson 1992, §2.4), the uniform in-plane strain rate of
//! Flanagan & Belytschko (1981) with the hoop rate `v_r / r` at the element centre,
//! Flanagan–Belytschko hourglass control, the 3D solid's objective stress rate (rotation in
//! the r–z plane), bulk viscosity, radial return and adiabatic heating, row-sum lumped ring
//! masses, `v_r = 0` on the axis and the rigid wall `z = const`.
//!
//! ```
//! use coldspray_lagrange::{RigidWall, SolverSettings, rz::RzSolid};
//! use coldspray_mesh::rod_section;
//!
//! // A copper rod at 100 m/s onto a wall, 8 µs.
//! let mesh = rod_section(1e-3, 6e-3, 0.5e-3)?;
//! let copper = coldspray_material::library::get("copper").unwrap();
//! let mut rod = RzSolid::new(&mesh, copper, SolverSettings::default())?;
//! rod.set_velocity([0.0, -100.0]);
//! rod.set_rigid_wall(Some(RigidWall::new([0.0; 3], [0.0, 0.0, 1.0])?))?;
//! while rod.time() < 8e-6 {
//!     let estimate = rod.compute_forces()?;
//!     rod.advance(0.8 * estimate.dt)?;
//! }
//! assert!(rod.energies().plastic_work > 0.0 && rod.energies().error < 0.01);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod element;
pub mod quad4;
pub mod solid;

pub use solid::{RzComponent, RzSolid, RzSolidState};
