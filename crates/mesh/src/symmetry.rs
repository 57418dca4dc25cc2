//! Symmetry of a model: which part of the full body or domain is meshed.

use serde::{Deserialize, Serialize};

/// Which part of a body symmetric about the planes x = 0 and y = 0 is meshed, or
/// whether the model is the axisymmetric r–z one (a meridian half-plane standing for the
/// whole body of revolution, which has no 3D mesh).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Symmetry {
    /// x ≥ 0 and y ≥ 0; symmetry planes x = 0 and y = 0.
    #[default]
    Quarter,
    /// y ≥ 0; symmetry plane y = 0.
    Half,
    /// The whole body; no symmetry plane.
    Full,
    /// The axisymmetric r–z model: the half-plane `r ≥ 0` about the z axis stands for the
    /// whole body of revolution. The 3D meshes and grids refuse it
    /// ([`crate::MeshError::Axisymmetric`]).
    Axisymmetric,
}

impl Symmetry {
    /// Whether the plane x = 0 is a symmetry plane.
    #[inline]
    pub fn has_x0(self) -> bool {
        matches!(self, Symmetry::Quarter)
    }

    /// Whether the plane y = 0 is a symmetry plane.
    #[inline]
    pub fn has_y0(self) -> bool {
        matches!(self, Symmetry::Quarter | Symmetry::Half)
    }

    /// Fraction of the full body that is meshed (1/4, 1/2 or 1).
    #[inline]
    pub fn fraction(self) -> f64 {
        match self {
            Symmetry::Quarter => 0.25,
            Symmetry::Half => 0.5,
            Symmetry::Full | Symmetry::Axisymmetric => 1.0,
        }
    }

    /// Whether this is the axisymmetric r–z model.
    #[inline]
    pub fn is_axisymmetric(self) -> bool {
        matches!(self, Symmetry::Axisymmetric)
    }

    /// [`crate::MeshError::Axisymmetric`] for the 3D mesh or grid `what` when this is the
    /// axisymmetric model, which has none.
    pub(crate) fn three_dimensional(self, what: &'static str) -> Result<(), crate::MeshError> {
        if self.is_axisymmetric() {
            Err(crate::MeshError::Axisymmetric { what })
        } else {
            Ok(())
        }
    }

    /// Whether a point lies in the meshed part (strictly, for element centroids).
    #[inline]
    pub(crate) fn keeps(self, p: [f64; 3]) -> bool {
        (!self.has_x0() || p[0] > 0.0) && (!self.has_y0() || p[1] > 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GridSpec, MeshError, cylinder, sphere};

    #[test]
    fn the_axisymmetric_model_is_named_and_refused_by_every_3d_mesh() {
        let s: Symmetry = serde_json::from_str("\"axisymmetric\"").unwrap();
        assert_eq!(s, Symmetry::Axisymmetric);
        assert!(s.is_axisymmetric() && !s.has_x0() && !s.has_y0());
        assert_eq!(s.fraction(), 1.0);
        let refused = |r: Result<(), MeshError>| matches!(r, Err(MeshError::Axisymmetric { .. }));
        assert!(refused(sphere(1e-5, 2e-6, s).map(|_| ())));
        assert!(refused(cylinder(1e-5, 2e-5, 2e-6, s).map(|_| ())));
        let spec = GridSpec {
            symmetry: s,
            ..GridSpec::paper(2e-5, 4.0)
        };
        assert!(refused(spec.build().map(|_| ())));
        assert!(refused(spec.planned_cells().map(|_| ())));
        // The r–z grid of the same spec is built (its symmetry is not read).
        assert!(spec.build_rz().unwrap().cell_count() > 0);
        assert!(spec.planned_rz_cells().unwrap() > 0);
    }
}
