//! Graded rectilinear grid of the Eulerian substrate: uniform spacing `h` in a refined box
//! around the impact zone, cells growing geometrically (ratio at most `r`) out to the domain.
//!
//! Geometry (SI): the substrate top is the plane z = 0, the substrate fills
//! `−depth ≤ z ≤ 0`, void fills `0 < z ≤ void_height`. The refined box spans
//! `−refined_depth ≤ z ≤ refined_height` and `|x| ≤ refined_half_width[0]`,
//! `|y| ≤ refined_half_width[1]`, cut to the symmetry (quarter: x, y ≥ 0; half: y ≥ 0).
//! The planes x = 0, y = 0 and z = 0 are always grid planes.
//!
//! Along each side of each axis, counted outward from 0:
//! 1. the refined part holds `m = ⌈b / h⌉` cells of exactly `h` (the box is rounded up to whole
//!    cells, node `k` at `k h`);
//! 2. the gap `L = D − m h` to the domain end `D` holds `n` cells `h q, h q², …, h qⁿ`, where `n`
//!    is the smallest count whose series at the largest ratio `r` covers the gap,
//!    `h r (rⁿ − 1)/(r − 1) ≥ L`, and `q ∈ [1, r]` is then found by bisection so that the `n`
//!    cells end exactly at `D` (the last node is set to `D`). Every ratio between neighbouring
//!    cells, including the step from the last refined cell, is therefore `q ≤ r`.
//!
//! A gap so short that no `q ∈ [1, r]` fits (`n h > L`, only possible for gaps of a few `h`),
//! or a rounded box that passes the domain end, is a [`MeshError::GradingGap`].

use serde::{Deserialize, Serialize};

use crate::error::MeshError;
use crate::grid::RectilinearGrid;
use crate::rz_grid::RzGrid;
use crate::symmetry::Symmetry;

/// Largest number of grid cells a request may produce (checked before allocating anything):
/// 2·10⁸ cells, tens of GB of Eulerian state.
pub const MAX_GRID_CELLS: u64 = 200_000_000;

/// Largest grading ratio accepted.
pub const MAX_GRADING_RATIO: f64 = 2.0;

/// Specification of the substrate grid (all lengths in m); `Default` is the paper's baseline,
/// [`GridSpec::paper`] with a 20 µm particle and 50 cells per diameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridSpec {
    /// Uniform spacing `h` inside the refined box (m). Default 0.4 µm.
    pub spacing: f64,
    /// Half-widths of the refined box along x and y from the impact axis (m). Default 15 µm each.
    pub refined_half_width: [f64; 2],
    /// Depth of the refined box below the substrate top (m). Default 24 µm.
    pub refined_depth: f64,
    /// Height of the refined box above the substrate top (m). Default 20 µm.
    pub refined_height: f64,
    /// Half-widths of the domain along x and y from the impact axis (m). Default 100 µm each.
    pub half_width: [f64; 2],
    /// Substrate depth below its top at z = 0 (m). Default 100 µm.
    pub depth: f64,
    /// Height of the void region above the substrate top (m). Default 20 µm.
    pub void_height: f64,
    /// Largest ratio between neighbouring cells outside the refined box, in (1, 2]. Default 1.15.
    pub grading_ratio: f64,
    /// Which part of the domain is gridded. Default quarter.
    pub symmetry: Symmetry,
}

impl Default for GridSpec {
    fn default() -> Self {
        GridSpec::paper(20e-6, 50.0)
    }
}

impl GridSpec {
    /// The paper's substrate for a particle of diameter `dp` (m): spacing `dp / cells_per_diameter`,
    /// domain 10 radii wide (from the axis) and deep, refined box 1.5 radii wide and 1.2 diameters
    /// deep, void of one diameter above the substrate (all refined), grading ratio 1.15, quarter.
    pub fn paper(dp: f64, cells_per_diameter: f64) -> GridSpec {
        let rp = 0.5 * dp;
        GridSpec {
            spacing: dp / cells_per_diameter,
            refined_half_width: [1.5 * rp; 2],
            refined_depth: 1.2 * dp,
            refined_height: dp,
            half_width: [10.0 * rp; 2],
            depth: 10.0 * rp,
            void_height: dp,
            grading_ratio: 1.15,
            symmetry: Symmetry::Quarter,
        }
    }

    /// Number of cells the grid would have, from the plan alone (nothing is allocated):
    /// the same checks as [`GridSpec::build`], for a memory estimate before building.
    pub fn planned_cells(&self) -> Result<u64, MeshError> {
        let sides = self.plan()?;
        let total: f64 = sides.iter().map(|[a, b]| a.cells() + b.cells()).product();
        Ok(total as u64)
    }

    /// Build the grid described in the module documentation.
    pub fn build(&self) -> Result<RectilinearGrid, MeshError> {
        let sides = self.plan()?;
        let axes: Vec<Vec<f64>> = sides.iter().map(|[lo, hi]| axis(lo, hi)).collect();
        let grid = RectilinearGrid {
            x: axes[0].clone(),
            y: axes[1].clone(),
            z: axes[2].clone(),
        };
        tracing::debug!(cells = ?grid.cells(), total = grid.cell_count(), "graded grid");
        Ok(grid)
    }

    /// Check the request and plan the cells of each side of each axis.
    fn plan_sides(&self) -> Result<Vec<[Side; 2]>, MeshError> {
        let h = self.spacing;
        positive("spacing", h)?;
        positive("half_width[0]", self.half_width[0])?;
        positive("half_width[1]", self.half_width[1])?;
        positive("depth", self.depth)?;
        non_negative("void_height", self.void_height)?;
        non_negative("refined_half_width[0]", self.refined_half_width[0])?;
        non_negative("refined_half_width[1]", self.refined_half_width[1])?;
        non_negative("refined_depth", self.refined_depth)?;
        non_negative("refined_height", self.refined_height)?;
        let r = self.grading_ratio;
        if !(r > 1.0 && r <= MAX_GRADING_RATIO) {
            return Err(MeshError::GradingRatio {
                value: r,
                max: MAX_GRADING_RATIO,
            });
        }
        let mirrored = [!self.symmetry.has_x0(), !self.symmetry.has_y0()];
        // Per axis: refined box and domain as (below 0, above 0) extents.
        let extents = [
            (self.refined_half_width[0], self.half_width[0], mirrored[0]),
            (self.refined_half_width[1], self.half_width[1], mirrored[1]),
        ];
        let mut sides: Vec<[Side; 2]> = Vec::with_capacity(3);
        for (d, &(b, w, both)) in extents.iter().enumerate() {
            let lo = if both { -1.0 } else { 0.0 };
            inside(d, [lo * b, b], [lo * w, w])?;
            let s = Side::plan(d, h, b, w, r)?;
            sides.push([if both { s } else { Side::EMPTY }, s]);
        }
        inside(
            2,
            [-self.refined_depth, self.refined_height],
            [-self.depth, self.void_height],
        )?;
        sides.push([
            Side::plan(2, h, self.refined_depth, self.depth, r)?,
            Side::plan(2, h, self.refined_height, self.void_height, r)?,
        ]);
        Ok(sides)
    }

    /// Plan the sides of all three axes and check the cell count of the 3D grid.
    fn plan(&self) -> Result<Vec<[Side; 2]>, MeshError> {
        self.symmetry.three_dimensional("the 3D substrate grid")?;
        let sides = self.plan_sides()?;
        within_limit(sides.iter())?;
        Ok(sides)
    }

    /// Number of cells of the axisymmetric grid [`GridSpec::build_rz`] would build, from the plan
    /// alone (nothing is allocated).
    pub fn planned_rz_cells(&self) -> Result<u64, MeshError> {
        let sides = self.plan_rz()?;
        Ok(within_limit(sides.iter())? as u64)
    }

    /// Build the axisymmetric r–z grid of the same substrate: the radial axis is this spec's x
    /// axis from the impact axis outward (`half_width[0]`, `refined_half_width[0]`, graded as x
    /// is; the spec's symmetry is not read), the axial axis is its z axis. The y fields are
    /// not used.
    pub fn build_rz(&self) -> Result<RzGrid, MeshError> {
        let [radial, axial] = self.plan_rz()?;
        let grid = RzGrid {
            r: radial[1].nodes(),
            z: axis(&axial[0], &axial[1]),
        };
        tracing::debug!(cells = ?grid.cells(), total = grid.cell_count(), "graded r-z grid");
        Ok(grid)
    }

    /// Plan the radial side (x from 0 outward) and the axial sides (z) of the r–z grid and check
    /// its cell count.
    fn plan_rz(&self) -> Result<[[Side; 2]; 2], MeshError> {
        let quarter = GridSpec {
            symmetry: Symmetry::Quarter,
            ..self.clone()
        };
        let sides = quarter.plan_sides()?;
        let rz = [sides[0], sides[2]];
        within_limit(rz.iter())?;
        Ok(rz)
    }
}

/// The number of cells of a grid with the planned sides, or [`MeshError::TooManyCells`] above
/// [`MAX_GRID_CELLS`].
fn within_limit<'a>(sides: impl Iterator<Item = &'a [Side; 2]>) -> Result<f64, MeshError> {
    let total: f64 = sides.map(|[a, b]| a.cells() + b.cells()).product();
    if total > MAX_GRID_CELLS as f64 {
        return Err(MeshError::TooManyCells {
            requested: total.min(u64::MAX as f64) as u64,
            limit: MAX_GRID_CELLS,
        });
    }
    Ok(total)
}

/// Check that the refined box `[b0, b1]` lies within the domain `[d0, d1]` along `axis`.
fn inside(axis: usize, b: [f64; 2], d: [f64; 2]) -> Result<(), MeshError> {
    if b[0] < d[0] || b[1] > d[1] {
        return Err(MeshError::RefinedBoxOutsideDomain {
            axis,
            box_min: b[0],
            box_max: b[1],
            domain_min: d[0],
            domain_max: d[1],
        });
    }
    Ok(())
}

fn positive(field: &'static str, value: f64) -> Result<(), MeshError> {
    crate::sphere::positive(field, value)
}

fn non_negative(field: &'static str, value: f64) -> Result<(), MeshError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(MeshError::Negative { field, value })
    }
}

/// One side of an axis, outward from 0: `refined` cells of `h`, then `graded` cells growing
/// by `q`, ending exactly at `end`.
#[derive(Clone, Copy, Debug)]
struct Side {
    h: f64,
    refined: f64,
    graded: f64,
    q: f64,
    end: f64,
}

impl Side {
    const EMPTY: Side = Side {
        h: 0.0,
        refined: 0.0,
        graded: 0.0,
        q: 1.0,
        end: 0.0,
    };

    /// Plan a side of refined extent `b ≤ end` and domain extent `end` (counts as `f64`, so
    /// that a huge request is caught before anything is allocated).
    fn plan(axis: usize, h: f64, b: f64, end: f64, r: f64) -> Result<Side, MeshError> {
        if end == 0.0 {
            return Ok(Side::EMPTY);
        }
        let tol = 1e-9;
        let refined = (b / h - tol).ceil().max(0.0);
        if refined > MAX_GRID_CELLS as f64 {
            return Err(MeshError::TooManyCells {
                requested: refined.min(u64::MAX as f64) as u64,
                limit: MAX_GRID_CELLS,
            });
        }
        let gap = end - refined * h;
        if gap.abs() <= tol * h {
            return Ok(Side {
                h,
                refined,
                graded: 0.0,
                q: 1.0,
                end,
            });
        }
        let too_short = MeshError::GradingGap {
            axis,
            gap,
            spacing: h,
            ratio: r,
        };
        if gap < 0.0 {
            return Err(too_short);
        }
        let series = |q: f64, n: f64| -> f64 {
            if q == 1.0 {
                h * n
            } else {
                h * q * (q.powf(n) - 1.0) / (q - 1.0)
            }
        };
        let mut n = ((1.0 + gap * (r - 1.0) / (h * r)).ln() / r.ln())
            .ceil()
            .max(1.0);
        while n > 1.0 && series(r, n - 1.0) >= gap * (1.0 - 1e-12) {
            n -= 1.0;
        }
        while series(r, n) < gap * (1.0 - 1e-12) {
            n += 1.0;
        }
        if n * h > gap * (1.0 + 1e-12) {
            return Err(too_short);
        }
        let (mut lo, mut hi) = (1.0, r);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if series(mid, n) < gap {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(Side {
            h,
            refined,
            graded: n,
            q: 0.5 * (lo + hi),
            end,
        })
    }

    fn cells(&self) -> f64 {
        self.refined + self.graded
    }

    /// Node coordinates from 0 (included) to `end` (included), outward.
    fn nodes(&self) -> Vec<f64> {
        let (m, n) = (self.refined as usize, self.graded as usize);
        let mut x = Vec::with_capacity(m + n + 1);
        x.extend((0..=m).map(|k| k as f64 * self.h));
        let mut cell = self.h;
        let mut at = m as f64 * self.h;
        for _ in 0..n {
            cell *= self.q;
            at += cell;
            x.push(at);
        }
        if let Some(last) = x.last_mut() {
            *last = self.end;
        }
        x
    }
}

/// The axis from `−lo.end` to `hi.end` through 0.
fn axis(lo: &Side, hi: &Side) -> Vec<f64> {
    let below = lo.nodes();
    let above = hi.nodes();
    let mut x = Vec::with_capacity(below.len() + above.len());
    x.extend(below.iter().skip(1).rev().map(|v| -v));
    x.extend(above);
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planned_cells_match_the_built_grid() {
        for spec in [GridSpec::default(), GridSpec::paper(20e-6, 7.0)] {
            let planned = spec.planned_cells().unwrap();
            assert_eq!(planned, spec.build().unwrap().cell_count() as u64);
        }
    }

    /// Check one axis: uniform `h` on `[box_lo, box_hi]`, growth ≤ r outward on both sides,
    /// ends exactly at `[lo, hi]`, and 0 a node.
    fn check_axis(x: &[f64], h: f64, r: f64, box_lo: f64, box_hi: f64, lo: f64, hi: f64) {
        assert_eq!(x[0], lo);
        assert_eq!(*x.last().unwrap(), hi);
        assert!(x.contains(&0.0));
        let tol = 1e-9 * h;
        let mut covered = 0.0;
        for i in 0..x.len() - 1 {
            let dx = x[i + 1] - x[i];
            assert!(dx > 0.0);
            let mid = 0.5 * (x[i] + x[i + 1]);
            if x[i] < box_hi - tol && x[i + 1] > box_lo + tol {
                assert!(
                    (dx - h).abs() <= tol,
                    "cell {i} in the box has width {dx}, not {h}"
                );
                covered += dx;
            } else {
                assert!(dx >= h - tol);
            }
            if i + 2 < x.len() {
                let next = x[i + 2] - x[i + 1];
                let ratio = if mid >= 0.0 { next / dx } else { dx / next };
                assert!(ratio <= r * (1.0 + 1e-12), "ratio {ratio} at cell {i}");
                assert!(ratio >= 1.0 - 1e-9, "cells shrink outward at {i}: {ratio}");
            }
        }
        // The box is covered by whole cells of h.
        assert!(covered >= box_hi - box_lo - tol);
    }

    #[test]
    fn paper_grid_has_uniform_box_bounded_grading_and_exact_ends() {
        let spec = GridSpec::default();
        let g = spec.build().unwrap();
        let (h, r) = (spec.spacing, spec.grading_ratio);
        check_axis(&g.x, h, r, 0.0, 15e-6, 0.0, 100e-6);
        check_axis(&g.y, h, r, 0.0, 15e-6, 0.0, 100e-6);
        check_axis(&g.z, h, r, -24e-6, 20e-6, -100e-6, 20e-6);
        let [nx, ny, nz] = g.cells();
        let max_ratio = (0..3)
            .flat_map(|d| {
                let a = g.axis(d).to_vec();
                (0..a.len() - 2).map(move |i| {
                    let (p, q) = (a[i + 1] - a[i], a[i + 2] - a[i + 1]);
                    (q / p).max(p / q)
                })
            })
            .fold(1.0, f64::max);
        println!(
            "paper quarter grid: {nx} x {ny} x {nz} = {} cells, largest neighbour ratio {max_ratio:.6}, largest cell {:.3e} m",
            g.cell_count(),
            (0..3)
                .flat_map(|d| (0..g.cells()[d]).map(move |i| (d, i)))
                .map(|(d, i)| g.spacing(d, i))
                .fold(0.0, f64::max)
        );
        assert!(max_ratio <= 1.15 * (1.0 + 1e-12));
        // Independent count: 38 cells of h cover 15 µm; then the fewest cells h r^k covering
        // the remaining 84.8 µm.
        let (mut n, mut sum, mut cell) = (0, 0.0, h);
        while sum < 100e-6 - 38.0 * h {
            cell *= r;
            sum += cell;
            n += 1;
        }
        assert_eq!(nx, 38 + n);
    }

    #[test]
    fn half_and_full_mirror_the_quarter() {
        let q = GridSpec::default();
        let half = GridSpec {
            symmetry: Symmetry::Half,
            ..q.clone()
        };
        let full = GridSpec {
            symmetry: Symmetry::Full,
            ..q.clone()
        };
        let (gq, gh, gf) = (
            q.build().unwrap(),
            half.build().unwrap(),
            full.build().unwrap(),
        );
        let n = gq.x.len();
        assert_eq!(gf.x.len(), 2 * n - 1);
        for i in 0..n {
            assert_eq!(gf.x[n - 1 + i], gq.x[i]);
            assert_eq!(gf.x[n - 1 - i], -gq.x[i]);
        }
        assert_eq!(gh.x, gf.x);
        assert_eq!(gh.y, gq.y);
        assert_eq!(gf.y, gf.x);
        assert_eq!(gq.z, gf.z);
        check_axis(&gf.x, q.spacing, 1.15, -15e-6, 15e-6, -100e-6, 100e-6);
        assert_eq!(gf.cell_count(), 4 * gq.cell_count());
    }

    #[test]
    fn odd_sizes_and_ratios_still_meet_every_rule() {
        for (h, b, w, r) in [
            (1.0, 3.3, 50.0, 1.15),
            (1.0, 0.0, 7.7, 1.05),
            (0.3, 2.0, 2.1 + 0.3 * 1.15, 1.15),
            (0.3, 2.0, 2.1 + 0.3 * 2.1, 1.15),
            (1.0, 5.0, 400.0, 1.5),
            (1.0, 10.0, 10.0, 1.1),
        ] {
            let spec = GridSpec {
                spacing: h,
                refined_half_width: [b, b],
                refined_depth: b,
                refined_height: b,
                half_width: [w, w],
                depth: w,
                void_height: w,
                grading_ratio: r,
                symmetry: Symmetry::Full,
            };
            let g = spec
                .build()
                .unwrap_or_else(|e| panic!("{h} {b} {w} {r}: {e}"));
            let rb = (b / h - 1e-9).ceil() * h;
            check_axis(&g.x, h, r, -rb, rb, -w, w);
            check_axis(&g.z, h, r, -rb, rb, -w, w);
        }
    }

    #[test]
    fn bad_requests_are_errors() {
        let ok = GridSpec::default();
        let with = |f: &dyn Fn(&mut GridSpec)| {
            let mut s = ok.clone();
            f(&mut s);
            s.build()
        };
        assert!(matches!(
            with(&|s| s.spacing = 0.0),
            Err(MeshError::NonPositive {
                field: "spacing",
                ..
            })
        ));
        assert!(matches!(
            with(&|s| s.depth = f64::NAN),
            Err(MeshError::NonPositive { field: "depth", .. })
        ));
        assert!(matches!(
            with(&|s| s.void_height = -1e-6),
            Err(MeshError::Negative {
                field: "void_height",
                ..
            })
        ));
        assert!(matches!(
            with(&|s| s.grading_ratio = 1.0),
            Err(MeshError::GradingRatio { .. })
        ));
        assert!(matches!(
            with(&|s| s.grading_ratio = 2.5),
            Err(MeshError::GradingRatio { .. })
        ));
        assert_eq!(
            with(&|s| s.refined_half_width[1] = 150e-6),
            Err(MeshError::RefinedBoxOutsideDomain {
                axis: 1,
                box_min: 0.0,
                box_max: 150e-6,
                domain_min: 0.0,
                domain_max: 100e-6
            })
        );
        assert!(matches!(
            with(&|s| s.refined_depth = 120e-6),
            Err(MeshError::RefinedBoxOutsideDomain { axis: 2, .. })
        ));
        assert!(matches!(
            with(&|s| s.refined_height = 25e-6),
            Err(MeshError::RefinedBoxOutsideDomain { axis: 2, .. })
        ));
        // 15 µm box at 0.4 µm rounds up to 15.2 µm: a 15.1 µm domain cannot hold it.
        assert!(matches!(
            with(&|s| s.half_width[0] = 15.1e-6),
            Err(MeshError::GradingGap { axis: 0, .. })
        ));
        // A gap of 1.2 h cannot be graded from h at ratio ≤ 1.15 (one cell is too short,
        // two are too long).
        assert!(matches!(
            with(&|s| s.half_width[0] = 15.2e-6 + 1.2 * 0.4e-6),
            Err(MeshError::GradingGap { axis: 0, .. })
        ));
        match with(&|s| s.spacing = 1e-9) {
            Err(MeshError::TooManyCells { requested, limit }) => {
                assert!(requested > limit && limit == MAX_GRID_CELLS)
            }
            other => panic!("expected TooManyCells, got {other:?}"),
        }
        assert!(matches!(
            with(&|s| s.spacing = 1e-300),
            Err(MeshError::TooManyCells { .. })
        ));
    }

    #[test]
    fn spec_reads_from_json_with_defaults_and_rejects_unknown_fields() {
        let s: GridSpec = serde_json::from_str(r#"{"spacing": 2e-7, "symmetry": "half"}"#).unwrap();
        assert_eq!(s.spacing, 2e-7);
        assert_eq!(s.symmetry, Symmetry::Half);
        assert_eq!(s.grading_ratio, 1.15);
        assert!(serde_json::from_str::<GridSpec>(r#"{"spacin": 2e-7}"#).is_err());
        let back: GridSpec = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
    }
}
