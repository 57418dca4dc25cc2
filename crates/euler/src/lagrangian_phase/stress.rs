//! Pass 3 of the Lagrangian phase, cell by cell: strain rate, the mixed-cell closure, the
//! Jaumann rotation and radial return, the bulk viscosity, density, energy and
//! temperature to `t + dt`, and the stable step.

use coldspray_material::{Material, ReturnMapping, ReturnSettings, SymTensor, radial_return_warm};

use super::corners::{max_speed, velocity_divergence, velocity_gradient};
use crate::error::EulerError;
use crate::mixture::{Moduli, volume_ratios};
use crate::par::SplitMut;
use crate::settings::EulerSettings;
use crate::state::MAX_MATERIALS;
use crate::step::StableStep;

/// Outcome of the stress-update pass of one cell (combined deterministically).
#[derive(Clone, Debug)]
pub(super) struct CellOutcome {
    pub(super) stable: StableStep,
    pub(super) error: Option<(usize, EulerError)>,
}

impl CellOutcome {
    pub(super) const NONE: CellOutcome = CellOutcome {
        stable: StableStep::NONE,
        error: None,
    };

    pub(super) fn combine(a: CellOutcome, b: CellOutcome) -> CellOutcome {
        let error = match (a.error, b.error) {
            (Some(x), Some(y)) => Some(if x.0 <= y.0 { x } else { y }),
            (x, None) => x,
            (None, y) => y,
        };
        CellOutcome {
            stable: a.stable.min(b.stable),
            error,
        }
    }

    pub(super) fn failed(c: usize, e: EulerError) -> CellOutcome {
        CellOutcome {
            stable: StableStep::NONE,
            error: Some((c, e)),
        }
    }
}

/// One material's fields the stress update writes, over the cells of one task's chunk:
/// entry `x` is cell `x` of the chunk.
#[derive(Default)]
pub(super) struct MatChunk<'a> {
    pub(super) rho: &'a mut [f64],
    pub(super) e: &'a mut [f64],
    pub(super) ep: &'a mut [f64],
    pub(super) t: &'a mut [f64],
    pub(super) s: [&'a mut [f64]; 6],
    pub(super) vol: &'a mut [f64],
    pub(super) mass: &'a mut [f64],
}

impl SplitMut for MatChunk<'_> {
    fn split(self, at: usize, len: usize) -> (Self, Self) {
        let (rho, rho_b) = self.rho.split(at, len);
        let (e, e_b) = self.e.split(at, len);
        let (ep, ep_b) = self.ep.split(at, len);
        let (t, t_b) = self.t.split(at, len);
        let (s, s_b) = self.s.split(at, len);
        let (vol, vol_b) = self.vol.split(at, len);
        let (mass, mass_b) = self.mass.split(at, len);
        (
            MatChunk {
                rho,
                e,
                ep,
                t,
                s,
                vol,
                mass,
            },
            MatChunk {
                rho: rho_b,
                e: e_b,
                ep: ep_b,
                t: t_b,
                s: s_b,
                vol: vol_b,
                mass: mass_b,
            },
        )
    }
}

/// Everything the stress update writes over one task's chunk of cells (entry `x` is cell
/// `x` of the chunk): the fields of each material (empty past the last) and of the cell.
#[derive(Default)]
pub(super) struct CellsChunk<'a> {
    pub(super) m: [MatChunk<'a>; MAX_MATERIALS],
    pub(super) void_vol: &'a mut [f64],
    pub(super) qv: &'a mut [f64],
    pub(super) touched: &'a mut [bool],
}

impl SplitMut for CellsChunk<'_> {
    fn split(self, at: usize, len: usize) -> (Self, Self) {
        let (m, m_b) = self.m.split(at, len);
        let (void_vol, void_vol_b) = self.void_vol.split(at, len);
        let (qv, qv_b) = self.qv.split(at, len);
        let (touched, touched_b) = self.touched.split(at, len);
        (
            CellsChunk {
                m,
                void_vol,
                qv,
                touched,
            },
            CellsChunk {
                m: m_b,
                void_vol: void_vol_b,
                qv: qv_b,
                touched: touched_b,
            },
        )
    }
}

/// Everything the stress update of a cell reads besides the node velocities and the
/// fields it updates ([`CellsChunk`]).
pub(super) struct StressKernel<'a> {
    pub(super) mats: &'a [Material],
    pub(super) moduli: &'a [Moduli; MAX_MATERIALS],
    /// Volume fraction of each material (empty past the last).
    pub(super) phi: [&'a [f64]; MAX_MATERIALS],
    /// Pressure of each material at `t` (empty past the last).
    pub(super) p: [&'a [f64]; MAX_MATERIALS],
    pub(super) nm: usize,
    pub(super) st: &'a EulerSettings,
    pub(super) dt: f64,
    pub(super) void_frac: &'a [f64],
}

impl StressKernel<'_> {
    /// Stress update of cell `c` (widths `h`, corner velocities `v`). Returns its outcome
    /// and its plastic work (J).
    pub(super) fn cell(
        &self,
        out: &mut CellsChunk,
        x: usize,
        c: usize,
        h: [f64; 3],
        v: &[[f64; 8]; 3],
    ) -> (CellOutcome, f64) {
        let (nm, dt) = (self.nm, self.dt);
        let v_cell = h[0] * h[1] * h[2];
        let phi: [f64; MAX_MATERIALS] =
            std::array::from_fn(|m| if m < nm { self.phi[m][c] } else { 0.0 });
        if !phi.iter().any(|&p| p > 0.0) {
            // Void: only the volume change matters.
            let jac = 1.0 + dt * velocity_divergence(v, h);
            out.void_vol[x] = (v_cell * jac).max(0.0);
            out.qv[x] = 0.0;
            out.touched[x] = jac != 1.0;
            for f in out.m.iter_mut().take(nm) {
                f.vol[x] = 0.0;
                f.mass[x] = 0.0;
            }
            return (CellOutcome::NONE, 0.0);
        }
        let l = velocity_gradient(v, h);
        let div = l[0][0] + l[1][1] + l[2][2];
        let jac = 1.0 + dt * div;
        if jac.is_nan() || jac <= 0.0 {
            let e = EulerError::InvertedCell {
                cell: c,
                jacobian: jac,
            };
            return (CellOutcome::failed(c, e), 0.0);
        }
        let vmax = max_speed(v);
        let rho: [f64; MAX_MATERIALS] =
            std::array::from_fn(|m| if m < nm { out.m[m].rho[x] } else { 0.0 });
        let eps = self.st.cutoff_fraction;
        let active: [bool; MAX_MATERIALS] = std::array::from_fn(|m| m < nm && phi[m] >= eps);
        let vm: [f64; MAX_MATERIALS] = std::array::from_fn(|m| phi[m] * v_cell);
        let v_void = self.void_frac[c] * v_cell;
        let r = volume_ratios(self.mats, eps, v_void, v_cell, jac, &active, &vm, &rho);
        let d_dev = {
            let m3 = div / 3.0;
            SymTensor([
                l[0][0] - m3,
                l[1][1] - m3,
                l[2][2] - m3,
                0.5 * (l[0][1] + l[1][0]),
                0.5 * (l[1][2] + l[2][1]),
                0.5 * (l[2][0] + l[0][2]),
            ])
        };
        let w = [
            [0.0, 0.5 * (l[0][1] - l[1][0]), 0.5 * (l[0][2] - l[2][0])],
            [0.5 * (l[1][0] - l[0][1]), 0.0, 0.5 * (l[1][2] - l[2][1])],
            [0.5 * (l[2][0] - l[0][2]), 0.5 * (l[2][1] - l[1][2]), 0.0],
        ];
        let ell = h[0].min(h[1]).min(h[2]);
        let mut v_new_sum = 0.0;
        let mut q_sum = 0.0;
        let mut wp_sum = 0.0;
        let mut changed = jac != 1.0;
        let mut outcome = CellOutcome::NONE;
        for m in 0..nm {
            let f = &mut out.m[m];
            let v_new = vm[m] * r[m];
            v_new_sum += v_new;
            f.vol[x] = v_new;
            f.mass[x] = rho[m] * vm[m];
            if !active[m] {
                continue;
            }
            if r[m] != 1.0 {
                changed = true;
            }
            let st = &self.st;
            let mat = &self.mats[m];
            let rho_new = rho[m] / r[m];
            let dev = d_dev.0;
            let strain_zero = r[m] == 1.0
                && dev.iter().all(|&x| x == 0.0)
                && w.iter().flatten().all(|&x| x == 0.0);
            let cs = self.moduli[m].sound_speed(mat, rho_new);
            let ev = r[m] - 1.0;
            let evr = ev / dt;
            let (q, qq) = viscosity(st, rho_new, ell, cs, evr);
            if !strain_zero {
                match self.material_update(f, x, c, m, &d_dev, &w, rho[m], rho_new, q, ev) {
                    Ok(wp) => wp_sum += wp * v_new,
                    Err(e) => return (CellOutcome::failed(c, e), 0.0),
                }
            }
            q_sum += q * v_new;
            // Stable step with the bulk viscosity (LS-DYNA form).
            let dtc = st.cfl * ell / ((qq * qq + cs * cs).sqrt() + qq + vmax);
            outcome.stable = outcome.stable.min(StableStep { dt: dtc, cell: c });
        }
        let v_lag = v_cell * jac;
        out.void_vol[x] = (v_lag - v_new_sum).max(0.0);
        out.qv[x] = q_sum / v_lag;
        out.touched[x] = changed;
        (outcome, wp_sum)
    }

    /// Jaumann rotation, radial return, energy and temperature of material `m` in cell `c`
    /// (density `rho` to `rho_new`, bulk viscosity `q`, volumetric strain `ev`). Writes its
    /// new state to entry `x` of `f` and returns its plastic work per volume (J/m³).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn material_update(
        &self,
        f: &mut MatChunk,
        x: usize,
        c: usize,
        m: usize,
        d_dev: &SymTensor,
        w: &[[f64; 3]; 3],
        rho: f64,
        rho_new: f64,
        q: f64,
        ev: f64,
    ) -> Result<f64, EulerError> {
        let (mat, dt) = (&self.mats[m], self.dt);
        let dev = d_dev.0;
        let (s_old, e_old, ep_old, t_old) = (
            SymTensor(std::array::from_fn(|k| f.s[k][x])),
            f.e[x],
            f.ep[x],
            f.t[x],
        );
        let p_old = self.p[m][c];
        // Jaumann rotation s + dt (W s − s W).
        let sm = [
            [s_old.0[0], s_old.0[3], s_old.0[5]],
            [s_old.0[3], s_old.0[1], s_old.0[4]],
            [s_old.0[5], s_old.0[4], s_old.0[2]],
        ];
        let mut rot = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let mut x = 0.0;
                for k in 0..3 {
                    x += w[i][k] * sm[k][j] - sm[i][k] * w[k][j];
                }
                rot[i][j] = sm[i][j] + dt * x;
            }
        }
        let g = self.moduli[m].shear;
        let trial = SymTensor([
            rot[0][0] + 2.0 * g * dt * dev[0],
            rot[1][1] + 2.0 * g * dt * dev[1],
            rot[2][2] + 2.0 * g * dt * dev[2],
            0.5 * (rot[0][1] + rot[1][0]) + 2.0 * g * dt * dev[3],
            0.5 * (rot[1][2] + rot[2][1]) + 2.0 * g * dt * dev[4],
            0.5 * (rot[2][0] + rot[0][2]) + 2.0 * g * dt * dev[5],
        ]);
        // A trial stress at or below the law's bound at this temperature is elastic, as the
        // return would find: no evaluation of the law. (A NaN fails the test.)
        let floor = self.moduli[m].floor.at(t_old);
        let rr = if 1.5 * trial.dot(&trial) <= floor * floor {
            ReturnMapping {
                deviatoric_stress: trial,
                plastic_increment: 0.0,
                plastic_work: 0.0,
                yield_stress: floor,
                iterations: 0,
            }
        } else {
            // Started from the over-stress of the trial over the old stress: in plastic flow
            // the old stress sits at the flow stress of the old rate, close to the new one.
            let mises = |s: &SymTensor| (1.5 * s.dot(s)).sqrt();
            let over = mises(&trial) - mises(&s_old);
            radial_return_warm(
                &mat.hardening,
                trial,
                g,
                ep_old,
                t_old,
                dt,
                &[],
                &ReturnSettings::default(),
                over / (3.0 * g),
            )
        };
        let s_new = rr.deviatoric_stress;
        let dw_dev = 0.5 * (s_old + s_new).dot(d_dev) * dt;
        let rho_mid = 0.5 * (rho + rho_new);
        let e_pred = e_old + (dw_dev - (p_old + q) * ev) / rho_mid;
        let p_new = mat
            .eos
            .pressure(rho_new / mat.density, mat.density * e_pred);
        let e_new = e_old + (dw_dev - (0.5 * (p_old + p_new) + q) * ev) / rho_mid;
        let t_new = if rr.plastic_work > 0.0 {
            mat.specific_heat.heat(
                t_old,
                mat.inelastic_heat_fraction * rr.plastic_work / rho_new,
            )
        } else {
            t_old
        };
        if rho_new.is_nan() || rho_new <= 0.0 {
            return Err(EulerError::NonPositiveDensity {
                cell: c,
                material: m,
                density: rho_new,
            });
        }
        for (field, ok) in [
            ("deviatoric stress", s_new.is_finite()),
            ("internal energy", e_new.is_finite()),
            ("temperature", t_new.is_finite()),
            ("density", rho_new.is_finite()),
        ] {
            if !ok {
                return Err(EulerError::NonFinite {
                    cell: c,
                    material: m,
                    field,
                });
            }
        }
        for k in 0..6 {
            f.s[k][x] = s_new.0[k];
        }
        f.e[x] = e_new;
        f.ep[x] = ep_old + rr.plastic_increment;
        f.t[x] = t_new;
        f.rho[x] = rho_new;
        Ok(rr.plastic_work)
    }
}

/// Bulk viscosity of a material in a cell: the pressure `q = ρ ℓ (C_q² ℓ ε̇_v² − C_l c ε̇_v)`
/// (Pa) and the velocity `Q = C_l c + C_q² ℓ |ε̇_v|` (m/s) of the stable step
/// `ℓ / (Q + sqrt(Q² + c²))`, from its density, the cell's length `ℓ`, the wave speed `c`
/// and the volumetric strain rate `ε̇_v`; both 0 unless `ε̇_v < 0`.
#[inline(always)]
pub(super) fn viscosity(st: &EulerSettings, rho: f64, ell: f64, cs: f64, evr: f64) -> (f64, f64) {
    if evr < 0.0 {
        let cq2 = st.quadratic_viscosity * st.quadratic_viscosity;
        (
            rho * ell * (cq2 * ell * evr * evr - st.linear_viscosity * cs * evr),
            st.linear_viscosity * cs + cq2 * ell * (-evr),
        )
    } else {
        (0.0, 0.0)
    }
}

/// Bulk viscosity pressure `q` (Pa) of the stress update (see
/// [`crate::EulerSettings::quadratic_viscosity`]) for a material of density `density`
/// (kg/m³) and wave speed `wave_speed` (m/s) in a cell of smallest width `length` (m) at the
/// volumetric strain rate `volumetric_rate` (1/s).
pub fn bulk_viscosity_pressure(
    settings: &EulerSettings,
    density: f64,
    length: f64,
    wave_speed: f64,
    volumetric_rate: f64,
) -> f64 {
    viscosity(settings, density, length, wave_speed, volumetric_rate).0
}
