//! Explicit heat conduction on the Eulerian r–z grid of the axisymmetric model: cell-centred
//! finite volumes on the rings of a graded [`RzGrid`] (Patankar, "Numerical heat transfer and
//! fluid flow", 1980, §4.6, cylindrical coordinates).
//!
//! Per ring `i` with enthalpy `H_i = Σ_m M_m h_m(T_i)`, `M_m = φ_m ρ_m V_i`,
//! `V_i = π (r_{i+1}² − r_i²) Δz` the volume of the whole ring, and neighbours `j` across faces
//! `f`:
//!
//! `H_i^{n+1} = H_i^n + Δt [Σ_f G_f (T_j − T_i) + Σ_b G_b (T_b − T_i)]`,
//! `G_f = A_f / (h_i / 2k_i + h_j / 2k_j)` with the ring face areas `A_f = 2π r_f Δz` (radial
//! faces) and `π (r_{i+1}² − r_i²)` (axial faces), `G_b = 2 k_i A_b / h_i` on a
//! fixed-temperature outer face, `0` on an insulated one. The axis `r = 0` is a face of zero
//! area: no condition is needed there and none can be set.
//!
//! As on the 3D grid ([`crate::grid_conduction`]) the cell conductivity is the
//! volume-fraction average `k_i = Σ_m φ_m k_m`, void adds nothing (a face next to a void cell
//! carries no heat), fluxes are antisymmetric to the bit (the total enthalpy changes only by
//! the boundary heat) and the new temperature is the root of the enthalpy. The step is
//! positive (and so stable) for `Δt ≤ min_i C_i / (Σ_f G_f + Σ_b G_b)`.

use coldspray_mesh::RzGrid;
use serde::{Deserialize, Serialize};

use crate::cell_kernel::{self, CellGeometry, CellScratch};
use crate::error::{Result, ThermalError, check_len};
use crate::grid_conduction::{
    FaceCondition, GridConductionSettings, GridStepReport, Link, MaterialField,
};
use crate::properties::{MAX_MATERIALS, ThermalMaterial};

/// One of the three outer faces of an r–z grid that can hold a condition (the fourth, the
/// axis, has no area).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RzFace {
    /// The outer cylinder `r = r_max`.
    RMax,
    /// The bottom `z = z_min`.
    ZMin,
    /// The top `z = z_max`.
    ZMax,
}

impl RzFace {
    /// All faces in storage order.
    pub const ALL: [RzFace; 3] = [RzFace::RMax, RzFace::ZMin, RzFace::ZMax];

    /// Position in [`RzBoundary::faces`].
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Thermal conditions of the outer faces of an r–z grid, in the order of [`RzFace::ALL`].
/// Default: all insulated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RzBoundary {
    /// Conditions of `[r_max, z_min, z_max]`.
    pub faces: [FaceCondition; 3],
}

impl RzBoundary {
    /// Every face insulated.
    pub fn insulated() -> RzBoundary {
        RzBoundary::default()
    }

    /// This boundary with `face` set to `condition`.
    pub fn with(mut self, face: RzFace, condition: FaceCondition) -> RzBoundary {
        self.faces[face.index()] = condition;
        self
    }

    /// The condition of `face`.
    #[inline]
    pub fn get(&self, face: RzFace) -> FaceCondition {
        self.faces[face.index()]
    }
}

/// Geometry and material data of the r–z grid, shared by the explicit and implicit kernels.
#[derive(Clone, Debug)]
pub(crate) struct RzGeometry {
    /// Cells `[nr, nz]`.
    pub n: [usize; 2],
    /// Node radii (m).
    pub r: Vec<f64>,
    /// Cell widths `[Δr_i, Δz_k]` (m).
    pub h: [Vec<f64>; 2],
    /// Annular area `π (r_{i+1}² − r_i²)` per column (m²).
    pub ring: Vec<f64>,
    pub materials: Vec<ThermalMaterial>,
    pub boundary: RzBoundary,
    pub min_fraction: f64,
}

impl RzGeometry {
    pub fn new(
        grid: &RzGrid,
        materials: Vec<ThermalMaterial>,
        boundary: RzBoundary,
        settings: GridConductionSettings,
    ) -> Result<RzGeometry> {
        if materials.len() > MAX_MATERIALS {
            return Err(ThermalError::TooManyMaterials {
                count: materials.len(),
                max: MAX_MATERIALS,
            });
        }
        for m in &materials {
            m.validate()?;
        }
        if !(settings.min_volume_fraction > 0.0 && settings.min_volume_fraction < 1.0) {
            return Err(ThermalError::InvalidParameter {
                field: "min_volume_fraction",
                value: settings.min_volume_fraction,
                allowed: "0 < value < 1",
            });
        }
        for c in boundary.faces {
            if let FaceCondition::FixedTemperature(t) = c
                && !(t.is_finite() && t > 0.0)
            {
                return Err(ThermalError::InvalidParameter {
                    field: "fixed face temperature",
                    value: t,
                    allowed: "positive and finite (K)",
                });
            }
        }
        if let Some(d) = (0..2).find(|&d| grid.axis(d).len() < 2) {
            return Err(ThermalError::InvalidParameter {
                field: "r-z grid node coordinates along an axis",
                value: grid.axis(d).len() as f64,
                allowed: "at least two (one cell) along r and z",
            });
        }
        if grid.r[0] != 0.0 {
            return Err(ThermalError::InvalidParameter {
                field: "r-z grid first node radius",
                value: grid.r[0],
                allowed: "0 (the axis)",
            });
        }
        let n = grid.cells();
        let mut h: [Vec<f64>; 2] = Default::default();
        for (d, hd) in h.iter_mut().enumerate() {
            *hd = (0..n[d]).map(|i| grid.spacing(d, i)).collect();
            if let Some(&bad) = hd.iter().find(|&&w| !(w > 0.0 && w.is_finite())) {
                return Err(ThermalError::InvalidParameter {
                    field: "r-z grid spacing",
                    value: bad,
                    allowed: "strictly increasing node coordinates",
                });
            }
        }
        let ring = (0..n[0]).map(|i| grid.axial_face_area(i)).collect();
        Ok(RzGeometry {
            n,
            r: grid.r.clone(),
            h,
            ring,
            materials,
            boundary,
            min_fraction: settings.min_volume_fraction,
        })
    }

    #[inline]
    pub fn cell_count(&self) -> usize {
        self.n[0] * self.n[1]
    }

    /// `(i, k)` of cell `c`.
    #[inline]
    pub fn ik(&self, c: usize) -> [usize; 2] {
        [c % self.n[0], c / self.n[0]]
    }

    /// Volume of the ring of cell `c` (m³).
    #[inline]
    pub fn volume(&self, c: usize) -> f64 {
        let [i, k] = self.ik(c);
        self.ring[i] * self.h[1][k]
    }

    pub fn check_fields(&self, fields: &[MaterialField<'_>]) -> Result<()> {
        check_len("material fields", self.materials.len(), fields.len())?;
        let n = self.cell_count();
        for f in fields {
            check_len("volume_fraction", n, f.volume_fraction.len())?;
            if let Some(d) = f.density {
                check_len("density", n, d.len())?;
            }
        }
        Ok(())
    }

    /// Conductivity `Σ_m φ_m k_m` of cell `c` (W/(m·K)), `0` for a void cell.
    #[inline]
    pub fn conductivity(&self, fields: &[MaterialField<'_>], c: usize) -> f64 {
        let mut phi = 0.0;
        let mut k = 0.0;
        for (m, f) in self.materials.iter().zip(fields) {
            let p = f.volume_fraction[c];
            if p > 0.0 {
                phi += p;
                k += p * m.conductivity;
            }
        }
        if phi < self.min_fraction { 0.0 } else { k }
    }

    /// Masses `φ_m ρ_m V` of the materials of ring `c` (kg); `None` for a void cell.
    #[inline]
    pub fn masses(&self, fields: &[MaterialField<'_>], c: usize) -> Option<[f64; MAX_MATERIALS]> {
        let v = self.volume(c);
        let mut out = [0.0; MAX_MATERIALS];
        let mut phi = 0.0;
        for (m, (mat, f)) in self.materials.iter().zip(fields).enumerate() {
            let p = f.volume_fraction[c];
            if p > 0.0 {
                phi += p;
                let rho = f.density.map_or(mat.density, |d| d[c]);
                out[m] = p * rho.max(0.0) * v;
            }
        }
        if phi < self.min_fraction {
            None
        } else {
            Some(out)
        }
    }

    /// Conductances of cell `c` in the order `[r−, r+, z−, z+]` (`r−` is none on the axis),
    /// outer faces as [`Link::Boundary`]. `k` holds every cell's conductivity.
    #[inline]
    pub fn conductances(&self, k: &[f64], c: usize) -> [Link; 4] {
        let [i, kz] = self.ik(c);
        let ki = k[c];
        let mut out = [Link::None; 4];
        if ki == 0.0 {
            return out;
        }
        let two_pi = 2.0 * std::f64::consts::PI;
        let dz = self.h[1][kz];
        let pair = |area: f64, hi: f64, j: usize, hj: f64| {
            let kj = k[j];
            if kj == 0.0 {
                Link::None
            } else {
                Link::Cell {
                    g: 2.0 * area * (ki * kj) / (hi * kj + hj * ki),
                    j,
                }
            }
        };
        let fixed = |slot: usize, area: f64, hi: f64| match self.boundary.faces[slot] {
            FaceCondition::Insulated => Link::None,
            FaceCondition::FixedTemperature(tb) => Link::Boundary {
                g: 2.0 * ki * area / hi,
                t: tb,
            },
        };
        let dr = self.h[0][i];
        if i > 0 {
            out[0] = pair(two_pi * self.r[i] * dz, dr, c - 1, self.h[0][i - 1]);
        }
        let outer = two_pi * self.r[i + 1] * dz;
        out[1] = if i + 1 == self.n[0] {
            fixed(RzFace::RMax.index(), outer, dr)
        } else {
            pair(outer, dr, c + 1, self.h[0][i + 1])
        };
        let nr = self.n[0];
        let ring = self.ring[i];
        out[2] = if kz == 0 {
            fixed(RzFace::ZMin.index(), ring, dz)
        } else {
            pair(ring, dz, c - nr, self.h[1][kz - 1])
        };
        out[3] = if kz + 1 == self.n[1] {
            fixed(RzFace::ZMax.index(), ring, dz)
        } else {
            pair(ring, dz, c + nr, self.h[1][kz + 1])
        };
        out
    }
}

impl CellGeometry for RzGeometry {
    type Links = [Link; 4];
    #[inline]
    fn cell_count(&self) -> usize {
        RzGeometry::cell_count(self)
    }
    #[inline]
    fn materials(&self) -> &[ThermalMaterial] {
        &self.materials
    }
    #[inline]
    fn check_fields(&self, fields: &[MaterialField<'_>]) -> Result<()> {
        RzGeometry::check_fields(self, fields)
    }
    #[inline]
    fn conductivity(&self, fields: &[MaterialField<'_>], c: usize) -> f64 {
        RzGeometry::conductivity(self, fields, c)
    }
    #[inline]
    fn masses(&self, fields: &[MaterialField<'_>], c: usize) -> Option<[f64; MAX_MATERIALS]> {
        RzGeometry::masses(self, fields, c)
    }
    #[inline]
    fn conductances(&self, k: &[f64], c: usize) -> [Link; 4] {
        RzGeometry::conductances(self, k, c)
    }
}

/// Explicit conduction on an r–z grid; owns its scratch, so a step never allocates.
#[derive(Clone, Debug)]
pub struct RzGridConduction {
    geo: RzGeometry,
    /// Scratch of the step, reduced per row of constant `z` in order.
    scratch: CellScratch,
}

impl RzGridConduction {
    /// A solver for `grid` holding `materials` (in the order of the fields passed to the step).
    pub fn new(
        grid: &RzGrid,
        materials: Vec<ThermalMaterial>,
        boundary: RzBoundary,
        settings: GridConductionSettings,
    ) -> Result<RzGridConduction> {
        let geo = RzGeometry::new(grid, materials, boundary, settings)?;
        let scratch = CellScratch::new(geo.cell_count(), geo.n[0]);
        Ok(RzGridConduction { geo, scratch })
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.geo.cell_count()
    }

    /// The materials, in field order.
    pub fn materials(&self) -> &[ThermalMaterial] {
        &self.geo.materials
    }

    /// The outer-face conditions.
    pub fn boundary(&self) -> &RzBoundary {
        &self.geo.boundary
    }

    /// Replaces the outer-face conditions.
    pub fn set_boundary(&mut self, boundary: RzBoundary) {
        self.geo.boundary = boundary;
    }

    /// Volume of each ring (m³) into `out` (the volumes the masses use).
    pub fn cell_volumes_into(&self, out: &mut [f64]) -> Result<()> {
        check_len("cell volume", self.geo.cell_count(), out.len())?;
        for (c, o) in out.iter_mut().enumerate() {
            *o = self.geo.volume(c);
        }
        Ok(())
    }

    /// One explicit step of length `dt` (s): updates `temperature` (K, per cell) in place.
    pub fn step(
        &mut self,
        fields: &[MaterialField<'_>],
        temperature: &mut [f64],
        dt: f64,
    ) -> Result<GridStepReport> {
        self.scratch.step(&self.geo, fields, temperature, dt)
    }

    /// Largest stable explicit step `min_i C_i / Σ G` for the given state (s).
    pub fn stable_time_step(
        &mut self,
        fields: &[MaterialField<'_>],
        temperature: &[f64],
    ) -> Result<f64> {
        self.scratch
            .stable_time_step(&self.geo, fields, temperature)
    }

    /// Adds heat `heat[c]` (J) to each ring through its enthalpy (plastic work, friction or gap
    /// heat); void cells ignore it and it is returned as the lost heat (J).
    pub fn add_heat(
        &self,
        fields: &[MaterialField<'_>],
        temperature: &mut [f64],
        heat: &[f64],
    ) -> Result<f64> {
        cell_kernel::add_heat(&self.geo, fields, temperature, heat)
    }

    /// Heat capacity `Σ_m M_m c_p,m(T)` of each ring (J/K) into `out`; `0` for void cells.
    pub fn heat_capacity_into(
        &self,
        fields: &[MaterialField<'_>],
        temperature: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        cell_kernel::heat_capacity_into(&self.geo, fields, temperature, out)
    }

    /// Total enthalpy `Σ_i Σ_m M_m h_m(T_i)` of the grid's rings (J, the whole body of
    /// revolution), summed in cell order.
    pub fn total_enthalpy(&self, fields: &[MaterialField<'_>], temperature: &[f64]) -> Result<f64> {
        cell_kernel::total_enthalpy(&self.geo, fields, temperature)
    }
}

#[cfg(test)]
mod tests;
