//! The explicit cell-centred conduction step shared by the 3D grid ([`crate::grid_conduction`])
//! and the r–z grid ([`crate::rz_conduction`]): the two differ only in their geometry (the
//! faces of a cell, their conductances and the cell volumes), given by [`CellGeometry`].
//!
//! Per cell `H_i^{n+1} = H_i^n + Δt [Σ_f G_f (T_j − T_i) + Σ_b G_b (T_b − T_i)]` (Patankar,
//! "Numerical heat transfer and fluid flow", 1980, ch. 4), stable for
//! `Δt ≤ min_i C_i / (Σ_f G_f + Σ_b G_b)`.

use rayon::prelude::*;

use crate::error::{Result, ThermalError, check_dt, check_finite, check_len};
use crate::properties::{
    MAX_MATERIALS, ThermalMaterial, mixture_capacity, mixture_enthalpy, mixture_heat,
};

/// The content of the grid cells for one material: volume fraction per cell and, optionally,
/// the current density per cell (the material's reference density when `None`).
#[derive(Clone, Copy, Debug)]
pub struct MaterialField<'a> {
    /// Volume fraction φ_m per cell (–).
    pub volume_fraction: &'a [f64],
    /// Density ρ_m per cell (kg/m³), or `None` for [`ThermalMaterial::density`].
    pub density: Option<&'a [f64]>,
}

/// What an explicit grid step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridStepReport {
    /// Heat that entered the grid through fixed-temperature faces during the step (J).
    pub boundary_heat: f64,
    /// Largest stable step for the state at the start of the step (s).
    pub stable_dt: f64,
}

/// A conductance from one cell to a neighbour or to a fixed outer face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Link {
    /// No heat flows.
    None,
    /// To cell `j` through conductance `g` (W/K).
    Cell { g: f64, j: usize },
    /// To a face at temperature `t` (K) through conductance `g` (W/K).
    Boundary { g: f64, t: f64 },
}

/// The geometry of a cell-centred grid as the explicit step sees it.
pub(crate) trait CellGeometry: Sync {
    /// The conductances of one cell's faces (an array of [`Link`]s).
    type Links: IntoIterator<Item = Link>;
    /// Number of cells.
    fn cell_count(&self) -> usize;
    /// The materials, in field order.
    fn materials(&self) -> &[ThermalMaterial];
    /// Checks the number and the lengths of the material fields.
    fn check_fields(&self, fields: &[MaterialField<'_>]) -> Result<()>;
    /// Conductivity `Σ_m φ_m k_m` of cell `c` (W/(m·K)), `0` for a void cell.
    fn conductivity(&self, fields: &[MaterialField<'_>], c: usize) -> f64;
    /// Masses `φ_m ρ_m V` of the materials of cell `c` (kg); `None` for a void cell.
    fn masses(&self, fields: &[MaterialField<'_>], c: usize) -> Option<[f64; MAX_MATERIALS]>;
    /// Conductances of the faces of cell `c`; `k` holds every cell's conductivity.
    fn conductances(&self, k: &[f64], c: usize) -> Self::Links;
}

/// Scratch of the explicit step, reduced per block of `block` consecutive cells (a z-plane of
/// the 3D grid, a row of the r–z grid) in block order, so results do not depend on threads.
#[derive(Clone, Debug)]
pub(crate) struct CellScratch {
    /// Cells per block.
    block: usize,
    /// Cell conductivity `Σ φ_m k_m` of the current step (W/(m·K)).
    conductivity: Vec<f64>,
    /// New temperatures (K).
    next: Vec<f64>,
    /// Boundary heat per block (J).
    block_heat: Vec<f64>,
    /// Smallest stable step per block (s).
    block_dt: Vec<f64>,
    /// First non-finite cell per block (`usize::MAX` if none).
    block_bad: Vec<usize>,
}

impl CellScratch {
    /// Scratch for `cells` cells in blocks of `block` cells (`block` divides `cells`).
    pub fn new(cells: usize, block: usize) -> CellScratch {
        let blocks = cells / block.max(1);
        CellScratch {
            block,
            conductivity: vec![0.0; cells],
            next: vec![0.0; cells],
            block_heat: vec![0.0; blocks],
            block_dt: vec![0.0; blocks],
            block_bad: vec![usize::MAX; blocks],
        }
    }

    /// One explicit step of length `dt` (s): updates `temperature` (K, per cell) in place.
    pub fn step<G: CellGeometry>(
        &mut self,
        geo: &G,
        fields: &[MaterialField<'_>],
        temperature: &mut [f64],
        dt: f64,
    ) -> Result<GridStepReport> {
        check_dt(dt)?;
        let report = self.run(geo, fields, temperature, Some(dt))?;
        temperature
            .par_iter_mut()
            .zip(self.next.par_iter())
            .for_each(|(t, n)| *t = *n);
        Ok(report)
    }

    /// Largest stable explicit step `min_i C_i / Σ G` for the given state (s).
    pub fn stable_time_step<G: CellGeometry>(
        &mut self,
        geo: &G,
        fields: &[MaterialField<'_>],
        temperature: &[f64],
    ) -> Result<f64> {
        self.run(geo, fields, temperature, None)
            .map(|r| r.stable_dt)
    }

    /// Computes the new temperatures into `self.next` (when `dt` is given) and the stable step.
    fn run<G: CellGeometry>(
        &mut self,
        geo: &G,
        fields: &[MaterialField<'_>],
        temperature: &[f64],
        dt: Option<f64>,
    ) -> Result<GridStepReport> {
        geo.check_fields(fields)?;
        check_len("temperature", geo.cell_count(), temperature.len())?;
        check_finite("cell", temperature)?;
        let block = self.block;
        self.conductivity
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, k)| *k = geo.conductivity(fields, c));
        let k = &self.conductivity;
        let t_now = temperature;
        let materials = geo.materials();
        self.next
            .par_chunks_mut(block)
            .zip(self.block_heat.par_iter_mut())
            .zip(self.block_dt.par_iter_mut())
            .zip(self.block_bad.par_iter_mut())
            .enumerate()
            .for_each(|(p, (((next, heat), sdt), bad))| {
                *heat = 0.0;
                *sdt = f64::INFINITY;
                *bad = usize::MAX;
                for (local, out) in next.iter_mut().enumerate() {
                    let c = p * block + local;
                    let ti = t_now[c];
                    *out = ti;
                    let Some(masses) = geo.masses(fields, c) else {
                        continue;
                    };
                    let mut flow = 0.0;
                    let mut boundary = 0.0;
                    let mut g_sum = 0.0;
                    for link in geo.conductances(k, c) {
                        match link {
                            Link::None => {}
                            Link::Cell { g, j } => {
                                flow += g * (t_now[j] - ti);
                                g_sum += g;
                            }
                            Link::Boundary { g, t } => {
                                boundary += g * (t - ti);
                                g_sum += g;
                            }
                        }
                    }
                    let cap = mixture_capacity(materials, &masses, ti);
                    if g_sum > 0.0 {
                        *sdt = sdt.min(cap / g_sum);
                    }
                    if let Some(dt) = dt {
                        *heat += boundary * dt;
                        let t2 = mixture_heat(materials, &masses, ti, (flow + boundary) * dt);
                        if !t2.is_finite() && *bad == usize::MAX {
                            *bad = c;
                        }
                        *out = t2;
                    }
                }
            });
        if let Some(&c) = self.block_bad.iter().find(|&&c| c != usize::MAX) {
            return Err(ThermalError::NonFiniteTemperature {
                location: "cell",
                index: c,
                value: self.next[c],
            });
        }
        let stable_dt = self.block_dt.iter().copied().fold(f64::INFINITY, f64::min);
        Ok(GridStepReport {
            boundary_heat: self.block_heat.iter().sum(),
            stable_dt,
        })
    }
}

/// Adds heat `heat[c]` (J) to each cell through its enthalpy; void cells ignore it and it is
/// returned as the lost heat (J).
pub(crate) fn add_heat<G: CellGeometry>(
    geo: &G,
    fields: &[MaterialField<'_>],
    temperature: &mut [f64],
    heat: &[f64],
) -> Result<f64> {
    geo.check_fields(fields)?;
    check_len("temperature", geo.cell_count(), temperature.len())?;
    check_len("heat", geo.cell_count(), heat.len())?;
    let mut lost = 0.0;
    for (c, (t, &q)) in temperature.iter_mut().zip(heat).enumerate() {
        if q == 0.0 {
            continue;
        }
        match geo.masses(fields, c) {
            Some(m) => *t = mixture_heat(geo.materials(), &m, *t, q),
            None => lost += q,
        }
    }
    check_finite("cell", temperature)?;
    Ok(lost)
}

/// Heat capacity `Σ_m M_m c_p,m(T)` of each cell (J/K) into `out`; `0` for void cells.
pub(crate) fn heat_capacity_into<G: CellGeometry>(
    geo: &G,
    fields: &[MaterialField<'_>],
    temperature: &[f64],
    out: &mut [f64],
) -> Result<()> {
    geo.check_fields(fields)?;
    check_len("temperature", geo.cell_count(), temperature.len())?;
    check_len("heat capacity", geo.cell_count(), out.len())?;
    let materials = geo.materials();
    out.par_iter_mut().enumerate().for_each(|(c, o)| {
        *o = geo
            .masses(fields, c)
            .map_or(0.0, |m| mixture_capacity(materials, &m, temperature[c]));
    });
    Ok(())
}

/// Total enthalpy `Σ_i Σ_m M_m h_m(T_i)` of the cells (J), summed in cell order.
pub(crate) fn total_enthalpy<G: CellGeometry>(
    geo: &G,
    fields: &[MaterialField<'_>],
    temperature: &[f64],
) -> Result<f64> {
    geo.check_fields(fields)?;
    check_len("temperature", geo.cell_count(), temperature.len())?;
    let materials = geo.materials();
    Ok((0..geo.cell_count())
        .filter_map(|c| {
            geo.masses(fields, c)
                .map(|m| mixture_enthalpy(materials, &m, temperature[c]))
        })
        .sum())
}
