//! Boundary conditions of the r–z grid: the axis at `r = 0` is always the axis (radial
//! velocity zero, a face of zero area through which nothing flows); the outer radius, the
//! bottom and the top take one of the 3D solver's conditions ([`Boundary`]).

use serde::{Deserialize, Serialize};

use crate::boundary::Boundary;

/// Conditions on the three faces of the r–z grid besides the axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RzBoundaries {
    /// The cylindrical face at the largest radius.
    pub outer: Boundary,
    /// The face at the smallest `z`.
    pub bottom: Boundary,
    /// The face at the largest `z`.
    pub top: Boundary,
}

impl Default for RzBoundaries {
    /// Symmetry on every face (a closed, frictionless can).
    fn default() -> Self {
        RzBoundaries::all(Boundary::Symmetry)
    }
}

impl RzBoundaries {
    /// The same condition on the outer, bottom and top faces.
    pub fn all(b: Boundary) -> Self {
        RzBoundaries {
            outer: b,
            bottom: b,
            top: b,
        }
    }

    /// Set the outer face's condition (builder style).
    pub fn with_outer(mut self, b: Boundary) -> Self {
        self.outer = b;
        self
    }

    /// Set the bottom face's condition (builder style).
    pub fn with_bottom(mut self, b: Boundary) -> Self {
        self.bottom = b;
        self
    }

    /// Set the top face's condition (builder style).
    pub fn with_top(mut self, b: Boundary) -> Self {
        self.top = b;
        self
    }

    /// Condition on the face `side` (0 = min, 1 = max) of axis `d` (0 = r, 1 = z); `None`
    /// for the axis itself (`d = 0`, `side = 0`).
    #[inline]
    pub fn face(&self, d: usize, side: usize) -> Option<Boundary> {
        match (d, side) {
            (0, 0) => None,
            (0, _) => Some(self.outer),
            (_, 0) => Some(self.bottom),
            _ => Some(self.top),
        }
    }

    /// Which velocity components `[v_r, v_z]` are held at zero at node `(i, k)` of a grid
    /// of `nodes = [nr + 1, nz + 1]` nodes.
    pub(crate) fn constrained(&self, i: usize, k: usize, nodes: [usize; 2]) -> [bool; 2] {
        let mut fixed = [i == 0, false];
        let mut apply = |b: Boundary, d: usize| match b {
            Boundary::Symmetry => fixed[d] = true,
            Boundary::Fixed => fixed = [true, true],
            Boundary::NonReflecting | Boundary::Outflow => {}
        };
        if i + 1 == nodes[0] {
            apply(self.outer, 0);
        }
        if k == 0 {
            apply(self.bottom, 1);
        }
        if k + 1 == nodes[1] {
            apply(self.top, 1);
        }
        fixed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_holds_the_radial_velocity_and_faces_their_conditions() {
        let b = RzBoundaries::all(Boundary::Outflow).with_bottom(Boundary::Fixed);
        let nodes = [5, 7];
        assert_eq!(b.constrained(0, 3, nodes), [true, false]);
        assert_eq!(b.constrained(2, 0, nodes), [true, true]);
        assert_eq!(b.constrained(4, 6, nodes), [false, false]);
        let s = RzBoundaries::default();
        assert_eq!(s.constrained(4, 6, nodes), [true, true]);
        assert_eq!(s.constrained(2, 6, nodes), [false, true]);
        assert_eq!(b.face(0, 0), None);
        assert_eq!(b.face(1, 0), Some(Boundary::Fixed));
    }
}
