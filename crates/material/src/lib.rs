//! Constitutive laws of coldspray: Johnson–Cook hardening (plain and bilinear in
//! rate), J2 radial return, equations of state, temperature-dependent heat
//! capacity, tensile failure by a pressure cut-off, and the paper's material library
//! (Table 1: copper and PEEK).
//!
//! The crate stands alone: embed it to evaluate a flow stress, run a return
//! mapping, or drop a user's own [`Hardening`] law into any solver of coldspray.

mod checks;
pub mod eos;
pub mod error;
pub mod floor;
pub mod flow;
pub mod hardening;
pub mod johnson_cook;
pub mod library;
pub mod material;
pub mod material_file;
pub mod radial_return;
mod return_iteration;
pub mod return_lanes;
pub mod specific_heat;
pub mod tensile_failure;
pub mod tensor;

pub use eos::Eos;
pub use error::MaterialError;
pub use floor::FlowFloor;
pub use flow::{FlowCache, FlowStress, HardeningInput};
pub use hardening::Hardening;
pub use johnson_cook::{BilinearRateJohnsonCook, HardeningLaw, JohnsonCook, RateRegime};
pub use material::Material;
pub use material_file::MaterialFile;
pub use radial_return::{ReturnMapping, ReturnSettings, radial_return, radial_return_warm};
pub use return_lanes::{ReturnLanes, TrialLanes};
pub use specific_heat::{HeatCapacityTable, SpecificHeat};
pub use tensile_failure::TensileFailure;
pub use tensor::SymTensor;

/// Kelvin at 0 °C.
pub const ZERO_CELSIUS_K: f64 = 273.15;
