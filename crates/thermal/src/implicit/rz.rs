//! Implicit (backward Euler, sparse Cholesky) conduction of the axisymmetric r–z model: on the
//! r–z grid with the ring finite volumes of [`crate::rz_conduction`], and in the quad body of
//! revolution with the ring conductance of [`crate::quad_conduction`]; the same enthalpy
//! Newton iteration as the 3D solvers (module [`crate::implicit`]).

use coldspray_mesh::RzGrid;

use super::{Core, ImplicitReport, ImplicitSettings, element_core};
use crate::error::{Result, check_len};
use crate::grid_conduction::{GridConductionSettings, Link, MaterialField};
use crate::properties::ThermalMaterial;
use crate::quad_conduction::{QuadConduction, gather2, quad_conductance};
use crate::rz_conduction::{RzBoundary, RzGeometry};

/// Backward-Euler conduction on an r–z grid whose material content is frozen (the substrate
/// after the impact).
#[derive(Debug)]
pub struct ImplicitRzGridConduction {
    core: Core,
}

impl ImplicitRzGridConduction {
    /// Assembles `K`, `b` and the ring masses for `grid` holding `fields` of `materials`, and
    /// analyses the sparsity once.
    pub fn new(
        grid: &RzGrid,
        materials: Vec<ThermalMaterial>,
        boundary: RzBoundary,
        grid_settings: GridConductionSettings,
        fields: &[MaterialField<'_>],
        settings: ImplicitSettings,
    ) -> Result<ImplicitRzGridConduction> {
        let geo = RzGeometry::new(grid, materials, boundary, grid_settings)?;
        geo.check_fields(fields)?;
        let n = geo.cell_count();
        let nm = geo.materials.len();
        let cond: Vec<f64> = (0..n).map(|c| geo.conductivity(fields, c)).collect();
        let mut masses = vec![0.0; n * nm];
        for c in 0..n {
            if let Some(m) = geo.masses(fields, c) {
                masses[c * nm..(c + 1) * nm].copy_from_slice(&m[..nm]);
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(3 * n);
        let mut k = Vec::with_capacity(3 * n);
        let mut b = vec![0.0; n];
        col_ptr.push(0);
        let [nr, nz] = geo.n;
        for c in 0..n {
            let links = geo.conductances(&cond, c);
            let mut diag = 0.0;
            for l in links {
                match l {
                    Link::None => {}
                    Link::Cell { g, .. } => diag += g,
                    Link::Boundary { g, t } => {
                        diag += g;
                        b[c] += g * t;
                    }
                }
            }
            row_idx.push(c);
            k.push(diag);
            // Upper neighbours in increasing index: r+ (slot 1), z+ (slot 3).
            let [i, kz] = geo.ik(c);
            for (inside, slot, j) in [(i + 1 < nr, 1, c + 1), (kz + 1 < nz, 3, c + nr)] {
                if inside {
                    let g = match links[slot] {
                        Link::Cell { g, .. } => g,
                        _ => 0.0,
                    };
                    row_idx.push(j);
                    k.push(-g);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let core = Core::new(
            col_ptr,
            row_idx,
            k,
            b,
            geo.materials,
            masses,
            vec![None; n],
            settings,
        )?;
        Ok(ImplicitRzGridConduction { core })
    }

    /// One backward-Euler step of `dt` (s), any length: updates the cell `temperature` (K).
    pub fn step(&mut self, temperature: &mut [f64], dt: f64) -> Result<ImplicitReport> {
        self.core.step("cell", temperature, dt)
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.core.n
    }

    /// Non-zeros of the Cholesky factor (a measure of its cost).
    pub fn factor_nonzeros(&self) -> usize {
        self.core.sys.l_values.len()
    }

    /// Drops the cached factorisation so that the next step factorises again.
    pub fn invalidate_factorization(&mut self) {
        self.core.sys.has_factor = false;
    }
}

/// Backward-Euler conduction in an axisymmetric quad body on a frozen geometry (the particle
/// after the impact).
#[derive(Debug)]
pub struct ImplicitQuadConduction {
    core: Core,
}

impl ImplicitQuadConduction {
    /// Assembles `K` on `positions` (`[r, z]`, m, current nodes) and the lumped ring masses of
    /// `body`; the body's fixed nodes become Dirichlet unknowns.
    pub fn new(
        body: &QuadConduction,
        positions: &[[f64; 2]],
        settings: ImplicitSettings,
    ) -> Result<ImplicitQuadConduction> {
        check_len("positions", body.node_count(), positions.len())?;
        let cond = body.material().conductivity;
        let core = element_core(
            body.elements(),
            body.material(),
            body.node_masses(),
            body.fixed_nodes(),
            settings,
            |el| quad_conductance(body.gauss(), &gather2(positions, el), cond),
        )?;
        Ok(ImplicitQuadConduction { core })
    }

    /// One backward-Euler step of `dt` (s), any length: updates the nodal `temperature` (K).
    pub fn step(&mut self, temperature: &mut [f64], dt: f64) -> Result<ImplicitReport> {
        self.core.step("node", temperature, dt)
    }

    /// Non-zeros of the Cholesky factor.
    pub fn factor_nonzeros(&self) -> usize {
        self.core.sys.l_values.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid_conduction::FaceCondition;
    use crate::quad_conduction::tests::rectangle;
    use crate::rz_conduction::{RzFace, RzGridConduction};
    use crate::rz_test_support::cylinder_cooling;
    use crate::test_support::{peek, peek_constant};

    fn case(n: usize) -> (RzGrid, RzBoundary, Vec<f64>) {
        let grid = RzGrid::uniform([n, n], n as f64 * 1e-6, [-(n as f64) * 1e-6, 0.0]);
        let boundary = RzBoundary::insulated()
            .with(RzFace::ZMax, FaceCondition::FixedTemperature(690.0))
            .with(RzFace::RMax, FaceCondition::FixedTemperature(300.0));
        let phi = vec![1.0; grid.cell_count()];
        (grid, boundary, phi)
    }

    fn one(phi: &[f64]) -> [MaterialField<'_>; 1] {
        [MaterialField {
            volume_fraction: phi,
            density: None,
        }]
    }

    #[test]
    fn implicit_rz_grid_agrees_with_explicit_at_first_order_in_dt() {
        let (grid, boundary, phi) = case(6);
        let f = one(&phi);
        let mut exp =
            RzGridConduction::new(&grid, vec![peek()], boundary, Default::default()).unwrap();
        let t0 = vec![300.0; grid.cell_count()];
        let dt_s = exp.stable_time_step(&f, &t0).unwrap();
        let t_end = 60.0 * dt_s;
        let mut te = t0.clone();
        let steps = 1200;
        for _ in 0..steps {
            exp.step(&f, &mut te, t_end / steps as f64).unwrap();
        }
        let mut errs = Vec::new();
        for n in [6, 12, 24, 48] {
            let mut imp = ImplicitRzGridConduction::new(
                &grid,
                vec![peek()],
                boundary,
                Default::default(),
                &f,
                Default::default(),
            )
            .unwrap();
            let mut ti = t0.clone();
            for _ in 0..n {
                let r = imp.step(&mut ti, t_end / n as f64).unwrap();
                assert!(
                    (r.enthalpy_change - r.boundary_heat).abs() <= 1e-9 * r.boundary_heat.abs()
                );
            }
            errs.push(
                ti.iter()
                    .zip(&te)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max),
            );
        }
        for w in 0..errs.len() - 1 {
            let ratio = errs[w] / errs[w + 1];
            eprintln!(
                "implicit vs explicit (r-z grid, c_p(T)): max difference {:.3e} -> {:.3e} K, ratio {ratio:.2}",
                errs[w],
                errs[w + 1]
            );
            assert!(ratio > 1.6 && ratio < 2.4, "ratio {ratio}");
        }
        assert!(errs[3] < 1.5, "difference {} K", errs[3]);
    }

    #[test]
    fn implicit_rz_grid_is_stable_and_bounded_far_beyond_the_explicit_limit() {
        let (grid, boundary, phi) = case(8);
        let f = one(&phi);
        let t0 = vec![300.0; grid.cell_count()];
        let mut exp =
            RzGridConduction::new(&grid, vec![peek()], boundary, Default::default()).unwrap();
        let dt_s = exp.stable_time_step(&f, &t0).unwrap();
        for ratio in [100.0, 1.0e4] {
            let mut imp = ImplicitRzGridConduction::new(
                &grid,
                vec![peek()],
                boundary,
                Default::default(),
                &f,
                Default::default(),
            )
            .unwrap();
            let mut t = t0.clone();
            let (mut dh, mut q) = (0.0, 0.0);
            for _ in 0..5 {
                let r = imp.step(&mut t, ratio * dt_s).unwrap();
                dh += r.enthalpy_change;
                q += r.boundary_heat;
                assert!(
                    t.iter()
                        .all(|&a| (300.0 - 1e-9..=690.0 + 1e-9).contains(&a))
                );
            }
            assert!(
                (dh - q).abs() <= 1e-12 * q.abs(),
                "enthalpy {dh} vs heat in {q}"
            );
        }
    }

    #[test]
    fn implicit_quad_cylinder_matches_the_bessel_series_and_the_explicit_body() {
        let (t0, ts, radius) = (500.0, 300.0, 10e-6);
        let mat = peek_constant();
        let alpha = mat.diffusivity(t0);
        let (nodes, elements) = rectangle([20, 1], radius, 1e-6);
        let mut body = QuadConduction::new(&nodes, &elements, mat).unwrap();
        let surface: Vec<usize> = (0..nodes.len())
            .filter(|&a| nodes[a][0] == radius)
            .collect();
        body.fix_nodes(&surface, ts).unwrap();
        let t_end = 0.1 * radius * radius / alpha;
        let mut te = vec![t0; nodes.len()];
        let dt_s = body.stable_time_step(&nodes, &te).unwrap();
        let steps = (t_end / (0.2 * dt_s)).ceil() as usize;
        for _ in 0..steps {
            body.step(&nodes, &mut te, t_end / steps as f64).unwrap();
        }
        let mut imp = ImplicitQuadConduction::new(&body, &nodes, Default::default()).unwrap();
        let mut ti = vec![t0; nodes.len()];
        let n_imp = 400;
        let mut q = 0.0;
        let h0 = body.total_enthalpy(&ti).unwrap();
        for _ in 0..n_imp {
            let r = imp.step(&mut ti, t_end / n_imp as f64).unwrap();
            q += r.boundary_heat;
        }
        let h1 = body.total_enthalpy(&ti).unwrap();
        let exact = |r: f64| cylinder_cooling(r, t_end, radius, alpha, t0, ts);
        let diff = ti
            .iter()
            .zip(&te)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let err = nodes
            .iter()
            .zip(&ti)
            .map(|(p, &v)| (v - exact(p[0])).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "implicit quad cylinder: {:.1} explicit limits per step, max difference to explicit {diff:.3e} K, to the series {err:.3e} K",
            t_end / n_imp as f64 / dt_s
        );
        assert!(diff < 0.5 && err < 0.5, "{diff} {err}");
        // The boundary heat is the body's enthalpy change (fixed nodes excluded from both).
        let fixed_h: f64 = surface
            .iter()
            .map(|&a| body.node_masses()[a] * body.material().specific_heat.enthalpy(ts))
            .sum::<f64>()
            - surface
                .iter()
                .map(|&a| body.node_masses()[a] * body.material().specific_heat.enthalpy(t0))
                .sum::<f64>();
        assert!(((h1 - h0 - fixed_h) - q).abs() < 1e-9 * q.abs());
        // Far beyond the explicit limit it stays within the bounds.
        let mut big = ImplicitQuadConduction::new(&body, &nodes, Default::default()).unwrap();
        let mut t = vec![t0; nodes.len()];
        for _ in 0..3 {
            big.step(&mut t, 1e4 * dt_s).unwrap();
            assert!(t.iter().all(|&v| (ts - 1e-9..=t0 + 1e-9).contains(&v)));
        }
        assert!(big.factor_nonzeros() > 0);
    }
}
