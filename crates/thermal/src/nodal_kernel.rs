//! The explicit nodal conduction step shared by the 8-node hexahedra
//! ([`crate::hex_conduction`]) and the 4-node axisymmetric quads ([`crate::quad_conduction`]):
//! lumped heat capacity, `H_a^{n+1} = H_a^n − Δt Σ_b K_ab T_b^n` and Gershgorin's stable step
//! `Δt ≤ 2 min_a M_a c_p(T_a) / Σ_b |K_ab|` (Hughes, "The finite element method", 2000,
//! §8.6). The element kinds differ only in their node count `N` and the element conductance
//! `K_e`, which the caller gives per element.

use rayon::prelude::*;

use crate::error::{Result, ThermalError, check_dt, check_finite, check_len};
use crate::properties::ThermalMaterial;

/// Element conductance `K_e` (W/K) of one element, or the Gauss point and Jacobian of the
/// first point with `det J ≤ 0`.
pub(crate) type Conductance<const N: usize> = std::result::Result<[[f64; N]; N], (usize, f64)>;

/// Checks that every node of every element is below `n`.
pub(crate) fn check_elements<const N: usize>(elements: &[[usize; N]], n: usize) -> Result<()> {
    for (e, el) in elements.iter().enumerate() {
        if let Some(&bad) = el.iter().find(|&&a| a >= n) {
            return Err(ThermalError::IndexOutOfRange {
                what: "element",
                index: e,
                target: "node",
                reference: bad,
                count: n,
            });
        }
    }
    Ok(())
}

/// Masses, node → element adjacency, fixed nodes and scratch of an explicit nodal body of
/// `N`-node elements of one material.
#[derive(Clone, Debug)]
pub(crate) struct NodalCore<const N: usize> {
    pub material: ThermalMaterial,
    pub elements: Vec<[usize; N]>,
    /// Element mass `ρ V_e⁰` (kg), constant under deformation.
    pub element_mass: Vec<f64>,
    /// Lumped nodal mass (kg).
    pub node_mass: Vec<f64>,
    /// Node → (element · N + local node) adjacency, CSR offsets and entries.
    pub adj_ptr: Vec<usize>,
    pub adj: Vec<usize>,
    /// Fixed-temperature nodes (K) and a per-node flag.
    pub fixed: Vec<(usize, f64)>,
    pub is_fixed: Vec<bool>,
    /// Heat rate into each element node `−Σ_b K_ab T_b` (W).
    pub elem_flux: Vec<[f64; N]>,
    /// Row sums `Σ_b |K_ab|` per element node (W/K).
    pub elem_rowabs: Vec<[f64; N]>,
    /// Smallest Jacobian per element and its Gauss point.
    pub elem_check: Vec<(usize, f64)>,
    pub next: Vec<f64>,
    pub node_dt: Vec<f64>,
    pub node_flux: Vec<f64>,
}

impl<const N: usize> NodalCore<N> {
    /// The body of `elements` (checked by [`check_elements`]) with its element and lumped
    /// nodal masses; builds the adjacency and the scratch.
    pub fn new(
        material: ThermalMaterial,
        elements: Vec<[usize; N]>,
        element_mass: Vec<f64>,
        node_mass: Vec<f64>,
    ) -> NodalCore<N> {
        let n = node_mass.len();
        let mut count = vec![0usize; n + 1];
        for el in &elements {
            for &a in el {
                count[a + 1] += 1;
            }
        }
        for a in 0..n {
            count[a + 1] += count[a];
        }
        let adj_ptr = count.clone();
        let mut fill = count;
        let mut adj = vec![0; adj_ptr[n]];
        for (e, el) in elements.iter().enumerate() {
            for (l, &a) in el.iter().enumerate() {
                adj[fill[a]] = e * N + l;
                fill[a] += 1;
            }
        }
        let ne = elements.len();
        NodalCore {
            material,
            elements,
            element_mass,
            node_mass,
            adj_ptr,
            adj,
            fixed: Vec::new(),
            is_fixed: vec![false; n],
            elem_flux: vec![[0.0; N]; ne],
            elem_rowabs: vec![[0.0; N]; ne],
            elem_check: vec![(0, 0.0); ne],
            next: vec![0.0; n],
            node_dt: vec![0.0; n],
            node_flux: vec![0.0; n],
        }
    }

    /// Number of nodes.
    #[inline]
    pub fn node_count(&self) -> usize {
        self.node_mass.len()
    }

    /// Holds `nodes` at temperature `t` (K) from now on (Dirichlet condition).
    pub fn fix_nodes(&mut self, nodes: &[usize], t: f64) -> Result<()> {
        if !(t > 0.0 && t.is_finite()) {
            return Err(ThermalError::InvalidParameter {
                field: "fixed node temperature",
                value: t,
                allowed: "positive and finite (K)",
            });
        }
        let n = self.node_count();
        for (i, &a) in nodes.iter().enumerate() {
            if a >= n {
                return Err(ThermalError::IndexOutOfRange {
                    what: "fixed node",
                    index: i,
                    target: "node",
                    reference: a,
                    count: n,
                });
            }
        }
        for &a in nodes {
            if self.is_fixed[a] {
                if let Some(entry) = self.fixed.iter_mut().find(|(b, _)| *b == a) {
                    entry.1 = t;
                }
            } else {
                self.is_fixed[a] = true;
                self.fixed.push((a, t));
            }
        }
        Ok(())
    }

    /// Releases every fixed node.
    pub fn clear_fixed(&mut self) {
        self.fixed.clear();
        self.is_fixed.iter_mut().for_each(|f| *f = false);
    }

    /// One explicit step of length `dt` (s): updates the nodal `temperature` (K) in place;
    /// returns `(boundary heat (J), stable step (s))`. `ke` gives each element's conductance on
    /// the current geometry, `positions` is only checked for its length.
    pub fn step<P: Sync, F>(
        &mut self,
        positions: &[P],
        temperature: &mut [f64],
        dt: f64,
        ke: F,
    ) -> Result<(f64, f64)>
    where
        F: Fn(&[usize; N]) -> Conductance<N> + Sync,
    {
        check_dt(dt)?;
        check_len("temperature", self.node_count(), temperature.len())?;
        for &(a, t) in &self.fixed {
            temperature[a] = t;
        }
        let report = self.run(positions, temperature, Some(dt), ke)?;
        temperature
            .par_iter_mut()
            .zip(self.next.par_iter())
            .for_each(|(t, n)| *t = *n);
        Ok(report)
    }

    /// Largest stable explicit step (Gershgorin bound, s) for the geometry and temperatures.
    pub fn stable_time_step<P: Sync, F>(
        &mut self,
        positions: &[P],
        temperature: &[f64],
        ke: F,
    ) -> Result<f64>
    where
        F: Fn(&[usize; N]) -> Conductance<N> + Sync,
    {
        self.run(positions, temperature, None, ke).map(|r| r.1)
    }

    /// Computes the heat flows, the new temperatures into `self.next` (when `dt` is given) and
    /// the stable step.
    fn run<P: Sync, F>(
        &mut self,
        positions: &[P],
        temperature: &[f64],
        dt: Option<f64>,
        ke: F,
    ) -> Result<(f64, f64)>
    where
        F: Fn(&[usize; N]) -> Conductance<N> + Sync,
    {
        let n = self.node_count();
        check_len("positions", n, positions.len())?;
        check_len("temperature", n, temperature.len())?;
        check_finite("node", temperature)?;
        let t_now = temperature;
        self.elements
            .par_iter()
            .zip(self.elem_flux.par_iter_mut())
            .zip(self.elem_rowabs.par_iter_mut())
            .zip(self.elem_check.par_iter_mut())
            .for_each(|(((el, flux), rowabs), check)| match ke(el) {
                Ok(ke) => {
                    *check = (0, 1.0);
                    for a in 0..N {
                        let mut f = 0.0;
                        let mut r = 0.0;
                        for b in 0..N {
                            f -= ke[a][b] * t_now[el[b]];
                            r += ke[a][b].abs();
                        }
                        flux[a] = f;
                        rowabs[a] = r;
                    }
                }
                Err(bad) => *check = bad,
            });
        if let Some((e, &(point, det_j))) = self
            .elem_check
            .iter()
            .enumerate()
            .find(|(_, c)| c.1.is_nan() || c.1 <= 0.0)
        {
            return Err(ThermalError::InvertedElement {
                element: e,
                point,
                det_j,
            });
        }
        let (flux, rowabs) = (&self.elem_flux, &self.elem_rowabs);
        let (adj_ptr, adj) = (&self.adj_ptr, &self.adj);
        let (mass, is_fixed, mat) = (&self.node_mass, &self.is_fixed, &self.material);
        self.next
            .par_iter_mut()
            .zip(self.node_dt.par_iter_mut())
            .zip(self.node_flux.par_iter_mut())
            .enumerate()
            .for_each(|(a, ((next, sdt), nflux))| {
                let mut q = 0.0;
                let mut r = 0.0;
                for &ev in &adj[adj_ptr[a]..adj_ptr[a + 1]] {
                    q += flux[ev / N][ev % N];
                    r += rowabs[ev / N][ev % N];
                }
                *nflux = q;
                let ta = t_now[a];
                *next = ta;
                *sdt = f64::INFINITY;
                if is_fixed[a] || mass[a] <= 0.0 {
                    return;
                }
                if r > 0.0 {
                    *sdt = 2.0 * mass[a] * mat.specific_heat.value(ta) / r;
                }
                if let Some(dt) = dt {
                    *next = mat.specific_heat.heat(ta, q * dt / mass[a]);
                }
            });
        let stable_dt = self.node_dt.iter().copied().fold(f64::INFINITY, f64::min);
        let mut boundary_heat = 0.0;
        if let Some(dt) = dt {
            check_finite("node", &self.next)?;
            for &(a, _) in &self.fixed {
                boundary_heat -= self.node_flux[a] * dt;
            }
        }
        Ok((boundary_heat, stable_dt))
    }

    /// Adds heat `heat[a]` (J) to each node through its enthalpy; heat on fixed nodes is
    /// absorbed by the boundary.
    pub fn add_nodal_heat(&self, temperature: &mut [f64], heat: &[f64]) -> Result<()> {
        let n = self.node_count();
        check_len("temperature", n, temperature.len())?;
        check_len("heat", n, heat.len())?;
        let (mass, fixed, mat) = (&self.node_mass, &self.is_fixed, &self.material);
        temperature.par_iter_mut().enumerate().for_each(|(a, t)| {
            if !fixed[a] && mass[a] > 0.0 && heat[a] != 0.0 {
                *t = mat.specific_heat.heat(*t, heat[a] / mass[a]);
            }
        });
        check_finite("node", temperature)
    }

    /// Nodal heat capacity `M_a c_p(T_a)` (J/K) into `out`.
    pub fn heat_capacity_into(&self, temperature: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("temperature", self.node_count(), temperature.len())?;
        check_len("heat capacity", self.node_count(), out.len())?;
        for (a, o) in out.iter_mut().enumerate() {
            *o = self.node_mass[a] * self.material.specific_heat.value(temperature[a]);
        }
        Ok(())
    }

    /// Total enthalpy `Σ_a M_a h(T_a)` (J), summed in node order.
    pub fn total_enthalpy(&self, temperature: &[f64]) -> Result<f64> {
        check_len("temperature", self.node_count(), temperature.len())?;
        let c = &self.material.specific_heat;
        Ok(self
            .node_mass
            .iter()
            .zip(temperature)
            .map(|(m, &t)| m * c.enthalpy(t))
            .sum())
    }
}
