//! The kernel of the axisymmetric ring element: one quad's stress update and internal forces
//! over one step, in the order of the hexahedron's (`crate::element`): mid-step geometry
//! `x^{n−½} = x^n − ½Δt v^{n−½}` gives `L` and the hoop rate `v̄_r / r̄`; the old stress is
//! rotated objectively in the r–z plane; the deviator gets the elastic trial `2G dev(D) Δt`
//! and is returned to the yield surface (with the adiabatic heating of the 3D solid); the
//! pressure comes from the equation of state at `ρ/ρ0 = V0/V`; forces of the volume-weighted
//! ring (Benson 1992, §2.4), `f_a = 2π r̄ (σ − q) · b_a + 2π A (σ_θθ − q) / 4 e_r`, plus
//! hourglass forces; the stable step.

use coldspray_material::{Material, SymTensor};
use coldspray_mesh::hourglass::viscous_coefficient;

use crate::bulk_viscosity;
use crate::element::{ElementEnergy, Flow, YieldCache, plastic_flow};
use crate::error::LagrangeError;
use crate::rz::quad4::{
    QuadGeometry, characteristic_length, geometry, hourglass_shape, rate_of_deformation,
    stable_length, velocity_gradient,
};
use crate::settings::{HourglassForm, SolverSettings, StressRate};
use crate::stress_rate::{Mat3, jaumann, mul_transpose, polar_rotation, rotate};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// What every element shares during one pass.
pub(crate) struct Context<'a> {
    pub material: &'a Material,
    pub settings: &'a SolverSettings,
    pub shear_modulus: f64,
    pub dilatational_modulus: f64,
    pub positions: &'a [[f64; 2]],
    pub velocities: &'a [[f64; 2]],
    pub reference: &'a [[f64; 2]],
    /// The step `Δt^{n−½}` over which the stress is advanced (s).
    pub dt: f64,
}

/// What does not change for an element during a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fixed {
    /// Nodes, counter-clockwise.
    pub nodes: [usize; 4],
    /// One-point reference ring volume `V0 = 2π r̄0 A0` (m³).
    pub reference_volume: f64,
    /// `M / m_a`: the element's mass over the share of it each node gets (–, ≥ 1).
    pub inverse_shares: [f64; 4],
}

/// The state of one element, borrowed from the body's arrays.
pub(crate) struct State<'a> {
    pub stress: &'a mut SymTensor,
    pub eqps: &'a mut f64,
    pub temperature: &'a mut f64,
    pub energy: &'a mut ElementEnergy,
    pub volume: &'a mut f64,
    pub hourglass: &'a mut [f64; 2],
    pub rotation: &'a mut Mat3,
    pub yield_cache: &'a mut YieldCache,
    pub forces: &'a mut [[f64; 2]; 4],
}

#[inline]
fn check(element: usize, g: &QuadGeometry) -> Result<f64, LagrangeError> {
    let volume = g.volume();
    if !volume.is_finite() {
        Err(LagrangeError::NonFinite {
            element,
            quantity: "volume",
        })
    } else if g.area <= 0.0 || g.radius <= 0.0 {
        Err(LagrangeError::InvertedElement { element, volume })
    } else {
        Ok(volume)
    }
}

/// Advance one element from `t^{n−1}` to `t^n`, write its internal nodal forces (N, of the
/// whole ring) and return its stable step `Δt_e = L / (Q + sqrt(Q² + c²))` (s).
#[inline]
pub(crate) fn update(
    ctx: &Context<'_>,
    element: usize,
    fixed: &Fixed,
    st: State<'_>,
) -> Result<f64, LagrangeError> {
    let x = fixed.nodes.map(|n| ctx.positions[n]);
    let v = fixed.nodes.map(|n| ctx.velocities[n]);
    let dt = ctx.dt;
    let g = geometry(&x);
    let volume = check(element, &g)?;

    let mut d = SymTensor::ZERO;
    let mut spin = 0.0;
    let mut mid_volume = volume;
    if dt > 0.0 {
        let xm: [[f64; 2]; 4] =
            std::array::from_fn(|a| [x[a][0] - 0.5 * dt * v[a][0], x[a][1] - 0.5 * dt * v[a][1]]);
        let gm = geometry(&xm);
        mid_volume = check(element, &gm)?;
        let (l, hoop) = velocity_gradient(&gm, &v);
        (d, spin) = rate_of_deformation(&l, hoop);
    }

    let old = *st.stress;
    let rotated = match ctx.settings.stress_rate {
        // W_zx of the frame (x, y, z) = (r, θ, z).
        StressRate::Jaumann => jaumann(&old, [0.0, 0.0, spin], dt),
        StressRate::GreenNaghdi => {
            let x0 = fixed.nodes.map(|n| ctx.reference[n]);
            let g0 = geometry(&x0);
            let mut f = [[0.0; 3]; 3];
            for a in 0..4 {
                for (i, fi) in [0usize, 2].into_iter().enumerate() {
                    for (j, fj) in [0usize, 2].into_iter().enumerate() {
                        f[fi][fj] += x[a][i] * g0.b[a][j] / g0.area;
                    }
                }
            }
            f[1][1] = g.radius / g0.radius;
            let r = polar_rotation(&f).ok_or(LagrangeError::InvertedElement { element, volume })?;
            let dr = mul_transpose(&r, st.rotation);
            *st.rotation = r;
            rotate(&old, &dr)
        }
    };

    let m = ctx.material;
    let gm = ctx.shear_modulus;
    let strain = d.scale(dt);
    let trial = rotated.deviator().add_scaled(&strain.deviator(), 2.0 * gm);
    let v0 = fixed.reference_volume;
    let ratio = v0 / volume;
    let pressure = m.eos.pressure(ratio, st.energy.internal / v0);
    let density = m.density * ratio;

    let t = *st.temperature;
    let q_trial2 = 1.5 * trial.dot(&trial);
    let cache = *st.yield_cache;
    let deviator = if t <= cache.temperature && q_trial2 <= cache.yield_stress * cache.yield_stress
    {
        trial
    } else {
        let mut flow = Flow {
            eqps: *st.eqps,
            temperature: t,
            plastic: st.energy.plastic,
            cache,
        };
        let deviator = plastic_flow(m, element, trial, gm, dt, mid_volume, density, &mut flow)?;
        *st.eqps = flow.eqps;
        *st.temperature = flow.temperature;
        st.energy.plastic = flow.plastic;
        *st.yield_cache = flow.cache;
        deviator
    };
    let stress = SymTensor([
        deviator.0[0] - pressure,
        deviator.0[1] - pressure,
        deviator.0[2] - pressure,
        deviator.0[3],
        deviator.0[4],
        deviator.0[5],
    ]);
    if !stress.is_finite() {
        return Err(LagrangeError::NonFinite {
            element,
            quantity: "stress",
        });
    }
    st.energy.internal += 0.5 * (old + stress).dot(&strain) * mid_volume;
    *st.stress = stress;
    *st.volume = volume;

    // Bulk viscosity and the wave speed on the current geometry.
    let bulk = m.eos.tangent_bulk_modulus(ratio);
    let c = ((bulk + 4.0 / 3.0 * gm) / density).sqrt();
    let length = characteristic_length(&x, g.area);
    let rate = d.trace();
    let bv = &ctx.settings.bulk_viscosity;
    let q = bulk_viscosity::pressure(bv, density, length, c, rate);
    st.energy.bulk_viscosity -= q * rate * dt * mid_volume;

    let s = stress.0;
    let (srr, stt, szz, szr) = (s[0] - q, s[1] - q, s[2] - q, s[5]);
    let ring = TWO_PI * g.radius;
    let hoop = 0.25 * TWO_PI * g.area * stt;
    for a in 0..4 {
        let b = g.b[a];
        st.forces[a] = [
            ring * (srr * b[0] + szr * b[1]) + hoop,
            ring * (szr * b[0] + szz * b[1]),
        ];
    }
    let hg = &ctx.settings.hourglass;
    if hg.coefficient > 0.0 {
        let gamma = hourglass_shape(&x, &g);
        let mut qdot = [0.0; 2];
        for a in 0..4 {
            qdot[0] += gamma[a] * v[a][0];
            qdot[1] += gamma[a] * v[a][1];
        }
        let kappa = hg.coefficient;
        let generalised = match hg.form {
            HourglassForm::Viscous => {
                // V^{2/3} of the hexahedron becomes V / √A = 2π r̄ √A of the ring.
                let ah = viscous_coefficient(kappa, density * c, ring * g.area.sqrt());
                let q = [ah * qdot[0], ah * qdot[1]];
                st.energy.hourglass += (q[0] * qdot[0] + q[1] * qdot[1]) * dt;
                q
            }
            HourglassForm::Stiffness => {
                let mut norm2 = 0.0;
                for b in &g.b {
                    norm2 += b[0] * b[0] + b[1] * b[1];
                }
                // ½ κ (K + 4G/3) Σ b·b / V with the ring gradients 2π r̄ b.
                let k = 0.5 * kappa * ctx.dilatational_modulus * ring * norm2 / g.area;
                for i in 0..2 {
                    let old = st.hourglass[i];
                    let new = old + k * qdot[i] * dt;
                    st.hourglass[i] = new;
                    st.energy.hourglass += 0.5 * (old + new) * qdot[i] * dt;
                }
                *st.hourglass
            }
        };
        for a in 0..4 {
            st.forces[a][0] += generalised[0] * gamma[a];
            st.forces[a][1] += generalised[1] * gamma[a];
        }
    }
    // L/c of the undamped element bound, the bulk viscosity's Q on the element size.
    let l_step = stable_length(
        &g,
        &fixed.inverse_shares,
        bulk - 2.0 / 3.0 * gm,
        gm,
        bulk + 4.0 / 3.0 * gm,
    );
    let qv = bulk_viscosity::step_velocity(bv, length, c, rate);
    let dt_e = l_step / (qv + (qv * qv + c * c).sqrt());
    if !dt_e.is_finite() || !q.is_finite() {
        return Err(LagrangeError::NonFinite {
            element,
            quantity: "stable time step",
        });
    }
    Ok(dt_e)
}
