//! The central-difference update of a body's nodes over one step, for the 3D solid
//! (`D = 3`) and the r–z solid (`D = 2`, `[r, z]`): `v^{n+½} = v^{n−½} + Δt^n (f_ext −
//! f_int) / m`, then the constraints (a prescribed velocity, the held components), the
//! rigid wall, the external work `(Δt^n f_ext + m Δv_reaction) · ½(v^{n−½} + v^{n+½})`,
//! and `x^{n+1} = x^n + Δt^{n+½} v^{n+½}`; the external forces are zeroed.

use rayon::prelude::*;

use crate::rigid_wall::RigidWall;

/// Node chunks no smaller than this go to one task.
const MIN_CHUNK: usize = 256;

/// The constraint bit of a prescribed velocity (bits `0 .. D` hold components `0 .. D`).
pub(crate) const fn prescribed<const D: usize>() -> u8 {
    1 << D
}

/// The node arrays of one update (one entry per node).
pub(crate) struct Nodes<'a, const D: usize> {
    pub positions: &'a mut [[f64; D]],
    pub velocities: &'a mut [[f64; D]],
    pub internal_forces: &'a [[f64; D]],
    pub external_forces: &'a mut [[f64; D]],
    pub inverse_masses: &'a [f64],
    pub masses: &'a [f64],
    pub constraints: &'a [u8],
    pub prescribed: &'a [[f64; D]],
    pub external_work: &'a mut [f64],
    pub wall_work: &'a mut [f64],
    pub wall_impulse: &'a mut [f64],
}

/// A point of the body in space: itself in 3D, `[r, 0, z]` in the r–z plane.
#[inline(always)]
fn in_space<const D: usize>(p: [f64; D]) -> [f64; 3] {
    if D == 3 {
        std::array::from_fn(|i| p[i])
    } else {
        [p[0], 0.0, p[D - 1]]
    }
}

/// A vector in space back in the body's coordinates.
#[inline(always)]
fn in_body<const D: usize>(v: [f64; 3]) -> [f64; D] {
    if D == 3 {
        std::array::from_fn(|i| v[i])
    } else {
        std::array::from_fn(|i| v[2 * i])
    }
}

/// Advance `nodes` by the step `dt` (s), their velocities over the interval `dtv =
/// ½(Δt^{n−½} + Δt^{n+½})` (s) (see the module documentation).
pub(crate) fn advance<const D: usize>(
    nodes: Nodes<'_, D>,
    dt: f64,
    dtv: f64,
    wall: Option<&RigidWall>,
) {
    let held = prescribed::<D>();
    (
        nodes.positions.par_iter_mut(),
        nodes.velocities.par_iter_mut(),
        nodes.internal_forces.par_iter(),
        nodes.external_forces.par_iter_mut(),
        nodes.inverse_masses.par_iter(),
        nodes.masses.par_iter(),
        nodes.constraints.par_iter(),
        nodes.prescribed.par_iter(),
        nodes.external_work.par_iter_mut(),
        nodes.wall_work.par_iter_mut(),
        nodes.wall_impulse.par_iter_mut(),
    )
        .into_par_iter()
        .with_min_len(MIN_CHUNK)
        .for_each(
            |(x, v, fi, fe, inv_m, &m, &c, vp, w_ext, w_wall, impulse)| {
                let old = *v;
                let mut vn = [0.0; D];
                for d in 0..D {
                    vn[d] = old[d] + dtv * inv_m * (fe[d] - fi[d]);
                }
                // Reaction of a prescribed velocity: its work `m Δv · ½(v^{n−½} + v^{n+½})`
                // counts as external work (symmetry reactions do none).
                let mut reaction = [0.0; D];
                if c != 0 {
                    if c & held != 0 {
                        reaction = std::array::from_fn(|d| vp[d] - vn[d]);
                        vn = *vp;
                    }
                    for (d, vd) in vn.iter_mut().enumerate() {
                        if c & (1 << d) != 0 {
                            *vd = 0.0;
                        }
                    }
                }
                if let Some(w) = wall {
                    let mut v3 = in_space(vn);
                    let contact = w.constrain(in_space(*x), in_space(old), &mut v3, m, dt);
                    vn = in_body(v3);
                    *w_wall += contact.work;
                    *impulse += contact.impulse;
                }
                let mut ext = 0.0;
                for d in 0..D {
                    ext += (dtv * fe[d] + m * reaction[d]) * 0.5 * (old[d] + vn[d]);
                }
                *w_ext += ext;
                for d in 0..D {
                    x[d] += dt * vn[d];
                }
                *v = vn;
                *fe = [0.0; D];
            },
        );
}
