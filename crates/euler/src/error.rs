//! Errors of the Eulerian solver: each variant names the cell or field at fault.

use thiserror::Error;

/// Why the Eulerian solver refused a request or stopped a step.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum EulerError {
    /// A setting outside its allowed range.
    #[error("setting {field} = {value} is outside its allowed range {allowed}")]
    InvalidSetting {
        /// Name of the setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// No real material, or more than the solver holds.
    #[error("the solver needs between 1 and {max} real materials, got {count}")]
    MaterialCount {
        /// Materials given.
        count: usize,
        /// Largest number supported.
        max: usize,
    },
    /// A material index that does not exist.
    #[error("material index {index} is out of range (the solver holds {count} materials)")]
    UnknownMaterial {
        /// The index asked for.
        index: usize,
        /// Materials held.
        count: usize,
    },
    /// A material property the solver cannot use (non-positive density or modulus).
    #[error("material {material}: {field} = {value} must be positive and finite")]
    InvalidMaterial {
        /// Material index.
        material: usize,
        /// Property name.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A time step that is not positive and finite.
    #[error("time step {dt} s must be positive and finite")]
    InvalidTimeStep {
        /// The step given (s).
        dt: f64,
    },
    /// `lagrangian_phase` was called twice without a `remap` in between, or `remap` without a Lagrangian phase.
    #[error("phase order violated: {0}")]
    PhaseOrder(&'static str),
    /// A cell was turned inside out by the step (`1 + dt div v <= 0`): retry with a smaller step.
    #[error("cell {cell} inverted (1 + dt div v = {jacobian}); retry with a smaller step")]
    InvertedCell {
        /// Cell index.
        cell: usize,
        /// `1 + dt div v`.
        jacobian: f64,
    },
    /// A non-finite value appeared in a cell.
    #[error("non-finite {field} in cell {cell}, material {material}")]
    NonFinite {
        /// Cell index.
        cell: usize,
        /// Material index.
        material: usize,
        /// Field name.
        field: &'static str,
    },
    /// A material density that is not positive after the Lagrangian phase.
    #[error("density {density} kg/m³ of material {material} in cell {cell} is not positive")]
    NonPositiveDensity {
        /// Cell index.
        cell: usize,
        /// Material index.
        material: usize,
        /// The density (kg/m³).
        density: f64,
    },
    /// A buffer of the wrong length was passed in.
    #[error("{what} has length {got}, expected {expected}")]
    Length {
        /// Buffer name.
        what: &'static str,
        /// Length given.
        got: usize,
        /// Length expected.
        expected: usize,
    },
    /// A snapshot does not fit the solver it is restored into (another grid or materials).
    #[error("snapshot {what} has {got} entries, the solver has {expected}")]
    SnapshotSize {
        /// Which array.
        what: &'static str,
        /// Entries in the snapshot.
        got: usize,
        /// Entries the solver has.
        expected: usize,
    },
}
