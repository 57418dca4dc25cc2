//! Youngs' piecewise-linear interface (PLIC) in an r–z cell: the interface is a line in the
//! r–z plane (D. L. Youngs, in *Numerical Methods for Fluid Dynamics*, Morton & Baines eds.,
//! 1982, 273–285, in its 2D form), its normal the volume-fraction gradient of the 9-cell
//! neighbourhood, its position chosen so that the part of the cell on the material side
//! holds the cell's fraction of the *ring volume* `2π ∫∫ r dr dz`, not of the r–z area.
//!
//! The ring volume of the part of a rectangle on one side of a line is exact: the
//! rectangle is clipped by the half-plane (a convex polygon of at most five vertices) and
//! the polygon's first moment `∫∫ r dA` taken from its vertices (Pappus' theorem).

use std::f64::consts::PI;

use crate::youngs_plic::clean_normal;

/// A line cutting one r–z cell: the material lies where `normal · ξ ≤ alpha`, `ξ = (r − r0,
/// z − z0)` the position from the cell's lower corner (m). The normal points out of the
/// material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RingLine {
    /// Outward normal of the material (not necessarily unit), tiny components zeroed.
    pub normal: [f64; 2],
    /// Line constant (m, times the normal's length).
    pub alpha: f64,
}

/// Ring volume `2π ∫∫ r dA` (m³) of the part of the rectangle `[lo, hi]` (cell-local
/// coordinates, m) where `n · ξ ≤ alpha`, for a cell whose lower corner lies at radius `r0`.
pub fn ring_cut_volume(n: [f64; 2], alpha: f64, r0: f64, lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let rect = [
        [lo[0], lo[1]],
        [hi[0], lo[1]],
        [hi[0], hi[1]],
        [lo[0], hi[1]],
    ];
    let side = |p: [f64; 2]| n[0] * p[0] + n[1] * p[1] - alpha;
    let mut poly = [[0.0; 2]; 6];
    let mut len = 0;
    for a in 0..4 {
        let (p, q) = (rect[a], rect[(a + 1) % 4]);
        let (sp, sq) = (side(p), side(q));
        if sp <= 0.0 {
            poly[len] = p;
            len += 1;
        }
        if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
            let t = sp / (sp - sq);
            poly[len] = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
            len += 1;
        }
    }
    if len < 3 {
        return 0.0;
    }
    // Area and first moment in r about the cell's lower corner, from the vertices.
    let (mut area2, mut moment6) = (0.0, 0.0);
    for a in 0..len {
        let (p, q) = (poly[a], poly[(a + 1) % len]);
        let cross = p[0] * q[1] - q[0] * p[1];
        area2 += cross;
        moment6 += cross * (p[0] + q[0]);
    }
    let area = 0.5 * area2;
    let moment = moment6 / 6.0;
    (2.0 * PI * (r0 * area + moment)).max(0.0)
}

impl RingLine {
    /// Ring volume (m³) of the sub-rectangle `[lo, hi]` (cell-local, m) on the material side,
    /// for a cell whose lower corner lies at radius `r0`.
    #[inline]
    pub fn volume_in(&self, r0: f64, lo: [f64; 2], hi: [f64; 2]) -> f64 {
        ring_cut_volume(self.normal, self.alpha, r0, lo, hi)
    }

    /// The line with outward normal `normal` that leaves the ring volume fraction `fraction`
    /// of the cell `[0, h]` (lower corner at radius `r0`) on the material side: Illinois
    /// root finding on the exact volume, bracketed, to 1e-13 of the ring's volume. `None`
    /// for a zero normal.
    pub fn for_fraction(normal: [f64; 2], fraction: f64, r0: f64, h: [f64; 2]) -> Option<RingLine> {
        let n3 = clean_normal([normal[0], normal[1], 0.0])?;
        let n = [n3[0], n3[1]];
        let corners = [[0.0, 0.0], [h[0], 0.0], [h[0], h[1]], [0.0, h[1]]];
        let dots = corners.map(|p| n[0] * p[0] + n[1] * p[1]);
        let (mut lo, mut hi) = (
            dots.iter().copied().fold(f64::INFINITY, f64::min),
            dots.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        let total = PI * ((r0 + h[0]) * (r0 + h[0]) - r0 * r0) * h[1];
        let target = fraction.clamp(0.0, 1.0) * total;
        let vol = |a: f64| ring_cut_volume(n, a, r0, [0.0; 2], h);
        let (mut glo, mut ghi) = (-target, total - target);
        let tol = 1e-13 * total;
        let span = hi - lo;
        let mut a = lo + span * fraction;
        let mut side = 0i8;
        for it in 0..100 {
            a = if it % 4 == 3 || ghi <= glo {
                0.5 * (lo + hi)
            } else {
                (lo * ghi - hi * glo) / (ghi - glo)
            };
            if !(a > lo && a < hi) {
                a = 0.5 * (lo + hi);
            }
            let gv = vol(a) - target;
            if gv.abs() <= tol || hi - lo <= 1e-15 * span {
                break;
            }
            if gv < 0.0 {
                lo = a;
                glo = gv;
                if side == -1 {
                    ghi *= 0.5;
                }
                side = -1;
            } else {
                hi = a;
                ghi = gv;
                if side == 1 {
                    glo *= 0.5;
                }
                side = 1;
            }
        }
        Some(RingLine {
            normal: n,
            alpha: a,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference ring volume by a midpoint lattice.
    fn lattice(l: &RingLine, r0: f64, h: [f64; 2]) -> f64 {
        let m = 400;
        let mut v = 0.0;
        for a in 0..m {
            for b in 0..m {
                let x = [
                    (a as f64 + 0.5) / m as f64 * h[0],
                    (b as f64 + 0.5) / m as f64 * h[1],
                ];
                if l.normal[0] * x[0] + l.normal[1] * x[1] <= l.alpha {
                    v += 2.0 * PI * (r0 + x[0]);
                }
            }
        }
        v * h[0] * h[1] / (m * m) as f64
    }

    #[test]
    fn line_cuts_the_ring_fraction_for_any_normal_also_on_the_axis() {
        let h = [1.0e-3, 2.0e-3];
        for r0 in [0.0, 1e-3, 20e-3] {
            let total = PI * ((r0 + h[0]) * (r0 + h[0]) - r0 * r0) * h[1];
            for n in [
                [1.0, 0.0],
                [0.0, -1.0],
                [0.3, -0.7],
                [-1.0, -1.0],
                [1e-9, 1.0],
                [-0.8, 0.1],
            ] {
                for f in [1e-9, 0.01, 0.3, 0.5, 0.77, 0.999, 1.0 - 1e-9] {
                    let l = RingLine::for_fraction(n, f, r0, h).unwrap();
                    let v = l.volume_in(r0, [0.0; 2], h) / total;
                    assert!((v - f).abs() < 1e-10, "r0 {r0} n {n:?} f {f}: {v}");
                }
            }
        }
    }

    #[test]
    fn exact_ring_volume_matches_a_lattice_and_differs_from_the_area() {
        let h = [1.0, 1.5];
        for (r0, n, f) in [
            (0.0, [1.0, 0.4], 0.4),
            (0.5, [-0.3, 0.9], 0.15),
            (2.0, [1.0, 1.0], 0.8),
        ] {
            let l = RingLine::for_fraction(n, f, r0, h).unwrap();
            let total = PI * ((r0 + h[0]) * (r0 + h[0]) - r0 * r0) * h[1];
            let lat = lattice(&l, r0, h) / total;
            assert!((lat - f).abs() < 2e-3, "{lat} vs {f}");
        }
        // On the axis a vertical line at half the width holds a quarter of the ring volume.
        let l = RingLine {
            normal: [1.0, 0.0],
            alpha: 0.5,
        };
        let total = PI * 1.0 * 1.0;
        assert!((l.volume_in(0.0, [0.0; 2], [1.0, 1.0]) / total - 0.25).abs() < 1e-14);
        // Slabs add up to the whole.
        let l = RingLine::for_fraction([0.4, -0.3], 0.37, 0.2, [1.0, 1.0]).unwrap();
        let a = l.volume_in(0.2, [0.0, 0.0], [0.3, 1.0]);
        let b = l.volume_in(0.2, [0.3, 0.0], [1.0, 1.0]);
        let tot = PI * (1.2f64 * 1.2 - 0.04);
        assert!((a + b - 0.37 * tot).abs() < 1e-12);
    }
}
