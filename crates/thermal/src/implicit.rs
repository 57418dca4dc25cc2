//! Implicit (backward Euler) conduction for the cooling after the impact, on the grid and on
//! the hex body, with a sparse Cholesky factorisation (faer; symbolic analysis done once,
//! numeric factorisation reused while the matrix values do not change).
//!
//! Each step solves the enthalpy form of backward Euler for `T = T^{n+1}`:
//!
//! `R(T) = (H(T) − H(T^n)) / Δt + K T − b = 0`,  `H_a(T) = Σ_m M_{a,m} h_m(T_a)`,
//!
//! by Newton's method on the enthalpy (Nedjar, "An enthalpy-based finite element method for
//! nonlinear heat problems", CMAME 191 (2002) 2081–2097): `J = diag(C(T)) / Δt + K`,
//! `J δ = −R`. The residual is the enthalpy balance itself, so a converged step conserves
//! enthalpy to the tolerance whatever `c_p(T)` is, and for constant `c_p` one iteration is exact
//! (and the factor of the previous step is reused). `J` is symmetric positive definite and an
//! M-matrix for the grid (and for non-obtuse hex meshes), so steps far beyond the explicit
//! limit are stable and respect the maximum principle.
//!
//! `K` is the same operator as the explicit kernels: the finite-volume conductances of
//! [`crate::grid_conduction`] (fixed faces add `G_b` to the diagonal and `G_b T_b` to `b`), or
//! the 2 × 2 × 2 Gauss brick conductance of [`crate::hex_conduction`] on the given geometry
//! (fixed nodes as Dirichlet rows).

use coldspray_mesh::RectilinearGrid;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::SparseColMatRef;
use faer::sparse::SymbolicSparseColMat;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, factorize_symbolic_cholesky};
use faer::{Conj, MatMut, Par, Side};
use serde::{Deserialize, Serialize};

use crate::error::{Result, ThermalError, check_dt, check_finite, check_len};
use crate::grid_conduction::{
    GridBoundary, GridConductionSettings, GridGeometry, Link, MaterialField,
};
use crate::hex_conduction::{HexConduction, element_conductance, gather};
use crate::nodal_kernel::Conductance;
use crate::properties::{MAX_MATERIALS, ThermalMaterial};

mod rz;
pub use rz::{ImplicitQuadConduction, ImplicitRzGridConduction};

/// When the Newton matrix `diag(C(T))/Δt + K` is refactorised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JacobianUpdate {
    /// At every iteration (full Newton: quadratic convergence, one factorisation each).
    #[default]
    EveryIteration,
    /// Once per step, at `T^n` (modified Newton: linear convergence, one factorisation per step).
    StepStart,
}

/// Settings of the implicit solvers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImplicitSettings {
    /// Largest number of Newton iterations per step (–). Default `25`.
    pub max_iterations: usize,
    /// Convergence when the largest temperature correction is below this (K). Default `1e-9`.
    pub tolerance: f64,
    /// When the Newton matrix is refactorised. Default [`JacobianUpdate::EveryIteration`].
    pub jacobian: JacobianUpdate,
}

impl Default for ImplicitSettings {
    fn default() -> Self {
        ImplicitSettings {
            max_iterations: 25,
            tolerance: 1e-9,
            jacobian: JacobianUpdate::EveryIteration,
        }
    }
}

/// What an implicit step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImplicitReport {
    /// Newton iterations (–).
    pub iterations: usize,
    /// Numeric Cholesky factorisations done (–); `0` when the previous factor was reused.
    pub factorizations: usize,
    /// Heat that entered through fixed faces or nodes, `Δt Σ (b − K T^{n+1})` (J).
    pub boundary_heat: f64,
    /// Enthalpy change of the free unknowns `Σ (H(T^{n+1}) − H(T^n))` (J).
    pub enthalpy_change: f64,
}

/// A symmetric positive definite sparse matrix (lower triangle, CSC) with a cached Cholesky
/// factorisation whose symbolic part is computed once.
struct SpdSystem {
    pattern: SymbolicSparseColMat<usize>,
    symbolic: SymbolicCholesky<usize>,
    /// Matrix values (lower triangle, pattern order).
    values: Vec<f64>,
    /// Values of the last successful factorisation.
    factored: Vec<f64>,
    has_factor: bool,
    l_values: Vec<f64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
}

impl std::fmt::Debug for SpdSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpdSystem")
            .field("n", &self.pattern.nrows())
            .field("nnz", &self.values.len())
            .field("l_nnz", &self.l_values.len())
            .finish()
    }
}

fn factor_error(reason: impl std::fmt::Debug) -> ThermalError {
    ThermalError::Factorization {
        reason: format!("{reason:?}"),
    }
}

impl SpdSystem {
    /// Column pointers and sorted row indices of the lower triangle of an `n × n` matrix.
    fn new(n: usize, col_ptr: Vec<usize>, row_idx: Vec<usize>) -> Result<SpdSystem> {
        let nnz = row_idx.len();
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Lower,
            Default::default(),
            Default::default(),
        )
        .map_err(factor_error)?;
        let factor_req =
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let solve_req = symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        let factor_mem = MemBuffer::try_new(factor_req).map_err(factor_error)?;
        let solve_mem = MemBuffer::try_new(solve_req).map_err(factor_error)?;
        let l_len = symbolic.len_val();
        tracing::debug!(
            unknowns = n,
            matrix_nonzeros = nnz,
            factor_nonzeros = l_len,
            "symbolic Cholesky"
        );
        Ok(SpdSystem {
            pattern,
            symbolic,
            values: vec![0.0; nnz],
            factored: vec![f64::NAN; nnz],
            has_factor: false,
            l_values: vec![0.0; l_len],
            factor_mem,
            solve_mem,
        })
    }

    /// Factorises the current values unless they equal those of the last factorisation;
    /// returns whether it factorised.
    fn factor(&mut self) -> Result<bool> {
        if self.has_factor && self.values == self.factored {
            return Ok(false);
        }
        self.has_factor = false;
        let a = SparseColMatRef::new(self.pattern.as_ref(), &self.values);
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.l_values,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.factor_mem),
                Default::default(),
            )
            .map_err(factor_error)?;
        self.factored.copy_from_slice(&self.values);
        self.has_factor = true;
        Ok(true)
    }

    /// Overwrites `rhs` with `A⁻¹ rhs` (needs a factorisation).
    fn solve(&mut self, rhs: &mut [f64]) {
        let n = rhs.len();
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut self.solve_mem),
        );
    }
}

/// The backward-Euler Newton solver shared by the grid and the hex body.
#[derive(Debug)]
struct Core {
    n: usize,
    sys: SpdSystem,
    /// Conductance matrix `K` (lower triangle, pattern order, W/K).
    k: Vec<f64>,
    /// Constant source `b` (W): `G_b T_b` of fixed faces.
    b: Vec<f64>,
    materials: Vec<ThermalMaterial>,
    /// Masses per unknown and material, unknown-major (kg).
    masses: Vec<f64>,
    /// Whether each unknown is solved for (holds material and is not fixed).
    free: Vec<bool>,
    /// Fixed values (K) of Dirichlet unknowns.
    fixed: Vec<Option<f64>>,
    settings: ImplicitSettings,
    /// Every material has a constant `c_p` (one iteration is exact).
    linear: bool,
    t_old: Vec<f64>,
    kt: Vec<f64>,
    rhs: Vec<f64>,
}

impl Core {
    #[allow(clippy::too_many_arguments)]
    fn new(
        col_ptr: Vec<usize>,
        row_idx: Vec<usize>,
        k: Vec<f64>,
        b: Vec<f64>,
        materials: Vec<ThermalMaterial>,
        masses: Vec<f64>,
        fixed: Vec<Option<f64>>,
        settings: ImplicitSettings,
    ) -> Result<Core> {
        if settings.max_iterations == 0 {
            return Err(ThermalError::InvalidParameter {
                field: "max_iterations",
                value: 0.0,
                allowed: ">= 1",
            });
        }
        if !(settings.tolerance > 0.0 && settings.tolerance.is_finite()) {
            return Err(ThermalError::InvalidParameter {
                field: "tolerance",
                value: settings.tolerance,
                allowed: "positive and finite (K)",
            });
        }
        let n = col_ptr.len() - 1;
        if n == 0 {
            return Err(ThermalError::InvalidParameter {
                field: "unknowns",
                value: 0.0,
                allowed: "at least one cell or node",
            });
        }
        let nm = materials.len();
        let free = (0..n)
            .map(|a| fixed[a].is_none() && masses[a * nm..(a + 1) * nm].iter().sum::<f64>() > 0.0)
            .collect();
        let linear = materials.iter().all(|m| {
            matches!(
                m.specific_heat,
                coldspray_material::SpecificHeat::Constant(_)
            )
        });
        let sys = SpdSystem::new(n, col_ptr, row_idx)?;
        Ok(Core {
            n,
            sys,
            k,
            b,
            materials,
            masses,
            free,
            fixed,
            settings,
            linear,
            t_old: vec![0.0; n],
            kt: vec![0.0; n],
            rhs: vec![0.0; n],
        })
    }

    fn enthalpy(&self, a: usize, t: f64) -> f64 {
        let nm = self.materials.len();
        crate::properties::mixture_enthalpy(&self.materials, &self.masses[a * nm..(a + 1) * nm], t)
    }

    fn capacity(&self, a: usize, t: f64) -> f64 {
        let nm = self.materials.len();
        crate::properties::mixture_capacity(&self.materials, &self.masses[a * nm..(a + 1) * nm], t)
    }

    /// `kt = K t` with `K` stored as its lower triangle.
    fn apply_k(&mut self, t: &[f64]) {
        self.kt.iter_mut().for_each(|v| *v = 0.0);
        let cp = self.sys.pattern.col_ptr();
        let ri = self.sys.pattern.row_idx();
        for j in 0..self.n {
            for p in cp[j]..cp[j + 1] {
                let i = ri[p];
                let v = self.k[p];
                if i == j {
                    self.kt[j] += v * t[j];
                } else {
                    self.kt[i] += v * t[j];
                    self.kt[j] += v * t[i];
                }
            }
        }
    }

    /// Newton matrix `diag(C(t))/Δt + K` on free unknowns, identity rows elsewhere.
    fn assemble_jacobian(&mut self, t: &[f64], dt: f64) {
        let cp = self.sys.pattern.col_ptr();
        let ri = self.sys.pattern.row_idx();
        for j in 0..self.n {
            for p in cp[j]..cp[j + 1] {
                let i = ri[p];
                self.sys.values[p] = if i == j {
                    if self.free[j] {
                        self.k[p] + self.capacity(j, t[j]) / dt
                    } else {
                        1.0
                    }
                } else if self.free[i] && self.free[j] {
                    self.k[p]
                } else {
                    0.0
                };
            }
        }
    }

    fn step(&mut self, location: &'static str, t: &mut [f64], dt: f64) -> Result<ImplicitReport> {
        check_dt(dt)?;
        check_len("temperature", self.n, t.len())?;
        check_finite(location, t)?;
        for (a, f) in self.fixed.iter().enumerate() {
            if let Some(v) = f {
                t[a] = *v;
            }
        }
        self.t_old.copy_from_slice(t);
        let mut factorizations = 0;
        let mut iterations = 0;
        let mut correction = f64::INFINITY;
        while iterations < self.settings.max_iterations {
            iterations += 1;
            self.apply_k(t);
            for a in 0..self.n {
                self.rhs[a] = if self.free[a] {
                    -((self.enthalpy(a, t[a]) - self.enthalpy(a, self.t_old[a])) / dt + self.kt[a]
                        - self.b[a])
                } else {
                    0.0
                };
            }
            if iterations == 1 || self.settings.jacobian == JacobianUpdate::EveryIteration {
                self.assemble_jacobian(t, dt);
                if self.sys.factor()? {
                    factorizations += 1;
                }
            }
            let mut rhs = std::mem::take(&mut self.rhs);
            self.sys.solve(&mut rhs);
            correction = 0.0;
            for a in 0..self.n {
                if self.free[a] {
                    t[a] += rhs[a];
                    correction = f64::max(correction, rhs[a].abs());
                }
            }
            self.rhs = rhs;
            check_finite(location, t)?;
            if self.linear || correction <= self.settings.tolerance {
                break;
            }
        }
        if !(self.linear || correction <= self.settings.tolerance) {
            return Err(ThermalError::NotConverged {
                iterations,
                correction,
            });
        }
        self.apply_k(t);
        let mut boundary_heat = 0.0;
        let mut enthalpy_change = 0.0;
        for a in 0..self.n {
            if self.free[a] {
                boundary_heat += (self.b[a] - self.kt[a]) * dt;
                enthalpy_change += self.enthalpy(a, t[a]) - self.enthalpy(a, self.t_old[a]);
            }
        }
        Ok(ImplicitReport {
            iterations,
            factorizations,
            boundary_heat,
            enthalpy_change,
        })
    }
}

/// Backward-Euler conduction on a rectilinear grid whose material content is frozen (the
/// substrate after the impact).
#[derive(Debug)]
pub struct ImplicitGridConduction {
    core: Core,
}

impl ImplicitGridConduction {
    /// Assembles `K`, `b` and the cell masses for `grid` holding `fields` of `materials`, and
    /// analyses the sparsity once.
    pub fn new(
        grid: &RectilinearGrid,
        materials: Vec<ThermalMaterial>,
        boundary: GridBoundary,
        grid_settings: GridConductionSettings,
        fields: &[MaterialField<'_>],
        settings: ImplicitSettings,
    ) -> Result<ImplicitGridConduction> {
        let geo = GridGeometry::new(grid, materials, boundary, grid_settings)?;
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
        let mut row_idx = Vec::with_capacity(4 * n);
        let mut k = Vec::with_capacity(4 * n);
        let mut b = vec![0.0; n];
        col_ptr.push(0);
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
            // Upper neighbours in increasing index: x+, y+, z+ (slots 1, 3, 5).
            let ijk = geo.ijk(c);
            let stride = [1, geo.n[0], geo.n[0] * geo.n[1]];
            for d in 0..3 {
                if ijk[d] + 1 < geo.n[d] {
                    let g = match links[2 * d + 1] {
                        Link::Cell { g, .. } => g,
                        _ => 0.0,
                    };
                    row_idx.push(c + stride[d]);
                    k.push(-g);
                }
            }
            col_ptr.push(row_idx.len());
        }
        debug_assert!(nm <= MAX_MATERIALS);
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
        Ok(ImplicitGridConduction { core })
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

/// Backward-Euler conduction in a hexahedral body on a frozen geometry (the particle after
/// the impact).
#[derive(Debug)]
pub struct ImplicitHexConduction {
    core: Core,
}

impl ImplicitHexConduction {
    /// Assembles `K` on `positions` (m, current nodes) and the lumped masses of `body`'s
    /// reference mesh; the body's fixed nodes become Dirichlet unknowns.
    pub fn new(
        body: &HexConduction,
        positions: &[[f64; 3]],
        settings: ImplicitSettings,
    ) -> Result<ImplicitHexConduction> {
        check_len("positions", body.node_count(), positions.len())?;
        let cond = body.material().conductivity;
        let core = element_core(
            body.elements(),
            body.material(),
            body.node_masses(),
            body.fixed_nodes(),
            settings,
            |el| element_conductance(body.gauss(), &gather(positions, el), cond),
        )?;
        Ok(ImplicitHexConduction { core })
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

/// The system of a body of `N`-node elements: the lower-triangle pattern of the node graph,
/// `K = Σ_e K_e` with `ke` each element's conductance on the current geometry, the lumped
/// `node_mass` of one `material`, and `fixed_nodes` as Dirichlet unknowns.
fn element_core<const N: usize, F>(
    elements: &[[usize; N]],
    material: &ThermalMaterial,
    node_mass: &[f64],
    fixed_nodes: &[(usize, f64)],
    settings: ImplicitSettings,
    ke: F,
) -> Result<Core>
where
    F: Fn(&[usize; N]) -> Conductance<N>,
{
    let n = node_mass.len();
    let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
    for el in elements {
        for &a in el {
            for &bn in el {
                if a >= bn {
                    cols[bn].push(a);
                }
            }
        }
    }
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    col_ptr.push(0);
    for (j, c) in cols.iter_mut().enumerate() {
        c.push(j);
        c.sort_unstable();
        c.dedup();
        row_idx.extend_from_slice(c);
        col_ptr.push(row_idx.len());
    }
    drop(cols);
    let mut k = vec![0.0; row_idx.len()];
    for (e, el) in elements.iter().enumerate() {
        let ke = ke(el).map_err(|(point, det_j)| ThermalError::InvertedElement {
            element: e,
            point,
            det_j,
        })?;
        for a in 0..N {
            for bl in 0..N {
                let (r, c) = (el[a], el[bl]);
                if r < c {
                    continue;
                }
                let col = &row_idx[col_ptr[c]..col_ptr[c + 1]];
                if let Ok(p) = col.binary_search(&r) {
                    k[col_ptr[c] + p] += ke[a][bl];
                }
            }
        }
    }
    let mut fixed = vec![None; n];
    for &(a, t) in fixed_nodes {
        fixed[a] = Some(t);
    }
    Core::new(
        col_ptr,
        row_idx,
        k,
        vec![0.0; n],
        vec![material.clone()],
        node_mass.to_vec(),
        fixed,
        settings,
    )
}

#[cfg(test)]
mod tests;
