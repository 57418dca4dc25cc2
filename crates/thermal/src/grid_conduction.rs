//! Explicit heat conduction on the Eulerian grid: cell-centred finite volumes on a graded
//! rectilinear grid (Patankar, "Numerical heat transfer and fluid flow", 1980, ch. 4).
//!
//! Per cell `i` with enthalpy `H_i = Σ_m M_m h_m(T_i)` and neighbours `j` across faces `f`:
//!
//! `H_i^{n+1} = H_i^n + Δt [Σ_f G_f (T_j − T_i) + Σ_b G_b (T_b − T_i)]`,
//! `G_f = A_f / (h_i / 2k_i + h_j / 2k_j)` (harmonic mean of the two half cells),
//! `G_b = 2 k_i A_b / h_i` on a fixed-temperature outer face, `0` on an insulated one.
//!
//! The cell conductivity is the volume-fraction average `k_i = Σ_m φ_m k_m`; void adds
//! nothing, so a face next to a void-only cell carries no heat. Fluxes are antisymmetric to the
//! bit, so the total enthalpy changes only by the boundary heat. The new temperature is the
//! exact root of the enthalpy (temperature-dependent `c_p` conserves enthalpy). Positivity
//! (and so stability) holds for `Δt ≤ min_i C_i / (Σ_f G_f + Σ_b G_b)`, which is
//! `ρ c_p h² / 6k` on a uniform grid.

use coldspray_mesh::RectilinearGrid;
use serde::{Deserialize, Serialize};

pub(crate) use crate::cell_kernel::Link;
use crate::cell_kernel::{self, CellGeometry, CellScratch};
pub use crate::cell_kernel::{GridStepReport, MaterialField};
use crate::error::{Result, ThermalError, check_len};
use crate::properties::{MAX_MATERIALS, ThermalMaterial};

/// Condition on one outer face of the grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaceCondition {
    /// No heat crosses the face (also a symmetry plane).
    #[default]
    Insulated,
    /// The face is held at this temperature (K).
    FixedTemperature(f64),
}

/// One of the six outer faces of a rectilinear grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GridFace {
    /// x = x_min.
    XMin,
    /// x = x_max.
    XMax,
    /// y = y_min.
    YMin,
    /// y = y_max.
    YMax,
    /// z = z_min.
    ZMin,
    /// z = z_max.
    ZMax,
}

impl GridFace {
    /// All faces in storage order.
    pub const ALL: [GridFace; 6] = [
        GridFace::XMin,
        GridFace::XMax,
        GridFace::YMin,
        GridFace::YMax,
        GridFace::ZMin,
        GridFace::ZMax,
    ];

    /// Position in [`GridBoundary::faces`].
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Thermal conditions of the six outer faces, in the order of [`GridFace::ALL`].
/// Default: all insulated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GridBoundary {
    /// Conditions of `[x_min, x_max, y_min, y_max, z_min, z_max]`.
    pub faces: [FaceCondition; 6],
}

impl GridBoundary {
    /// Every face insulated.
    pub fn insulated() -> GridBoundary {
        GridBoundary::default()
    }

    /// This boundary with `face` set to `condition`.
    pub fn with(mut self, face: GridFace, condition: FaceCondition) -> GridBoundary {
        self.faces[face.index()] = condition;
        self
    }

    /// The condition of `face`.
    #[inline]
    pub fn get(&self, face: GridFace) -> FaceCondition {
        self.faces[face.index()]
    }
}

/// Settings of the grid kernels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridConductionSettings {
    /// Cells whose total material volume fraction is below this are void: they neither
    /// conduct nor change temperature (–). Default `1e-6`.
    pub min_volume_fraction: f64,
}

impl Default for GridConductionSettings {
    fn default() -> Self {
        GridConductionSettings {
            min_volume_fraction: 1e-6,
        }
    }
}

/// Geometry and material data of the grid, shared by the explicit and implicit kernels.
#[derive(Clone, Debug)]
pub(crate) struct GridGeometry {
    pub n: [usize; 3],
    /// Cell widths per axis (m).
    pub h: [Vec<f64>; 3],
    pub materials: Vec<ThermalMaterial>,
    pub boundary: GridBoundary,
    pub min_fraction: f64,
}

impl GridGeometry {
    pub fn new(
        grid: &RectilinearGrid,
        materials: Vec<ThermalMaterial>,
        boundary: GridBoundary,
        settings: GridConductionSettings,
    ) -> Result<GridGeometry> {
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
        if let Some(d) = (0..3).find(|&d| grid.axis(d).len() < 2) {
            return Err(ThermalError::InvalidParameter {
                field: "grid node coordinates along an axis",
                value: grid.axis(d).len() as f64,
                allowed: "at least two (one cell) along every axis",
            });
        }
        let n = grid.cells();
        let mut h: [Vec<f64>; 3] = Default::default();
        for (d, hd) in h.iter_mut().enumerate() {
            *hd = (0..n[d]).map(|i| grid.spacing(d, i)).collect();
            if let Some(&bad) = hd.iter().find(|&&w| !(w > 0.0 && w.is_finite())) {
                return Err(ThermalError::InvalidParameter {
                    field: "grid spacing",
                    value: bad,
                    allowed: "strictly increasing node coordinates",
                });
            }
        }
        Ok(GridGeometry {
            n,
            h,
            materials,
            boundary,
            min_fraction: settings.min_volume_fraction,
        })
    }

    #[inline]
    pub fn cell_count(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// `(i, j, k)` of cell `c`.
    #[inline]
    pub fn ijk(&self, c: usize) -> [usize; 3] {
        let [nx, ny, _] = self.n;
        [c % nx, (c / nx) % ny, c / (nx * ny)]
    }

    #[inline]
    pub fn volume(&self, [i, j, k]: [usize; 3]) -> f64 {
        self.h[0][i] * self.h[1][j] * self.h[2][k]
    }

    /// Area of a face normal to axis `d` of cell `ijk` (m²).
    #[inline]
    pub fn face_area(&self, d: usize, ijk: [usize; 3]) -> f64 {
        let a = (d + 1) % 3;
        let b = (d + 2) % 3;
        self.h[a][ijk[a]] * self.h[b][ijk[b]]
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

    /// Masses `φ_m ρ_m V` of the materials of cell `c` (kg); `None` for a void cell.
    #[inline]
    pub fn masses(&self, fields: &[MaterialField<'_>], c: usize) -> Option<[f64; MAX_MATERIALS]> {
        let v = self.volume(self.ijk(c));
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

    /// Conductances to the six neighbours of cell `c` in the order `[x−, x+, y−, y+, z−, z+]`,
    /// with outer faces given as `(G_b, T_b)` pairs. `k` holds every cell's conductivity.
    #[inline]
    pub fn conductances(&self, k: &[f64], c: usize) -> [Link; 6] {
        let ijk = self.ijk(c);
        let stride = [1, self.n[0], self.n[0] * self.n[1]];
        let ki = k[c];
        let mut out = [Link::None; 6];
        if ki == 0.0 {
            return out;
        }
        for d in 0..3 {
            let hi = self.h[d][ijk[d]];
            let area = self.face_area(d, ijk);
            for (side, slot) in [(0usize, 2 * d), (1usize, 2 * d + 1)] {
                let at_edge = if side == 0 {
                    ijk[d] == 0
                } else {
                    ijk[d] + 1 == self.n[d]
                };
                out[slot] = if at_edge {
                    match self.boundary.faces[slot] {
                        FaceCondition::Insulated => Link::None,
                        FaceCondition::FixedTemperature(tb) => Link::Boundary {
                            g: 2.0 * ki * area / hi,
                            t: tb,
                        },
                    }
                } else {
                    let j = if side == 0 {
                        c - stride[d]
                    } else {
                        c + stride[d]
                    };
                    let kj = k[j];
                    if kj == 0.0 {
                        Link::None
                    } else {
                        let hj = self.h[d][if side == 0 { ijk[d] - 1 } else { ijk[d] + 1 }];
                        Link::Cell {
                            g: 2.0 * area * (ki * kj) / (hi * kj + hj * ki),
                            j,
                        }
                    }
                };
            }
        }
        out
    }
}

impl CellGeometry for GridGeometry {
    type Links = [Link; 6];
    #[inline]
    fn cell_count(&self) -> usize {
        GridGeometry::cell_count(self)
    }
    #[inline]
    fn materials(&self) -> &[ThermalMaterial] {
        &self.materials
    }
    #[inline]
    fn check_fields(&self, fields: &[MaterialField<'_>]) -> Result<()> {
        GridGeometry::check_fields(self, fields)
    }
    #[inline]
    fn conductivity(&self, fields: &[MaterialField<'_>], c: usize) -> f64 {
        GridGeometry::conductivity(self, fields, c)
    }
    #[inline]
    fn masses(&self, fields: &[MaterialField<'_>], c: usize) -> Option<[f64; MAX_MATERIALS]> {
        GridGeometry::masses(self, fields, c)
    }
    #[inline]
    fn conductances(&self, k: &[f64], c: usize) -> [Link; 6] {
        GridGeometry::conductances(self, k, c)
    }
}

/// Explicit conduction on a rectilinear grid; owns its scratch, so a step never allocates.
#[derive(Clone, Debug)]
pub struct GridConduction {
    geo: GridGeometry,
    /// Scratch of the step, reduced per z-plane in order.
    scratch: CellScratch,
}

impl GridConduction {
    /// A solver for `grid` holding `materials` (in the order of the fields passed to the step).
    pub fn new(
        grid: &RectilinearGrid,
        materials: Vec<ThermalMaterial>,
        boundary: GridBoundary,
        settings: GridConductionSettings,
    ) -> Result<GridConduction> {
        let geo = GridGeometry::new(grid, materials, boundary, settings)?;
        let scratch = CellScratch::new(geo.cell_count(), geo.n[0] * geo.n[1]);
        Ok(GridConduction { geo, scratch })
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
    pub fn boundary(&self) -> &GridBoundary {
        &self.geo.boundary
    }

    /// Replaces the outer-face conditions.
    pub fn set_boundary(&mut self, boundary: GridBoundary) {
        self.geo.boundary = boundary;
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

    /// Adds heat `heat[c]` (J) to each cell through its enthalpy (plastic work, friction or gap
    /// heat deposited by the driver); void cells ignore it and it is returned as the lost heat (J).
    pub fn add_heat(
        &self,
        fields: &[MaterialField<'_>],
        temperature: &mut [f64],
        heat: &[f64],
    ) -> Result<f64> {
        cell_kernel::add_heat(&self.geo, fields, temperature, heat)
    }

    /// Heat capacity `Σ_m M_m c_p,m(T)` of each cell (J/K) into `out`; `0` for void cells.
    pub fn heat_capacity_into(
        &self,
        fields: &[MaterialField<'_>],
        temperature: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        cell_kernel::heat_capacity_into(&self.geo, fields, temperature, out)
    }

    /// Total enthalpy `Σ_i Σ_m M_m h_m(T_i)` of the grid (J), relative to the datum of the
    /// materials' enthalpy; summed in cell order.
    pub fn total_enthalpy(&self, fields: &[MaterialField<'_>], temperature: &[f64]) -> Result<f64> {
        cell_kernel::total_enthalpy(&self.geo, fields, temperature)
    }
}

#[cfg(test)]
mod tests;
