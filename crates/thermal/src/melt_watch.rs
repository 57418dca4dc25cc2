//! A grid's temperature field followed over a run for its melt: the time each cell spends
//! at or above the melting temperature and the glass transition, the hottest cell, the
//! largest melted volume at one time and the deepest melt along z.
//!
//! The watched field is the cell temperature where a cell is at least `hot_fraction` full of
//! the watched material and zero elsewhere, so that the traces of material a remap leaves in
//! a void cell neither melt nor count as the hottest. Times above a threshold are exact for
//! temperatures linear in time within each step ([`TimeAbove`]); the melted volume counts
//! the material's volume `φ V` of every watched cell at or above `T_m`; the melt depth is
//! the hot-zone thickness of each column of cells ([`melt_profile`]).

use coldspray_mesh::RectilinearGrid;
use rayon::prelude::*;

use crate::error::{Result, ThermalError, check_len};
use crate::melt::{TimeAbove, melt_profile};

/// What a [`MeltWatch`] has gathered, for a checkpoint.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeltState {
    /// Time above the melting temperature per cell.
    pub above_tm: TimeAbove,
    /// Time above the glass transition per cell, when there is one.
    pub above_tg: Option<TimeAbove>,
    /// Highest watched temperature so far (K).
    pub max_temperature: f64,
    /// Largest melted volume so far (m³).
    pub max_melted_volume: f64,
    /// Largest melt depth so far (m).
    pub max_melt_depth: f64,
    /// The watched field after the last step (K).
    pub watched: Vec<f64>,
}

/// Melt and thermal extremes of a grid's material, followed over a run (module
/// documentation).
#[derive(Clone, Debug)]
pub struct MeltWatch {
    /// Melting temperature of the material (K).
    pub tm: f64,
    /// Glass transition of the material (K), if it has one.
    pub tg: Option<f64>,
    hot_fraction: f64,
    above_tm: TimeAbove,
    above_tg: Option<TimeAbove>,
    /// Highest watched temperature (K): of a cell at least `hot_fraction` full.
    pub max_temperature: f64,
    /// Largest melted volume at one time (m³).
    pub max_melted_volume: f64,
    /// Largest melted thickness along z in any column of cells (m).
    pub max_melt_depth: f64,
    before: Vec<f64>,
    now: Vec<f64>,
}

impl MeltWatch {
    /// Starts watching the cell temperatures `temperature` (K) of a material with volume
    /// fraction `fraction` per cell, melting at `tm` with a glass transition `tg`; cells
    /// less than `hot_fraction` full are not watched.
    pub fn new(
        tm: f64,
        tg: Option<f64>,
        hot_fraction: f64,
        fraction: &[f64],
        temperature: &[f64],
    ) -> Result<MeltWatch> {
        let n = fraction.len();
        check_len("watched temperature", n, temperature.len())?;
        let mut w = MeltWatch {
            tm,
            tg,
            hot_fraction,
            above_tm: TimeAbove::new(tm, n),
            above_tg: tg.map(|t| TimeAbove::new(t, n)),
            max_temperature: f64::NEG_INFINITY,
            max_melted_volume: 0.0,
            max_melt_depth: 0.0,
            before: vec![0.0; n],
            now: vec![0.0; n],
        };
        w.fill(fraction, temperature);
        w.before.copy_from_slice(&w.now);
        w.max_temperature = w.hottest();
        Ok(w)
    }

    /// Longest time a cell spent at or above the melting temperature (s).
    pub fn time_above_tm(&self) -> f64 {
        self.above_tm.max_time()
    }

    /// Longest time a cell spent at or above the glass transition (s), if there is one.
    pub fn time_above_tg(&self) -> Option<f64> {
        self.above_tg.as_ref().map(TimeAbove::max_time)
    }

    /// Highest temperature of the watched field now (K; −∞ for an empty grid).
    pub fn hottest(&self) -> f64 {
        self.now.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// The watched field: cell temperatures at least `hot_fraction` full, zero elsewhere.
    fn fill(&mut self, fraction: &[f64], temperature: &[f64]) {
        let hot = self.hot_fraction;
        self.now
            .par_iter_mut()
            .zip(fraction.par_iter().zip(temperature.par_iter()))
            .for_each(|(o, (&f, &t))| *o = if f >= hot { t } else { 0.0 });
    }

    /// Moves the watched field on by a step of `dt` (s) to the cell temperatures
    /// `temperature` and adds the step to the times above `Tm` and `Tg`.
    pub fn advance(&mut self, fraction: &[f64], temperature: &[f64], dt: f64) -> Result<()> {
        check_len("watched fraction", self.now.len(), fraction.len())?;
        check_len("watched temperature", self.now.len(), temperature.len())?;
        std::mem::swap(&mut self.before, &mut self.now);
        self.fill(fraction, temperature);
        self.above_tm.accumulate(&self.before, &self.now, dt)?;
        if let Some(tg) = &mut self.above_tg {
            tg.accumulate(&self.before, &self.now, dt)?;
        }
        Ok(())
    }

    /// [`Self::advance`], then the hottest temperature and, when a cell melts, the melted
    /// volume (cell volumes `volume`, m³) join the extremes.
    pub fn step(
        &mut self,
        fraction: &[f64],
        temperature: &[f64],
        volume: &[f64],
        dt: f64,
    ) -> Result<()> {
        self.advance(fraction, temperature, dt)?;
        let tmax = self.hottest();
        self.max_temperature = self.max_temperature.max(tmax);
        if tmax >= self.tm {
            let melted = self.melted_volume(fraction, volume)?;
            self.max_melted_volume = self.max_melted_volume.max(melted);
        }
        Ok(())
    }

    /// The material's volume in the watched cells at or above `Tm` now (m³).
    pub fn melted_volume(&self, fraction: &[f64], volume: &[f64]) -> Result<f64> {
        check_len("watched fraction", self.now.len(), fraction.len())?;
        check_len("watched volume", self.now.len(), volume.len())?;
        Ok(self
            .now
            .iter()
            .zip(fraction)
            .zip(volume)
            .filter(|((t, _), _)| **t >= self.tm)
            // From +0: `Sum` of no terms is −0, which the history would print as "-0.0".
            .fold(0.0, |a, ((_, f), v)| a + f * v))
    }

    /// Largest melted thickness along z over the columns of cells of `grid` now (m);
    /// refreshes the running maximum (a pass over the grid).
    pub fn melt_depth(&mut self, grid: &RectilinearGrid, fraction: &[f64]) -> Result<f64> {
        if !self.now.iter().any(|&t| t >= self.tm) {
            return Ok(0.0);
        }
        let [nx, ny, _] = grid.cells();
        let mut depth: f64 = 0.0;
        for j in 0..ny {
            for i in 0..nx {
                let p = melt_profile(grid, &self.now, fraction, 2, (i, j), self.tm, 0.5)?;
                depth = depth.max(p.thickness);
            }
        }
        self.max_melt_depth = self.max_melt_depth.max(depth);
        Ok(depth)
    }

    /// What the watch has gathered.
    pub fn state(&self) -> MeltState {
        MeltState {
            above_tm: self.above_tm.clone(),
            above_tg: self.above_tg.clone(),
            max_temperature: self.max_temperature,
            max_melted_volume: self.max_melted_volume,
            max_melt_depth: self.max_melt_depth,
            watched: self.now.clone(),
        }
    }

    /// Takes up a gathered state of a watch of the same grid and material.
    pub fn restore(&mut self, state: MeltState) -> Result<()> {
        let n = self.now.len();
        check_len("melt state: watched temperatures", n, state.watched.len())?;
        check_len("melt state: time above Tm", n, state.above_tm.time.len())?;
        if let Some(t) = &state.above_tg {
            check_len("melt state: time above Tg", n, t.time.len())?;
        }
        if state.above_tg.is_some() != self.above_tg.is_some() {
            return Err(ThermalError::InvalidParameter {
                field: "melt state: time above Tg",
                value: f64::NAN,
                allowed: "present exactly when the material has a glass transition",
            });
        }
        self.above_tm = state.above_tm;
        self.above_tg = state.above_tg;
        self.max_temperature = state.max_temperature;
        self.max_melted_volume = state.max_melted_volume;
        self.max_melt_depth = state.max_melt_depth;
        self.now = state.watched;
        self.before.copy_from_slice(&self.now);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_watch_follows_the_full_cells_through_the_melting_point() {
        // Three cells, melting at 600 K: a full one heating through Tm, a half-full one
        // staying below, a trace (0.5 %) far above that must not count.
        let fraction = [1.0, 0.5, 0.005];
        let volume = [2.0, 3.0, 4.0];
        let mut w =
            MeltWatch::new(600.0, Some(420.0), 0.01, &fraction, &[590.0, 590.0, 700.0]).unwrap();
        assert_eq!(w.hottest(), 590.0);
        // Nothing melted is +0 m³, not −0.
        let none = w.melted_volume(&fraction, &volume).unwrap();
        assert!(none == 0.0 && none.is_sign_positive(), "{none}");
        assert_eq!(w.max_temperature, 590.0);
        w.step(&fraction, &[610.0, 590.0, 700.0], &volume, 1.0)
            .unwrap();
        // Linear from 590 to 610 K over 1 s: above 600 K for the second half.
        assert_eq!(w.time_above_tm(), 0.5);
        assert_eq!(w.time_above_tg(), Some(1.0));
        assert_eq!(w.max_temperature, 610.0);
        assert_eq!(w.max_melted_volume, 2.0);
        assert_eq!(w.melted_volume(&fraction, &volume).unwrap(), 2.0);
        // `advance` moves the times on but leaves the extremes.
        w.advance(&fraction, &[620.0, 605.0, 700.0], 1.0).unwrap();
        assert_eq!(w.time_above_tm(), 1.5);
        assert_eq!((w.max_temperature, w.max_melted_volume), (610.0, 2.0));
        assert_eq!(w.melted_volume(&fraction, &volume).unwrap(), 3.5);
        // The melt depth of a one-cell column of a 3 × 1 × 1 grid.
        let grid = RectilinearGrid::uniform([3, 1, 1], [0.0; 3], [3.0, 1.0, 1.0]);
        // Both hot cells are full and one cell high: 1 m of melt.
        assert_eq!(w.melt_depth(&grid, &fraction).unwrap(), 1.0);
        assert_eq!(w.max_melt_depth, 1.0);
    }

    #[test]
    fn a_restored_watch_goes_on_as_the_original() {
        let fraction = [1.0, 1.0];
        let volume = [1.0, 1.0];
        let mut a = MeltWatch::new(600.0, None, 0.01, &fraction, &[590.0, 300.0]).unwrap();
        a.step(&fraction, &[605.0, 300.0], &volume, 1.0).unwrap();
        let mut b = MeltWatch::new(600.0, None, 0.01, &fraction, &[300.0, 300.0]).unwrap();
        b.restore(a.state()).unwrap();
        for w in [&mut a, &mut b] {
            w.step(&fraction, &[615.0, 300.0], &volume, 1.0).unwrap();
        }
        assert_eq!(a.state(), b.state());
        let mut short = a.state();
        short.watched.pop();
        assert!(b.restore(short).is_err());
        let mut with_tg = a.state();
        with_tg.above_tg = Some(TimeAbove::new(420.0, 2));
        assert!(b.restore(with_tg).is_err());
    }
}
