//! Material properties of a cell that several stages form: the fields a coupling reads,
//! the sound speed, and the moduli formed once per solver.

use coldspray_material::{FlowFloor, Material};

use crate::state::MAX_MATERIALS;

/// `Σ φ_m` and `Σ φ_m K_m` of one cell, the fields a coupling reads, from each material's
/// `(φ_m, ρ_m)` given by `at(m)`; `K_m` is the tangent bulk modulus at `ρ_m`.
#[inline]
pub(crate) fn coupling_fields(mats: &[Material], at: impl Fn(usize) -> (f64, f64)) -> (f64, f64) {
    let mut s = 0.0;
    let mut kk = 0.0;
    for (m, mat) in mats.iter().enumerate() {
        let (phi, rho) = at(m);
        s += phi;
        if phi > 0.0 {
            kk += phi * mat.eos.tangent_bulk_modulus(rho / mat.density);
        }
    }
    (s, kk)
}

/// Volumetric closure of a cell of volume `v_cell` holding `v_void` of void, whose
/// Lagrangian step changes its volume by the factor `jac`: the ratios `r_m = V_m' / V_m` of
/// the materials (volumes `vm`, densities `rho`; `active` where above the cut-off
/// fraction `cutoff`). A cell with void closes its void first and its materials take the
/// rest of a compression; in an expansion its materials relax towards their reference
/// densities in proportion to their volumes and the void takes the rest. A cell without
/// void (at most `cutoff` of it) strains every material alike.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn volume_ratios(
    mats: &[Material],
    cutoff: f64,
    v_void: f64,
    v_cell: f64,
    jac: f64,
    active: &[bool; MAX_MATERIALS],
    vm: &[f64; MAX_MATERIALS],
    rho: &[f64; MAX_MATERIALS],
) -> [f64; MAX_MATERIALS] {
    let nm = mats.len();
    let v_active: f64 = (0..nm).filter(|&m| active[m]).map(|m| vm[m]).sum();
    let dv = v_cell * (jac - 1.0);
    let mut r = [1.0; MAX_MATERIALS];
    if v_void > cutoff * v_cell {
        if v_active > 0.0 {
            if dv <= 0.0 {
                let rem = dv - dv.max(-v_void);
                for m in 0..nm {
                    if active[m] {
                        r[m] = 1.0 + rem / v_active;
                    }
                }
            } else {
                for m in 0..nm {
                    if active[m] {
                        let share = dv * vm[m] / v_active;
                        let cap = (vm[m] * (rho[m] / mats[m].density - 1.0)).max(0.0);
                        r[m] = 1.0 + share.min(cap) / vm[m];
                    }
                }
            }
        }
    } else {
        r = [jac; MAX_MATERIALS];
    }
    r
}

/// Longitudinal sound speed `sqrt((K_t + 4G/3)/ρ)` at density `rho` (m/s).
#[inline]
pub(crate) fn sound_speed(m: &Material, rho: f64) -> f64 {
    let k = m.eos.tangent_bulk_modulus(rho / m.density);
    ((k + 4.0 / 3.0 * m.shear_modulus()) / rho).sqrt()
}

/// Euclidean length of `v`.
#[inline]
pub(crate) fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Moduli that [`Material`] computes with a division on every call, and the flow-stress
/// floor of its hardening law, formed once when the solver is built (by the same
/// operations, so to the same bits).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Moduli {
    /// Shear modulus `G` (Pa).
    pub shear: f64,
    /// `4G/3`, the shear part of the longitudinal modulus (Pa).
    pub four_thirds_shear: f64,
    /// The hardening law's flow stress bound by temperature, for the elastic check.
    pub floor: FlowFloor,
}

impl Moduli {
    pub(crate) fn of(m: &Material) -> Moduli {
        let g = m.shear_modulus();
        Moduli {
            shear: g,
            four_thirds_shear: 4.0 / 3.0 * g,
            floor: FlowFloor::new(&m.hardening),
        }
    }

    /// The moduli of each material, in index order.
    pub(crate) fn all(mats: &[Material]) -> [Moduli; MAX_MATERIALS] {
        std::array::from_fn(|m| mats.get(m).map(Moduli::of).unwrap_or_default())
    }

    /// [`sound_speed`] of material `m` at density `rho` (m/s).
    #[inline]
    pub(crate) fn sound_speed(&self, m: &Material, rho: f64) -> f64 {
        let k = m.eos.tangent_bulk_modulus(rho / m.density);
        ((k + self.four_thirds_shear) / rho).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing;

    #[test]
    fn hoisted_sound_speed_has_the_same_bits() {
        for mat in [testing::peek(), testing::copper()] {
            let md = Moduli::of(&mat);
            for f in [0.5, 0.9, 1.0, 1.1, 1.7] {
                let rho = f * mat.density;
                assert_eq!(
                    md.sound_speed(&mat, rho).to_bits(),
                    sound_speed(&mat, rho).to_bits()
                );
            }
        }
    }
}
