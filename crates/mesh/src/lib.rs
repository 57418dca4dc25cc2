//! Meshes of coldspray: hexahedral meshes of the Lagrangian bodies, rectilinear grids of
//! the Eulerian substrate (3D, and r–z for the axisymmetric model), node sets and
//! surfaces, and VTK XML output, and the scaling of the hexahedron's hourglass control
//! that both solvers share ([`hourglass`]). Nothing here knows about materials. The
//! small pieces every crate shares live here too: the reference table of the hexahedron
//! ([`HEX_NATURAL`], [`HEX_FACES`]), the `[f64; 3]` operations ([`vec3`]) and the atomic
//! file write ([`io`]).
//!
//! ```
//! use coldspray_mesh::{Field, GridSpec, NamedField, Symmetry, sphere, write_vtu};
//!
//! // Quarter particle of 20 µm diameter at 50 elements per diameter, and its substrate grid.
//! let particle = sphere(10e-6, 0.4e-6, Symmetry::Quarter)?;
//! assert!(particle.scaled_jacobian_min() > 0.7);
//! let coupling_surface = particle.outer_surface(Symmetry::Quarter);
//! assert!(!coupling_surface.is_empty());
//! let grid = GridSpec::paper(20e-6, 50.0).build()?;
//! assert_eq!(grid.x[0], 0.0);
//!
//! let dir = std::env::temp_dir().join(format!("coldspray-mesh-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let volume = particle.element_volumes();
//! write_vtu(
//!     &dir.join("coldspray-mesh-doc.vtu"),
//!     &particle.nodes,
//!     &particle.elements,
//!     &[],
//!     &[NamedField { name: "volume", field: Field::Scalar(&volume) }],
//! )?;
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod cylinder;
pub mod error;
pub mod graded_grid;
pub mod grid;
pub mod hex_mesh;
pub mod hourglass;
pub mod io;
pub mod quad_mesh;
mod restrict;
pub mod rz_grid;
pub mod sphere;
pub mod symmetry;
pub mod vec3;
pub mod vtk;
pub mod vtk_quad;

pub use cylinder::cylinder;
pub use error::MeshError;
pub use graded_grid::GridSpec;
pub use grid::RectilinearGrid;
pub use hex_mesh::{HEX_FACES, HEX_NATURAL, HexMesh};
pub use quad_mesh::{QuadMesh, half_disk, rod_section};
pub use rz_grid::RzGrid;
pub use sphere::sphere;
pub use symmetry::Symmetry;
pub use vtk::{Field, NamedField, PvdEntry, VtkError, write_pvd, write_vtr, write_vtu};
pub use vtk_quad::write_vtu_quads;

#[cfg(test)]
mod test_util;
