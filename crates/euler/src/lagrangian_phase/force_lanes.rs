//! The cell forces of [`LANES`] cells of a row at a time, for a grid of one material.
//!
//! The kernel covers every lane: the mixture of one material, its pressure and
//! impedances, and the hourglass resistance are formed in lanes, the corner forces cell by
//! cell ([`super::corners::corner_forces`]), with the scalar pass's operations in its
//! order, so the results are the same numbers.

use coldspray_mesh::hourglass::viscous_coefficient;
use coldspray_simd::from_fn;

use super::corners::{NodeRows, corner_forces, hourglass_vector};
use crate::mixture::Moduli;
use crate::scratch::CellForce;
use crate::vector::{LANES, Lanes, each, ld};

/// What the cell-force kernel reads for a grid of one material.
pub(super) struct ForceInput<'a> {
    pub fields: &'a crate::state::MaterialFields,
    pub mat: &'a coldspray_material::Material,
    pub moduli: &'a Moduli,
    pub viscous_pressure: &'a [f64],
    pub volume_two_thirds: &'a [f64],
    pub eps: f64,
    pub kappa: f64,
}

/// Cell forces of cells `c .. c + LANES` (x-indices `i ..` of the row whose corner
/// velocities `nodes` holds, widths `hx[i ..]`, `hy`, `hz`) into `out`, their pressures into
/// `press` (`LANES` entries), as the scalar pass forms them (the mixture of one material,
/// the hourglass resistance, the corner forces), one cell to a lane. Returns the hourglass
/// power of each cell (W).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn forces_lanes(
    inp: &ForceInput,
    c: usize,
    i: usize,
    hx: &[f64],
    hy: f64,
    hz: f64,
    nodes: &NodeRows,
    press: &mut [f64],
    out: &mut [CellForce],
) -> [f64; LANES] {
    let (f, mat, md) = (inp.fields, inp.mat, inp.moduli);
    // The mixture: `Σ φ (s − p I) − q I` and the impedances.
    let phi = ld(&f.volume_fraction, c);
    let active = phi.simd_ge(inp.eps);
    let rho = ld(&f.density, c);
    let ratio = (rho / mat.density).to_array();
    let energy = (ld(&f.energy, c) * mat.density).to_array();
    let p = Lanes::from_fn(|b| mat.eos.pressure(ratio[b], energy[b]));
    let p = active.select(p, Lanes::ZERO);
    let q = ld(inp.viscous_pressure, c);
    let sig: [Lanes; 6] = from_fn(|k| {
        let s = Lanes::ZERO + phi * ld(&f.stress[k], c);
        let s = if k < 3 { s - phi * p } else { s };
        let s = active.select(s, Lanes::ZERO);
        if k < 3 { s - q } else { s }
    });
    let k = each(rho / mat.density, |x| mat.eos.tangent_bulk_modulus(x));
    let cs = ((k + md.four_thirds_shear) / rho).sqrt();
    let zp = active.select(Lanes::ZERO + phi * rho * cs, Lanes::ZERO);
    let zs = active.select(Lanes::ZERO + phi * (rho * md.shear).sqrt(), Lanes::ZERO);
    press[..LANES].copy_from_slice(p.as_array());
    // `hourglass_resistance` where the cell has an impedance.
    let resist = zp.simd_gt(0.0) & Lanes::splat(inp.kappa).simd_gt(0.0);
    let mut hg = [[[0.0; LANES]; 3]; 4];
    let mut power = [0.0; LANES];
    if resist.any() {
        let v23 = ld(inp.volume_two_thirds, c);
        let coef = viscous_coefficient(inp.kappa, zp, v23);
        let mut h = [[Lanes::ZERO; 4]; 3];
        for a in 0..8 {
            let g = hourglass_vector(a);
            for (r, hr) in h.iter_mut().enumerate() {
                let node = nodes.0[a >> 1];
                let vel = Lanes::from_fn(|b| node[i + b + (a & 1)][r]);
                for al in 0..4 {
                    hr[al] += vel * g[al];
                }
            }
        }
        let mut pw = Lanes::ZERO;
        for al in 0..4 {
            for r in 0..3 {
                hg[al][r] = resist.select(coef * h[r][al], Lanes::ZERO).to_array();
                pw += coef * h[r][al] * h[r][al];
            }
        }
        power = resist.select(pw, Lanes::ZERO).to_array();
    }
    // `traction` and `corner_forces`, cell by cell.
    let hxl = ld(hx, i);
    let area = [Lanes::splat(hy * hz), hxl * hz, hxl * hy];
    let rows = [
        [sig[0], sig[3], sig[5]],
        [sig[3], sig[1], sig[4]],
        [sig[5], sig[4], sig[2]],
    ];
    let t: [[[f64; LANES]; 3]; 3] = from_fn(|r| from_fn(|j| (rows[r][j] * area[j]).to_array()));
    let (zp, zs) = (zp.to_array(), zs.to_array());
    for (b, o) in out.iter_mut().enumerate().take(LANES) {
        let tb = from_fn(|r| from_fn(|j| t[r][j][b]));
        let hb = from_fn(|al| from_fn(|r| hg[al][r][b]));
        corner_forces(&tb, &hb, &mut o.corner);
        o.impedance = [zp[b], zs[b]];
    }
    power
}
