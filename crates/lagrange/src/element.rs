//! The element kernel: one hexahedron's stress update and internal forces over one step.
//!
//! Order (Benson 1992, §3): mid-step geometry `x^{n−½} = x^n − ½Δt v^{n−½}` gives the
//! velocity gradient `L = Σ_a v_a ⊗ b_a / V`; the old stress is rotated objectively; the
//! deviator gets the elastic trial `2G dev(D) Δt` and is returned to the yield surface;
//! the pressure comes from the equation of state at `ρ/ρ0 = V0/V`; plastic work heats
//! the element; forces `f_a = (σ − q I) b_a` plus hourglass forces; the stable step.

use coldspray_material::{Material, ReturnMapping, ReturnSettings, SymTensor, radial_return_warm};

use crate::bulk_viscosity;
use crate::error::LagrangeError;
use crate::hex8::{characteristic_length, gradient};
use crate::hourglass::{self, HourglassScale};
use crate::settings::{SolverSettings, StressRate};
use crate::stress_rate::{Mat3, jaumann, mul_transpose, polar_rotation, rotate};

/// Cumulative energies of one element (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ElementEnergy {
    /// Internal energy, elastic + plastic: `Σ V ½(σ^{n−1} + σ^n) : D Δt` (J).
    pub internal: f64,
    /// Plastic work `Σ V σ_y Δε_p` (J).
    pub plastic: f64,
    /// Hourglass work (J).
    pub hourglass: f64,
    /// Bulk-viscosity work `Σ −V q tr(D) Δt` (J).
    pub bulk_viscosity: f64,
}

/// What the return mapping of an element remembers between steps: a lower bound of the
/// zero-rate yield stress, valid while the temperature does not rise (a trial stress below
/// it skips the return), and the last plastic strain rate (the next return's first guess).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct YieldCache {
    /// Zero-rate yield stress at the time of caching (Pa); 0 after a plastic step.
    pub yield_stress: f64,
    /// Temperature at the time of caching (K).
    pub temperature: f64,
    /// Plastic strain rate of the last step (1/s).
    pub plastic_rate: f64,
}

/// What every element of a body shares during one pass.
pub(crate) struct Context<'a> {
    pub material: &'a Material,
    pub settings: &'a SolverSettings,
    pub shear_modulus: f64,
    pub dilatational_modulus: f64,
    pub positions: &'a [[f64; 3]],
    pub velocities: &'a [[f64; 3]],
    pub reference: &'a [[f64; 3]],
    /// The step `Δt^{n−½} = t^n − t^{n−1}` over which the stress is advanced (s).
    pub dt: f64,
}

/// The state of one element, borrowed from the body's arrays.
pub(crate) struct State<'a> {
    pub stress: &'a mut SymTensor,
    pub eqps: &'a mut f64,
    pub temperature: &'a mut f64,
    pub energy: &'a mut ElementEnergy,
    pub volume: &'a mut f64,
    pub hourglass: &'a mut [[f64; 3]; 4],
    pub rotation: &'a mut Mat3,
    pub yield_cache: &'a mut YieldCache,
    pub forces: &'a mut [[f64; 3]; 8],
}

/// Advance one element from `t^{n−1}` to `t^n`, write its internal nodal forces and
/// return its stable step `Δt_e = L / (Q + sqrt(Q² + c²))` (s).
#[inline]
pub(crate) fn update(
    ctx: &Context<'_>,
    element: usize,
    nodes: &[usize; 8],
    reference_volume: f64,
    st: State<'_>,
) -> Result<f64, LagrangeError> {
    let x = nodes.map(|n| ctx.positions[n]);
    let v = nodes.map(|n| ctx.velocities[n]);
    let dt = ctx.dt;
    let (b, volume) = gradient(&x);
    check_volume(element, volume)?;

    // Velocity gradient on the mid-step geometry (exactly antisymmetric for a rigid rotation).
    let mut l = [[0.0; 3]; 3];
    let mut mid_volume = volume;
    if dt > 0.0 {
        let xm: [[f64; 3]; 8] = std::array::from_fn(|a| {
            [
                x[a][0] - 0.5 * dt * v[a][0],
                x[a][1] - 0.5 * dt * v[a][1],
                x[a][2] - 0.5 * dt * v[a][2],
            ]
        });
        let (bm, vm) = gradient(&xm);
        check_volume(element, vm)?;
        mid_volume = vm;
        let inv = 1.0 / vm;
        for a in 0..8 {
            for i in 0..3 {
                for j in 0..3 {
                    l[i][j] += v[a][i] * bm[a][j] * inv;
                }
            }
        }
    }
    let d = SymTensor([
        l[0][0],
        l[1][1],
        l[2][2],
        0.5 * (l[0][1] + l[1][0]),
        0.5 * (l[1][2] + l[2][1]),
        0.5 * (l[2][0] + l[0][2]),
    ]);
    let spin = [
        0.5 * (l[0][1] - l[1][0]),
        0.5 * (l[1][2] - l[2][1]),
        0.5 * (l[2][0] - l[0][2]),
    ];

    let old = *st.stress;
    let rotated = match ctx.settings.stress_rate {
        StressRate::Jaumann => jaumann(&old, spin, dt),
        StressRate::GreenNaghdi => {
            let x0 = nodes.map(|n| ctx.reference[n]);
            let (b0, v0) = gradient(&x0);
            let mut f = [[0.0; 3]; 3];
            for a in 0..8 {
                for i in 0..3 {
                    for j in 0..3 {
                        f[i][j] += x[a][i] * b0[a][j] / v0;
                    }
                }
            }
            let r = polar_rotation(&f).ok_or(LagrangeError::InvertedElement { element, volume })?;
            let dr = mul_transpose(&r, st.rotation);
            *st.rotation = r;
            rotate(&old, &dr)
        }
    };

    let m = ctx.material;
    let g = ctx.shear_modulus;
    let strain = d.scale(dt);
    let trial = rotated.deviator().add_scaled(&strain.deviator(), 2.0 * g);
    let ratio = reference_volume / volume;
    let pressure = m.eos.pressure(ratio, st.energy.internal / reference_volume);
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
        let deviator = plastic_flow(m, element, trial, g, dt, mid_volume, density, &mut flow)?;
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
    let c = ((bulk + 4.0 / 3.0 * g) / density).sqrt();
    let length = characteristic_length(&x, volume);
    let rate = d.trace();
    let bv = &ctx.settings.bulk_viscosity;
    let q = bulk_viscosity::pressure(bv, density, length, c, rate);
    st.energy.bulk_viscosity -= q * rate * dt * mid_volume;

    let s = stress.0;
    let (sxx, syy, szz) = (s[0] - q, s[1] - q, s[2] - q);
    let mut norm2 = 0.0;
    for a in 0..8 {
        let ba = b[a];
        st.forces[a] = [
            sxx * ba[0] + s[3] * ba[1] + s[5] * ba[2],
            s[3] * ba[0] + syy * ba[1] + s[4] * ba[2],
            s[5] * ba[0] + s[4] * ba[1] + szz * ba[2],
        ];
        norm2 += ba[0] * ba[0] + ba[1] * ba[1] + ba[2] * ba[2];
    }
    let hg = &ctx.settings.hourglass;
    if hg.coefficient > 0.0 {
        let gamma = hourglass::shape_vectors(&x, &b, volume);
        let scale = HourglassScale {
            density,
            wave_speed: c,
            modulus: ctx.dilatational_modulus,
            volume,
            gradient_norm2: norm2,
        };
        st.energy.hourglass +=
            hourglass::add_forces(hg, &gamma, &v, &scale, dt, st.hourglass, st.forces);
    }
    let dt_e = bulk_viscosity::stable_step(bv, length, c, rate);
    if !dt_e.is_finite() || !q.is_finite() {
        return Err(LagrangeError::NonFinite {
            element,
            quantity: "stable time step",
        });
    }
    Ok(dt_e)
}

/// The element state the return mapping advances.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Flow {
    /// Equivalent plastic strain (–).
    pub eqps: f64,
    /// Temperature (K).
    pub temperature: f64,
    /// Cumulative plastic work (J).
    pub plastic: f64,
    /// The return mapping's memory.
    pub cache: YieldCache,
}

/// The radial return of the trial deviator `trial` of an element that may flow, with its
/// adiabatic heating: advances `flow` and returns the deviatoric stress (Pa).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn plastic_flow(
    m: &Material,
    element: usize,
    trial: SymTensor,
    g: f64,
    dt: f64,
    mid_volume: f64,
    density: f64,
    flow: &mut Flow,
) -> Result<SymTensor, LagrangeError> {
    let t = flow.temperature;
    let guess = flow.cache.plastic_rate * dt;
    let r = radial_return_warm(
        &m.hardening,
        trial,
        g,
        flow.eqps,
        t,
        dt,
        &[],
        &ReturnSettings::default(),
        guess,
    );
    apply_return(m, element, &r, dt, mid_volume, density, flow)?;
    Ok(r.deviatoric_stress)
}

/// Advance `flow` by the return mapping `r` of its element, started at `flow`'s state,
/// with the adiabatic heating of its plastic work: the second half of [`plastic_flow`].
#[inline(always)]
pub(crate) fn apply_return(
    m: &Material,
    element: usize,
    r: &ReturnMapping,
    dt: f64,
    mid_volume: f64,
    density: f64,
    flow: &mut Flow,
) -> Result<(), LagrangeError> {
    let t = flow.temperature;
    flow.cache = YieldCache {
        yield_stress: if r.iterations == 0 {
            r.yield_stress
        } else {
            0.0
        },
        temperature: t,
        plastic_rate: if dt > 0.0 {
            r.plastic_increment / dt
        } else {
            0.0
        },
    };
    if r.plastic_increment > 0.0 {
        flow.eqps += r.plastic_increment;
        flow.plastic += r.plastic_work * mid_volume;
        let heat = m.inelastic_heat_fraction * r.plastic_work / density;
        flow.temperature = m.specific_heat.heat(t, heat).min(f64::MAX);
        if !flow.temperature.is_finite() {
            return Err(LagrangeError::NonFinite {
                element,
                quantity: "temperature",
            });
        }
    }
    Ok(())
}

#[inline]
fn check_volume(element: usize, volume: f64) -> Result<(), LagrangeError> {
    if !volume.is_finite() {
        Err(LagrangeError::NonFinite {
            element,
            quantity: "volume",
        })
    } else if volume <= 0.0 {
        Err(LagrangeError::InvertedElement { element, volume })
    } else {
        Ok(())
    }
}
