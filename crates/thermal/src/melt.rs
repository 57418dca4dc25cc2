//! Melt bookkeeping: volume above a temperature, thickness of the hot zone along a grid line,
//! and time-above-threshold accumulators for the cooling phase (`time_above_tm_ns`,
//! `time_above_tg_ns`).

use coldspray_mesh::RectilinearGrid;
use rayon::prelude::*;

use crate::error::{Result, check_dt, check_len};

/// Volume at or above `threshold` (m³): `Σ_i V_i [T_i ≥ threshold]`, with `volume[i]` the
/// volume of the material of interest in cell or element `i` (e.g. `φ_PEEK V_cell`).
pub fn volume_above(temperature: &[f64], volume: &[f64], threshold: f64) -> Result<f64> {
    check_len("volume", temperature.len(), volume.len())?;
    Ok(temperature
        .iter()
        .zip(volume)
        .filter(|(t, _)| **t >= threshold)
        .map(|(_, v)| *v)
        .sum())
}

/// Volume of one material at or above `threshold` on a grid (m³): `Σ_i φ_i V_i [T_i ≥ threshold]`.
pub fn grid_volume_above(
    grid: &RectilinearGrid,
    temperature: &[f64],
    volume_fraction: &[f64],
    threshold: f64,
) -> Result<f64> {
    let n = grid.cell_count();
    check_len("temperature", n, temperature.len())?;
    check_len("volume_fraction", n, volume_fraction.len())?;
    let [nx, ny, _] = grid.cells();
    Ok((0..n)
        .filter(|&c| temperature[c] >= threshold && volume_fraction[c] > 0.0)
        .map(|c| {
            let (i, j, k) = (c % nx, (c / nx) % ny, c / (nx * ny));
            volume_fraction[c] * grid.cell_volume(i, j, k)
        })
        .sum())
}

/// The hot zone along one grid line of cells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeltProfile {
    /// Length of the line inside material at or above the threshold (m).
    pub thickness: f64,
    /// Coordinate of the hot point farthest towards the low end of the axis (m), if any.
    pub lowest: Option<f64>,
    /// Coordinate of the hot point farthest towards the high end of the axis (m), if any.
    pub highest: Option<f64>,
}

/// Hot zone along the line of cells parallel to axis `axis` through cells `(a, b)` of the
/// other two axes (in increasing axis order; e.g. `axis = 2`, `(i, j) = (0, 0)` is the impact
/// axis of a quarter model). The temperature is linear between the centres of neighbouring
/// material cells (`φ ≥ min_fraction`) and constant over the outer half of a material cell at
/// either end of a run, so the thickness converges with the cell size.
pub fn melt_profile(
    grid: &RectilinearGrid,
    temperature: &[f64],
    volume_fraction: &[f64],
    axis: usize,
    (a, b): (usize, usize),
    threshold: f64,
    min_fraction: f64,
) -> Result<MeltProfile> {
    let n = grid.cell_count();
    check_len("temperature", n, temperature.len())?;
    check_len("volume_fraction", n, volume_fraction.len())?;
    let d = axis.min(2);
    let dims = grid.cells();
    let (p, q) = match d {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    if a >= dims[p] || b >= dims[q] {
        return Err(crate::error::ThermalError::IndexOutOfRange {
            what: "melt line",
            index: if a >= dims[p] { p } else { q },
            target: "cell",
            reference: if a >= dims[p] { a } else { b },
            count: if a >= dims[p] { dims[p] } else { dims[q] },
        });
    }
    let cell = |s: usize| {
        let mut ijk = [0; 3];
        ijk[d] = s;
        ijk[p] = a;
        ijk[q] = b;
        grid.cell_index(ijk[0], ijk[1], ijk[2])
    };
    let xs = grid.axis(d);
    let centre = |s: usize| 0.5 * (xs[s] + xs[s + 1]);
    let mut thickness = 0.0;
    let mut lowest: Option<f64> = None;
    let mut highest: Option<f64> = None;
    let mut mark = |lo: f64, hi: f64| {
        if hi > lo {
            thickness += hi - lo;
            lowest = Some(lowest.map_or(lo, |v| v.min(lo)));
            highest = Some(highest.map_or(hi, |v| v.max(hi)));
        }
    };
    let m = dims[d];
    let is_mat = |s: usize| volume_fraction[cell(s)] >= min_fraction;
    for s in 0..m {
        if !is_mat(s) {
            continue;
        }
        let ts = temperature[cell(s)];
        // Lower half of the cell.
        if s > 0 && is_mat(s - 1) {
            let tp = temperature[cell(s - 1)];
            let (lo, hi) = hot_part(centre(s - 1), tp, centre(s), ts, threshold);
            let mid = xs[s];
            mark(lo.max(mid), hi.max(mid));
        } else if ts >= threshold {
            mark(xs[s], centre(s));
        }
        // Upper half of the cell.
        if s + 1 < m && is_mat(s + 1) {
            let tn = temperature[cell(s + 1)];
            let (lo, hi) = hot_part(centre(s), ts, centre(s + 1), tn, threshold);
            let mid = xs[s + 1];
            mark(lo.min(mid), hi.min(mid));
        } else if ts >= threshold {
            mark(centre(s), xs[s + 1]);
        }
    }
    Ok(MeltProfile {
        thickness,
        lowest,
        highest,
    })
}

/// The sub-interval of `[x0, x1]` where the linear interpolant from `t0` to `t1` is at or above
/// `threshold` (empty as `(x, x)`).
fn hot_part(x0: f64, t0: f64, x1: f64, t1: f64, threshold: f64) -> (f64, f64) {
    match (t0 >= threshold, t1 >= threshold) {
        (true, true) => (x0, x1),
        (false, false) => (x0, x0),
        (true, false) => (x0, x0 + (x1 - x0) * (t0 - threshold) / (t0 - t1)),
        (false, true) => (x0 + (x1 - x0) * (threshold - t0) / (t1 - t0), x1),
    }
}

/// Accumulates, per cell or node, the time spent at or above a threshold temperature, with the
/// temperature linear in time within each step (exact for a linear history).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimeAbove {
    /// The threshold temperature (K).
    pub threshold: f64,
    /// Time at or above the threshold per entry (s).
    pub time: Vec<f64>,
    /// Time during which at least one entry was at or above the threshold (s).
    pub any_time: f64,
}

impl TimeAbove {
    /// A zeroed accumulator for `n` entries.
    pub fn new(threshold: f64, n: usize) -> TimeAbove {
        TimeAbove {
            threshold,
            time: vec![0.0; n],
            any_time: 0.0,
        }
    }

    /// Adds a step of `dt` (s) from temperatures `before` to `after` (K).
    ///
    /// Within the step an entry is hot over `[0, f Δt]` (cooling through the threshold), over
    /// `[(1 − f) Δt, Δt]` (heating through it) or the whole step, so the union over all
    /// entries is `min(Δt, max f_start + max f_end)` exactly.
    pub fn accumulate(&mut self, before: &[f64], after: &[f64], dt: f64) -> Result<()> {
        check_dt(dt)?;
        check_len("before", self.time.len(), before.len())?;
        check_len("after", self.time.len(), after.len())?;
        let th = self.threshold;
        let (start, end) = self
            .time
            .par_iter_mut()
            .zip(before.par_iter().zip(after.par_iter()))
            .map(|(acc, (&t0, &t1))| {
                let (s, e) = match (t0 >= th, t1 >= th) {
                    (true, true) => (1.0, 1.0),
                    (false, false) => (0.0, 0.0),
                    (true, false) => ((t0 - th) / (t0 - t1), 0.0),
                    (false, true) => (0.0, (t1 - th) / (t1 - t0)),
                };
                *acc += if s == 1.0 { dt } else { (s + e) * dt };
                (s, e)
            })
            .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)));
        self.any_time += dt * (start + end).min(1.0);
        Ok(())
    }

    /// Longest time any single entry spent at or above the threshold (s).
    pub fn max_time(&self) -> f64 {
        self.time.iter().copied().fold(0.0, f64::max)
    }
}

/// Largest value and its index (`None` for an empty slice or when every value is masked out).
pub fn max_temperature(temperature: &[f64], mask: Option<&[bool]>) -> Option<(usize, f64)> {
    temperature
        .iter()
        .enumerate()
        .filter(|(i, _)| mask.is_none_or(|m| m.get(*i).copied().unwrap_or(false)))
        .fold(None, |best: Option<(usize, f64)>, (i, &t)| match best {
            Some((_, bt)) if bt >= t => best,
            _ => Some((i, t)),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn volume_above_counts_only_hot_material() {
        let grid = RectilinearGrid::uniform([2, 1, 2], [0.0; 3], [2.0, 1.0, 2.0]);
        let t = [700.0, 500.0, 650.0, 614.0];
        let phi = [1.0, 1.0, 0.5, 0.0];
        assert_eq!(grid_volume_above(&grid, &t, &phi, 614.0).unwrap(), 1.5);
        assert_eq!(volume_above(&t, &[1.0, 2.0, 3.0, 4.0], 614.0).unwrap(), 8.0);
    }

    #[test]
    fn hot_zone_thickness_of_a_linear_profile_is_exact() {
        // Material in z < 8 (cells 0..8), void above; T = 600 + 10 z rises towards the surface.
        let grid = RectilinearGrid::uniform([1, 1, 10], [0.0; 3], [1.0, 1.0, 10.0]);
        let phi: Vec<f64> = (0..10).map(|k| if k < 8 { 1.0 } else { 0.0 }).collect();
        let t: Vec<f64> = (0..10).map(|k| 600.0 + 10.0 * (k as f64 + 0.5)).collect();
        let p = melt_profile(&grid, &t, &phi, 2, (0, 0), 642.0, 0.5).unwrap();
        // Crossing at z = 4.2; hot up to the material surface z = 8.
        assert!((p.thickness - 3.8).abs() < 1e-12, "{p:?}");
        assert!((p.lowest.unwrap() - 4.2).abs() < 1e-12);
        assert_eq!(p.highest, Some(8.0));
        let none = melt_profile(&grid, &t, &phi, 2, (0, 0), 1000.0, 0.5).unwrap();
        assert_eq!((none.thickness, none.lowest), (0.0, None));
    }

    #[test]
    fn time_above_is_exact_for_linear_histories() {
        // Entry 0 cools linearly from 700 to 500 K over 4 steps of 1 s, entry 1 heats 600 -> 620.
        let mut acc = TimeAbove::new(614.0, 2);
        let t = |s: f64| [700.0 - 50.0 * s, 600.0 + 5.0 * s];
        for s in 0..4 {
            acc.accumulate(&t(s as f64), &t(s as f64 + 1.0), 1.0)
                .unwrap();
        }
        assert!((acc.time[0] - 86.0 / 50.0).abs() < 1e-12);
        assert!((acc.time[1] - (4.0 - 14.0 / 5.0)).abs() < 1e-12);
        // Hot somewhere from 0 to 1.72 s and from 2.8 s to 4 s.
        assert!(
            (acc.any_time - (1.72 + 1.2)).abs() < 1e-12,
            "{}",
            acc.any_time
        );
        assert!((acc.max_time() - 1.72).abs() < 1e-12);
    }

    #[test]
    fn max_temperature_respects_the_mask() {
        let t = [300.0, 900.0, 500.0];
        assert_eq!(max_temperature(&t, None), Some((1, 900.0)));
        assert_eq!(
            max_temperature(&t, Some(&[true, false, true])),
            Some((2, 500.0))
        );
        assert_eq!(max_temperature(&[], None), None);
    }
}
