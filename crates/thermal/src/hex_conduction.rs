//! Explicit heat conduction in a Lagrangian body of 8-node hexahedra: nodal temperatures,
//! lumped (row-sum) heat capacity and the conductance matrix of the trilinear brick
//! integrated by 2 × 2 × 2 Gauss quadrature on the current geometry (Hughes, "The finite
//! element method", 2000, §1.16 and §8.6):
//!
//! `K_ab = Σ_g w_g det J_g k ∇N_a·∇N_b`,  `M_a = Σ_e ρ V_e⁰ / 8`,
//! `H_a^{n+1} = H_a^n − Δt Σ_b K_ab T_b^n`  with `H_a = M_a h(T_a)`.
//!
//! Full integration is used because the one-point (centroid) conductance of a brick has
//! four zero-energy temperature modes (the hourglass patterns `ξη, ηζ, ζξ, ξηζ`, whose gradient
//! vanishes at the centroid): they would neither diffuse nor be controlled, and a
//! checkerboard from element-wise plastic heating would persist. The 2 × 2 × 2 rule is exact
//! for parallelepipeds and rank-complete (only the constant mode is free).
//!
//! The element kernel returns its stable step from Gershgorin's bound on `M⁻¹K`:
//! `Δt ≤ 2 min_a M_a c_p(T_a) / Σ_b |K_ab|` (`3ρc_p h²/8k` on a cube mesh).
//!
//! Element ↔ node transfers (the solid solver keeps one temperature per element):
//! element heat is split equally to the eight nodes (the same split as the lumped mass), and
//! an element's temperature is the one whose specific enthalpy is the mean of its nodes'.
//! Both conserve the total enthalpy exactly:
//! `Σ_e m_e h(T_e) = Σ_e m_e/8 Σ_a h(T_a) = Σ_a M_a h(T_a)`.

use coldspray_mesh::{HEX_NATURAL, HexMesh};
use rayon::prelude::*;

use crate::error::{Result, ThermalError, check_finite, check_len};
use crate::nodal_kernel::{NodalCore, check_elements};
use crate::properties::ThermalMaterial;

const G: f64 = 0.577_350_269_189_625_8;

/// Shape-function derivatives `∂N_a/∂ξ` at the eight Gauss points `(±1/√3)³`.
fn gauss_derivatives() -> [[[f64; 3]; 8]; 8] {
    let mut out = [[[0.0; 3]; 8]; 8];
    for (g, row) in out.iter_mut().enumerate() {
        let p = [
            HEX_NATURAL[g][0] * G,
            HEX_NATURAL[g][1] * G,
            HEX_NATURAL[g][2] * G,
        ];
        for (a, d) in row.iter_mut().enumerate() {
            let [xa, ya, za] = HEX_NATURAL[a];
            d[0] = 0.125 * xa * (1.0 + ya * p[1]) * (1.0 + za * p[2]);
            d[1] = 0.125 * ya * (1.0 + xa * p[0]) * (1.0 + za * p[2]);
            d[2] = 0.125 * za * (1.0 + xa * p[0]) * (1.0 + ya * p[1]);
        }
    }
    out
}

/// Conductance matrix of one brick, `K_ab = Σ_g det J_g k ∇N_a·∇N_b` (W/K), or the Gauss
/// point and Jacobian of the first point with `det J ≤ 0`.
pub(crate) fn element_conductance(
    dn: &[[[f64; 3]; 8]; 8],
    x: &[[f64; 3]; 8],
    k: f64,
) -> std::result::Result<[[f64; 8]; 8], (usize, f64)> {
    let mut ke = [[0.0; 8]; 8];
    for (g, dg) in dn.iter().enumerate() {
        // J_ij = ∂x_i/∂ξ_j.
        let mut j = [[0.0; 3]; 3];
        for a in 0..8 {
            for i in 0..3 {
                for c in 0..3 {
                    j[i][c] += x[a][i] * dg[a][c];
                }
            }
        }
        let cof = [
            [
                j[1][1] * j[2][2] - j[1][2] * j[2][1],
                j[1][2] * j[2][0] - j[1][0] * j[2][2],
                j[1][0] * j[2][1] - j[1][1] * j[2][0],
            ],
            [
                j[0][2] * j[2][1] - j[0][1] * j[2][2],
                j[0][0] * j[2][2] - j[0][2] * j[2][0],
                j[0][1] * j[2][0] - j[0][0] * j[2][1],
            ],
            [
                j[0][1] * j[1][2] - j[0][2] * j[1][1],
                j[0][2] * j[1][0] - j[0][0] * j[1][2],
                j[0][0] * j[1][1] - j[0][1] * j[1][0],
            ],
        ];
        let det = j[0][0] * cof[0][0] + j[0][1] * cof[0][1] + j[0][2] * cof[0][2];
        if det.is_nan() || det <= 0.0 {
            return Err((g, det));
        }
        // ∇N_a = J^{-T} ∂N_a/∂ξ, J^{-T} = cof / det.
        let mut grad = [[0.0; 3]; 8];
        for a in 0..8 {
            for i in 0..3 {
                grad[a][i] =
                    (cof[i][0] * dg[a][0] + cof[i][1] * dg[a][1] + cof[i][2] * dg[a][2]) / det;
            }
        }
        let w = k * det;
        for a in 0..8 {
            for b in a..8 {
                let v = w
                    * (grad[a][0] * grad[b][0] + grad[a][1] * grad[b][1] + grad[a][2] * grad[b][2]);
                ke[a][b] += v;
            }
        }
    }
    for a in 0..8 {
        for b in 0..a {
            ke[a][b] = ke[b][a];
        }
    }
    Ok(ke)
}

/// What an explicit hex step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HexStepReport {
    /// Heat that entered the body through fixed-temperature nodes during the step (J).
    pub boundary_heat: f64,
    /// Largest stable step for the geometry and state at the start of the step (s).
    pub stable_dt: f64,
}

/// Explicit conduction in one hexahedral body of one material; owns its scratch.
#[derive(Clone, Debug)]
pub struct HexConduction {
    /// Masses, adjacency, fixed nodes and scratch.
    core: NodalCore<8>,
    dn: [[[f64; 3]; 8]; 8],
}

impl HexConduction {
    /// A solver for `mesh` (reference geometry, which fixes the masses) of one `material`.
    pub fn new(mesh: &HexMesh, material: ThermalMaterial) -> Result<HexConduction> {
        material.validate()?;
        let n = mesh.nodes.len();
        check_elements(&mesh.elements, n)?;
        let dn = gauss_derivatives();
        let mut element_mass = Vec::with_capacity(mesh.elements.len());
        for (e, el) in mesh.elements.iter().enumerate() {
            let x = gather(&mesh.nodes, el);
            let v = element_volume(&dn, &x).map_err(|(point, det_j)| {
                ThermalError::InvertedElement {
                    element: e,
                    point,
                    det_j,
                }
            })?;
            element_mass.push(material.density * v);
        }
        let mut node_mass = vec![0.0; n];
        for (e, el) in mesh.elements.iter().enumerate() {
            for &a in el {
                node_mass[a] += element_mass[e] / 8.0;
            }
        }
        let core = NodalCore::new(material, mesh.elements.clone(), element_mass, node_mass);
        Ok(HexConduction { core, dn })
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.core.node_count()
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.core.elements.len()
    }

    /// The material.
    pub fn material(&self) -> &ThermalMaterial {
        &self.core.material
    }

    /// Lumped nodal masses (kg).
    pub fn node_masses(&self) -> &[f64] {
        &self.core.node_mass
    }

    /// Element masses (kg).
    pub fn element_masses(&self) -> &[f64] {
        &self.core.element_mass
    }

    /// Element connectivity (VTK order).
    pub fn elements(&self) -> &[[usize; 8]] {
        &self.core.elements
    }

    /// Holds `nodes` at temperature `t` (K) from now on (Dirichlet condition).
    pub fn fix_nodes(&mut self, nodes: &[usize], t: f64) -> Result<()> {
        self.core.fix_nodes(nodes, t)
    }

    /// Releases every fixed node.
    pub fn clear_fixed(&mut self) {
        self.core.clear_fixed();
    }

    /// Fixed nodes and their temperatures (K).
    pub fn fixed_nodes(&self) -> &[(usize, f64)] {
        &self.core.fixed
    }

    /// One explicit step of length `dt` (s) on the geometry `positions` (m, current nodes):
    /// updates the nodal `temperature` (K) in place.
    pub fn step(
        &mut self,
        positions: &[[f64; 3]],
        temperature: &mut [f64],
        dt: f64,
    ) -> Result<HexStepReport> {
        let (dn, k) = (&self.dn, self.core.material.conductivity);
        let ke = |el: &[usize; 8]| element_conductance(dn, &gather(positions, el), k);
        let (boundary_heat, stable_dt) = self.core.step(positions, temperature, dt, ke)?;
        Ok(HexStepReport {
            boundary_heat,
            stable_dt,
        })
    }

    /// Largest stable explicit step (Gershgorin bound, s) for the geometry and temperatures.
    pub fn stable_time_step(&mut self, positions: &[[f64; 3]], temperature: &[f64]) -> Result<f64> {
        let (dn, k) = (&self.dn, self.core.material.conductivity);
        let ke = |el: &[usize; 8]| element_conductance(dn, &gather(positions, el), k);
        self.core.stable_time_step(positions, temperature, ke)
    }

    /// Adds heat `heat[a]` (J) to each node through its enthalpy (gap or friction heat).
    /// Heat on fixed nodes is absorbed by the boundary.
    pub fn add_nodal_heat(&self, temperature: &mut [f64], heat: &[f64]) -> Result<()> {
        self.core.add_nodal_heat(temperature, heat)
    }

    /// Adds element heat `heat[e]` (J; plastic work times the inelastic heat fraction) to the
    /// nodes, one eighth to each (the split of the lumped mass).
    pub fn add_element_heat(&self, temperature: &mut [f64], heat: &[f64]) -> Result<()> {
        let n = self.node_count();
        check_len("temperature", n, temperature.len())?;
        check_len("element heat", self.element_count(), heat.len())?;
        let (adj_ptr, adj) = (&self.core.adj_ptr, &self.core.adj);
        let (mass, fixed, mat) = (
            &self.core.node_mass,
            &self.core.is_fixed,
            &self.core.material,
        );
        temperature.par_iter_mut().enumerate().for_each(|(a, t)| {
            let q: f64 = adj[adj_ptr[a]..adj_ptr[a + 1]]
                .iter()
                .map(|&ev| heat[ev / 8])
                .sum::<f64>()
                / 8.0;
            if !fixed[a] && mass[a] > 0.0 && q != 0.0 {
                *t = mat.specific_heat.heat(*t, q / mass[a]);
            }
        });
        check_finite("node", temperature)
    }

    /// Element temperatures from nodal ones (K): `h(T_e) = (1/8) Σ_a h(T_a)`, the transfer that
    /// keeps `Σ_e m_e h(T_e) = Σ_a M_a h(T_a)`.
    pub fn element_temperatures_into(&self, nodal: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("temperature", self.node_count(), nodal.len())?;
        check_len("element temperature", self.element_count(), out.len())?;
        let c = &self.core.material.specific_heat;
        out.par_iter_mut()
            .zip(self.core.elements.par_iter())
            .for_each(|(o, el)| {
                let t0 = nodal[el[0]];
                let h0 = c.enthalpy(t0);
                let dh: f64 = el.iter().map(|&a| c.enthalpy(nodal[a]) - h0).sum::<f64>() / 8.0;
                *o = c.heat(t0, dh);
            });
        check_finite("element", out)
    }

    /// Nodal temperatures from element ones (K): `M_a h(T_a) = Σ_e (m_e/8) h(T_e)`, which keeps
    /// the total enthalpy (initial conditions, or the adiabatic state before coupling).
    pub fn nodal_temperatures_into(&self, element: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("element temperature", self.element_count(), element.len())?;
        check_len("temperature", self.node_count(), out.len())?;
        let c = &self.core.material.specific_heat;
        let (adj_ptr, adj, em, nm) = (
            &self.core.adj_ptr,
            &self.core.adj,
            &self.core.element_mass,
            &self.core.node_mass,
        );
        out.par_iter_mut().enumerate().for_each(|(a, o)| {
            let list = &adj[adj_ptr[a]..adj_ptr[a + 1]];
            let Some(&first) = list.first() else {
                return;
            };
            let t0 = element[first / 8];
            let h0 = c.enthalpy(t0);
            let dh: f64 = list
                .iter()
                .map(|&ev| em[ev / 8] / 8.0 * (c.enthalpy(element[ev / 8]) - h0))
                .sum();
            *o = c.heat(t0, dh / nm[a]);
        });
        check_finite("node", out)
    }

    /// Adds nodal heat `heat[a]` (J: a conduction increment, gap or friction heat) to the
    /// elements around each node in proportion to their share of its lumped mass,
    /// `Q_e = Σ_{a ∈ e} (m_e / 8) / M_a · Q_a`, through each element's enthalpy. The element
    /// temperatures stay the primary field (element-wise plastic heating keeps its
    /// resolution) and `Σ_e Q_e = Σ_a Q_a`; a node without heat changes nothing.
    pub fn add_nodal_heat_to_elements(&self, element: &mut [f64], heat: &[f64]) -> Result<()> {
        check_len("element temperature", self.element_count(), element.len())?;
        check_len("heat", self.node_count(), heat.len())?;
        let c = &self.core.material.specific_heat;
        let nm = &self.core.node_mass;
        element
            .par_iter_mut()
            .zip(self.core.elements.par_iter())
            .zip(self.core.element_mass.par_iter())
            .for_each(|((t, el), &m)| {
                let q: f64 = el
                    .iter()
                    .filter(|&&a| heat[a] != 0.0 && nm[a] > 0.0)
                    .map(|&a| heat[a] / nm[a])
                    .sum::<f64>()
                    / 8.0;
                if q != 0.0 && m > 0.0 {
                    // q is per unit mass already: (m_e/8)/M_a · Q_a / m_e = Q_a / (8 M_a).
                    *t = c.heat(*t, q);
                }
            });
        check_finite("element", element)
    }

    /// Nodal heat capacity `M_a c_p(T_a)` (J/K) into `out` (for the gap exchange).
    pub fn heat_capacity_into(&self, temperature: &[f64], out: &mut [f64]) -> Result<()> {
        self.core.heat_capacity_into(temperature, out)
    }

    /// Total enthalpy `Σ_a M_a h(T_a)` (J), summed in node order.
    pub fn total_enthalpy(&self, temperature: &[f64]) -> Result<f64> {
        self.core.total_enthalpy(temperature)
    }

    pub(crate) fn gauss(&self) -> &[[[f64; 3]; 8]; 8] {
        &self.dn
    }
}

#[inline]
pub(crate) fn gather(nodes: &[[f64; 3]], el: &[usize; 8]) -> [[f64; 3]; 8] {
    let mut x = [[0.0; 3]; 8];
    for (xa, &a) in x.iter_mut().zip(el) {
        *xa = nodes[a];
    }
    x
}

/// Volume `Σ_g det J_g` of a brick (m³).
fn element_volume(
    dn: &[[[f64; 3]; 8]; 8],
    x: &[[f64; 3]; 8],
) -> std::result::Result<f64, (usize, f64)> {
    let mut v = 0.0;
    for (g, dg) in dn.iter().enumerate() {
        let mut j = [[0.0; 3]; 3];
        for a in 0..8 {
            for i in 0..3 {
                for c in 0..3 {
                    j[i][c] += x[a][i] * dg[a][c];
                }
            }
        }
        let det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
            - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
            + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
        if det.is_nan() || det <= 0.0 {
            return Err((g, det));
        }
        v += det;
    }
    Ok(v)
}

#[cfg(test)]
mod tests;
