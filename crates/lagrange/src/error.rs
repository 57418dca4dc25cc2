//! Errors of the Lagrangian solver: each carries the element, node or value at fault.

use thiserror::Error;

/// What can go wrong while building or stepping a [`crate::Solid`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LagrangeError {
    /// An element's volume became zero or negative (or was so in the mesh).
    #[error("element {element} is inverted (volume {volume:e} m³)")]
    InvertedElement {
        /// Element index.
        element: usize,
        /// Its volume (m³).
        volume: f64,
    },
    /// A quantity of an element became NaN or infinite.
    #[error("element {element}: {quantity} is not finite")]
    NonFinite {
        /// Element index.
        element: usize,
        /// Which quantity (`"stress"`, `"temperature"`, ...).
        quantity: &'static str,
    },
    /// A node index outside the mesh was given.
    #[error("node {node} does not exist (the mesh has {count} nodes)")]
    NodeOutOfRange {
        /// The index given.
        node: usize,
        /// Number of nodes in the mesh.
        count: usize,
    },
    /// A time step that is not positive and finite was passed to [`crate::Solid::advance`].
    #[error("time step {dt:e} s is not positive and finite")]
    InvalidTimeStep {
        /// The step given (s).
        dt: f64,
    },
    /// A setting or material property outside its allowed range.
    #[error("{name} = {value} is outside the allowed range {range}")]
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range, in words.
        range: &'static str,
    },
    /// The mesh has no elements.
    #[error("the mesh has no elements")]
    EmptyMesh,
    /// A snapshot does not fit the body it is restored into (another mesh).
    #[error("snapshot {what} has {got} entries, the body has {expected}")]
    SnapshotSize {
        /// Which array.
        what: &'static str,
        /// Entries in the snapshot.
        got: usize,
        /// Entries the body has.
        expected: usize,
    },
}
