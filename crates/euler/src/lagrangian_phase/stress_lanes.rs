//! The stress update of [`LANES`] cells of a row at a time, for a grid of one material.
//!
//! Most cells of a substrate are filled with the material, hold no void and stay elastic
//! in a step. For such cells the kernel does the operations of the scalar update
//! ([`StressKernel::cell`], [`StressKernel::material_update`]) in the same order, one cell
//! to a lane, so the results are the same numbers; the equation of state and the
//! flow-stress floor are evaluated lane by lane through the scalar functions. A lane it
//! does not cover (void, a cell holding void or below the cutoff fraction, an inverted
//! cell, a trial stress above the floor, a state the scalar update would reject) is left
//! untouched, for the scalar update.

use coldspray_simd::from_fn;

use super::corners::{NodeRows, SIGNS};
use super::stress::{CellsChunk, StressKernel};
use crate::vector::{LANES, Lanes, each, ld};

/// `a : b` of two symmetric tensors in Voigt order, as [`coldspray_material::SymTensor::dot`].
#[inline(always)]
fn dot(a: &[Lanes; 6], b: &[Lanes; 6]) -> Lanes {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
}

/// What the kernel did: a bit per lane it updated, and the stable step of each of those.
pub(super) struct Done {
    pub mask: u32,
    pub dt: [f64; LANES],
}

impl StressKernel<'_> {
    /// Stress update of cells `c .. c + LANES` (entries `x ..` of `out`), x-indices `i ..`
    /// of the row whose corner velocities `nodes` holds, widths `hx[i ..]`, `hy`, `hz`.
    /// Material 0 must be the only material. Writes the lanes it covers (see the module
    /// docs) and only those.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn cells_lanes(
        &self,
        out: &mut CellsChunk,
        x: usize,
        c: usize,
        i: usize,
        hx: &[f64],
        hy: f64,
        hz: f64,
        nodes: &NodeRows,
    ) -> Done {
        debug_assert_eq!(self.nm, 1);
        let (f, mat, md, st, dt) = (
            &mut out.m[0],
            &self.mats[0],
            &self.moduli[0],
            &self.st,
            self.dt,
        );
        // Corner velocities by component and corner, as `NodeRows::corners`.
        let v: [[Lanes; 8]; 3] =
            from_fn(|d| from_fn(|a| Lanes::from_fn(|b| nodes.0[a >> 1][i + b + (a & 1)][d])));
        let h = [ld(hx, i), Lanes::splat(hy), Lanes::splat(hz)];
        let v_cell = h[0] * h[1] * h[2];
        let phi = ld(self.phi[0], c);
        // `velocity_gradient`.
        let inv: [Lanes; 3] = from_fn(|j| Lanes::ONE / (h[j] * 4.0));
        let l: [[Lanes; 3]; 3] = from_fn(|r| {
            from_fn(|j| {
                let mut s = Lanes::ZERO;
                for a in 0..8 {
                    s += v[r][a] * SIGNS[j][a];
                }
                s * inv[j]
            })
        });
        let div = l[0][0] + l[1][1] + l[2][2];
        let jac = Lanes::ONE + div * dt;
        // `max_speed`.
        let mut sq = Lanes::ZERO;
        for a in 0..8 {
            sq = sq.max(v[0][a] * v[0][a] + v[1][a] * v[1][a] + v[2][a] * v[2][a]);
        }
        let vmax = sq.sqrt();
        let rho = ld(f.rho, x);
        let eps = st.cutoff_fraction;
        let vm = phi * v_cell;
        let void = Lanes::from_fn(|b| self.void_frac[c + b]) * v_cell;
        // The cells this kernel covers: filled (no void share, so `r = jac`), not inverted.
        let base = phi.simd_gt(0.0)
            & phi.simd_ge(eps)
            & !void.simd_gt(v_cell * eps)
            & jac.simd_gt(0.0)
            & jac.abs().simd_lt(f64::INFINITY);
        if base.to_bitmask() == 0 {
            return Done {
                mask: 0,
                dt: [0.0; LANES],
            };
        }
        let r = jac;
        let m3 = div / 3.0;
        let dev = [
            l[0][0] - m3,
            l[1][1] - m3,
            l[2][2] - m3,
            (l[0][1] + l[1][0]) * 0.5,
            (l[1][2] + l[2][1]) * 0.5,
            (l[2][0] + l[0][2]) * 0.5,
        ];
        let z = Lanes::ZERO;
        let w = [
            [z, (l[0][1] - l[1][0]) * 0.5, (l[0][2] - l[2][0]) * 0.5],
            [(l[1][0] - l[0][1]) * 0.5, z, (l[1][2] - l[2][1]) * 0.5],
            [(l[2][0] - l[0][2]) * 0.5, (l[2][1] - l[1][2]) * 0.5, z],
        ];
        let ell = h[0].min(h[1]).min(h[2]);
        let v_new = vm * r;
        let rho_new = rho / r;
        let mut still = r.simd_eq(1.0);
        for x in dev.iter().chain(w.iter().flatten()) {
            still &= x.simd_eq(0.0);
        }
        // `Moduli::sound_speed`.
        let k = each(rho_new / mat.density, |x| mat.eos.tangent_bulk_modulus(x));
        let cs = ((k + md.four_thirds_shear) / rho_new).sqrt();
        let ev = r - 1.0;
        let evr = ev / dt;
        let compress = evr.simd_lt(0.0);
        // `viscosity`.
        let (cq2, cl) = (
            st.quadratic_viscosity * st.quadratic_viscosity,
            st.linear_viscosity,
        );
        let q = compress.select(
            rho_new * ell * (ell * cq2 * evr * evr - cs * cl * evr),
            Lanes::ZERO,
        );
        let qq = compress.select(cs * cl + ell * cq2 * (-evr), Lanes::ZERO);
        let dtc = (ell * st.cfl) / ((qq * qq + cs * cs).sqrt() + qq + vmax);
        // `material_update`, elastic.
        let (s_old, e_old, ep_old, t_old): ([Lanes; 6], _, _, _) = (
            from_fn(|k| ld(f.s[k], x)),
            ld(f.e, x),
            ld(f.ep, x),
            ld(f.t, x),
        );
        let p_old = ld(self.p[0], c);
        let sm = [
            [s_old[0], s_old[3], s_old[5]],
            [s_old[3], s_old[1], s_old[4]],
            [s_old[5], s_old[4], s_old[2]],
        ];
        let rot: [[Lanes; 3]; 3] = from_fn(|a| {
            from_fn(|b| {
                let mut x = Lanes::ZERO;
                for k in 0..3 {
                    x += w[a][k] * sm[k][b] - sm[a][k] * w[k][b];
                }
                sm[a][b] + x * dt
            })
        });
        let g2 = 2.0 * md.shear * dt;
        let trial = [
            rot[0][0] + dev[0] * g2,
            rot[1][1] + dev[1] * g2,
            rot[2][2] + dev[2] * g2,
            (rot[0][1] + rot[1][0]) * 0.5 + dev[3] * g2,
            (rot[1][2] + rot[2][1]) * 0.5 + dev[4] * g2,
            (rot[2][0] + rot[0][2]) * 0.5 + dev[5] * g2,
        ];
        let floor = each(t_old, |t| md.floor.at(t));
        let elastic = (dot(&trial, &trial) * 1.5).simd_le(floor * floor);
        let sum: [Lanes; 6] = from_fn(|k| s_old[k] + trial[k]);
        let dw_dev = dot(&sum, &dev) * 0.5 * dt;
        let rho_mid = (rho + rho_new) * 0.5;
        let e_pred = e_old + (dw_dev - (p_old + q) * ev) / rho_mid;
        let ratio = rho_new / mat.density;
        let energy = e_pred * mat.density;
        let (ra, ea) = (ratio.to_array(), energy.to_array());
        let p_new = Lanes::from_fn(|b| mat.eos.pressure(ra[b], ea[b]));
        let e_new = e_old + (dw_dev - ((p_old + p_new) * 0.5 + q) * ev) / rho_mid;
        let finite = |x: Lanes| x.abs().simd_lt(f64::INFINITY);
        let accepted =
            elastic & rho_new.simd_gt(0.0) & finite(rho_new) & finite(e_new) & finite(t_old);
        let done = base & (still | accepted);
        let mask = done.to_bitmask() & ((1 << LANES) - 1);
        // Outputs: an unmoved cell keeps its material state.
        let s_out: [[f64; LANES]; 6] = from_fn(|k| still.select(s_old[k], trial[k]).to_array());
        let e_out = still.select(e_old, e_new).to_array();
        let ep_out = still.select(ep_old, ep_old + 0.0).to_array();
        let rho_out = still.select(rho, rho_new).to_array();
        let v_lag = v_cell * jac;
        let vol = v_new.to_array();
        let mass = (rho * vm).to_array();
        let gap = (v_lag - (Lanes::ZERO + v_new)).to_array();
        let qv = ((Lanes::ZERO + q * v_new) / v_lag).to_array();
        let touched = jac.simd_ne(1.0).to_bitmask();
        for b in 0..LANES {
            if (mask >> b) & 1 == 1 {
                let y = x + b;
                f.vol[y] = vol[b];
                f.mass[y] = mass[b];
                for k in 0..6 {
                    f.s[k][y] = s_out[k][b];
                }
                f.e[y] = e_out[b];
                f.ep[y] = ep_out[b];
                f.rho[y] = rho_out[b];
                out.void_vol[y] = gap[b].max(0.0);
                out.qv[y] = qv[b];
                out.touched[y] = (touched >> b) & 1 == 1;
            }
        }
        Done {
            mask,
            dt: dtc.to_array(),
        }
    }
}
