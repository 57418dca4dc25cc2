//! Errors of mesh and grid construction.

use thiserror::Error;

/// Why a mesh or grid could not be built; each variant carries the offending data.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MeshError {
    /// A length, size or count that must be strictly positive (and finite) was not.
    #[error("{field} must be positive and finite, got {value}")]
    NonPositive {
        /// Name of the offending parameter.
        field: &'static str,
        /// The value that was given.
        value: f64,
    },
    /// A length that must be zero or positive (and finite) was not.
    #[error("{field} must be zero or positive and finite, got {value}")]
    Negative {
        /// Name of the offending parameter.
        field: &'static str,
        /// The value that was given.
        value: f64,
    },
    /// The gap between the refined box (rounded up to whole cells) and the domain end along
    /// an axis cannot be filled by cells growing from the refined spacing at the allowed ratio.
    #[error(
        "the {gap} m gap between the refined box and the domain end along axis {axis} is too short to grade from spacing {spacing} m at ratio ≤ {ratio}; move the domain end or the box edge"
    )]
    GradingGap {
        /// Axis (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// The gap (m); negative when the rounded box passes the domain end.
        gap: f64,
        /// The refined spacing (m).
        spacing: f64,
        /// The largest grading ratio.
        ratio: f64,
    },
    /// The request would produce more cells or elements than the stated memory limit.
    #[error("the request needs {requested} cells, more than the limit of {limit}")]
    TooManyCells {
        /// Cells (or elements) the request would produce.
        requested: u64,
        /// The largest number allowed.
        limit: u64,
    },
    /// The refined box does not fit inside the domain along one axis.
    #[error(
        "the refined box [{box_min}, {box_max}] m along axis {axis} lies outside the domain [{domain_min}, {domain_max}] m"
    )]
    RefinedBoxOutsideDomain {
        /// Axis (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// Lower end of the refined box (m).
        box_min: f64,
        /// Upper end of the refined box (m).
        box_max: f64,
        /// Lower end of the domain (m).
        domain_min: f64,
        /// Upper end of the domain (m).
        domain_max: f64,
    },
    /// A grading ratio outside the allowed range `(1, max]`.
    #[error("grading ratio must lie in (1, {max}], got {value}")]
    GradingRatio {
        /// The ratio that was given.
        value: f64,
        /// The largest ratio allowed.
        max: f64,
    },
    /// A 3D mesh or grid was asked of the axisymmetric model, which has none.
    #[error(
        "{what} is three-dimensional: symmetry axisymmetric has no 3D mesh (allowed here: quarter, half, full; the r–z model builds its own)"
    )]
    Axisymmetric {
        /// The mesh or grid asked for.
        what: &'static str,
    },
}
