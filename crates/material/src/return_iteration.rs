//! J2 radial return with a rate- and temperature-dependent yield stress
//! (J. C. Simo & T. J. R. Hughes, *Computational Inelasticity*, 1998, §3.3;
//! rate dependence through `ε̇_p = Δε_p / Δt` as in explicit codes).
//!
//! Given the elastic trial deviator `s*`, solve the consistency condition
//! `f(Δε) = q* − 3GΔε − σ_y(ε_p + Δε, Δε/Δt, T) = 0` with `q* = sqrt(3/2 s*:s*)`,
//! by Newton's method using the hardening law's derivatives, kept inside the bracket
//! `[0, q*/3G]` where `f` changes sign and falling back to bisection whenever a Newton
//! step leaves the bracket or fails to halve `|f|`. Newton works on `Δε`, or on `ln Δε`
//! where the logarithmic rate term dominates the slope (a Johnson–Cook law with a small
//! reference rate: the increment that balances a small over-stress is then many orders
//! of magnitude below the perfectly plastic estimate), and bisection halves a bracket
//! that spans orders of magnitude in `ln Δε`.
//!
//! `trial` must be deviatoric (the pressure comes from the equation of state). Where a
//! law jumps in rate (the bilinear PEEK law at its switch rate) `f` jumps too and may
//! have no root: the bracket then closes on the jump, the increment is the one that
//! puts the rate at the switch, and the stress lies inside the jump.

use coldspray_simd::math::exp;

use crate::flow::{FlowStress, HardeningInput};
use crate::tensor::SymTensor;

/// Tolerances of the return mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReturnSettings {
    /// Relative tolerance on the consistency residual, scaled by `q*` (default 1e-12).
    pub tolerance: f64,
    /// Iteration limit (default 100; bisection halves the bracket each time, so
    /// 100 iterations always reach round-off).
    pub max_iterations: u32,
}

impl Default for ReturnSettings {
    fn default() -> Self {
        ReturnSettings {
            tolerance: 1e-12,
            max_iterations: 100,
        }
    }
}

/// The outcome of one return mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReturnMapping {
    /// Updated deviatoric stress (Pa).
    pub deviatoric_stress: SymTensor,
    /// Equivalent plastic strain increment Δε_p ≥ 0 (–).
    pub plastic_increment: f64,
    /// Plastic work per unit volume, `σ_y Δε_p` (J/m³).
    pub plastic_work: f64,
    /// Flow stress at the end of the step (Pa); the yield stress at zero rate when elastic.
    pub yield_stress: f64,
    /// Iterations used (0 for an elastic step).
    pub iterations: u32,
}

/// Iterations after which a return whose law jumps in rate tests for its root at the jump
/// (a return with a root converges well within them).
pub(crate) const JUMP_TEST: u32 = 8;

/// The radial return of a law given by its flow stress `flow` (evaluated at the
/// temperature `temperature` throughout) and its rate jump `rate_jump` (asked for only if
/// the iteration reaches [`JUMP_TEST`]): the body of [`crate::Hardening::return_mapping`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn iterate(
    mut flow: impl FnMut(&HardeningInput<'_>) -> FlowStress,
    rate_jump: impl Fn() -> Option<f64>,
    trial: SymTensor,
    shear_modulus: f64,
    plastic_strain: f64,
    temperature: f64,
    dt: f64,
    state: &[f64],
    settings: &ReturnSettings,
    guess: f64,
) -> ReturnMapping {
    let q_trial = (1.5 * trial.dot(&trial)).sqrt();
    let mut at = |de: f64| {
        let input = HardeningInput {
            plastic_strain: plastic_strain + de,
            plastic_strain_rate: if dt > 0.0 { de / dt } else { 0.0 },
            temperature,
            state,
        };
        flow(&input)
    };
    let y0 = at(0.0);
    // A non-finite trial stress is handed back as it is, for the caller to report (the
    // bracket below would be NaN).
    if q_trial <= y0.yield_stress || !q_trial.is_finite() {
        return ReturnMapping {
            deviatoric_stress: trial,
            plastic_increment: 0.0,
            plastic_work: 0.0,
            yield_stress: y0.yield_stress,
            iterations: 0,
        };
    }
    let three_g = 3.0 * shear_modulus;
    let mut residual = |de: f64| {
        let y = at(de);
        (q_trial - three_g * de - y.yield_stress, y)
    };
    // f(lo) > 0 and f(hi) <= 0 throughout.
    let mut lo = 0.0;
    let mut hi = q_trial / three_g;
    // Start from the guess, or from the perfectly plastic estimate at the flow stress of
    // zero rate.
    let mut de = if guess > lo && guess < hi {
        guess
    } else {
        ((q_trial - y0.yield_stress) / three_g).clamp(0.0, hi)
    };
    let tol = settings.tolerance * q_trial;
    let (mut f, mut y) = residual(de);
    let mut iterations = 1;
    let mut force_bisection = false;
    while f.abs() > tol && iterations < settings.max_iterations && hi - lo > f64::EPSILON * hi {
        if f > 0.0 {
            lo = de;
        } else {
            hi = de;
        }
        if iterations == JUMP_TEST {
            let sides = rate_jump().and_then(|j| jump_increments(j, dt));
            if let Some((below, above)) = sides {
                if below > lo && above < hi {
                    if residual(above).0 > 0.0 {
                        lo = above;
                    } else if residual(below).0 <= 0.0 {
                        hi = below;
                    } else {
                        // No root: the rate sits at the jump and the stress inside it.
                        let q = q_trial - three_g * above;
                        return ReturnMapping {
                            deviatoric_stress: trial.scale(q / q_trial),
                            plastic_increment: above,
                            plastic_work: q * above,
                            yield_stress: q,
                            iterations: iterations + 2,
                        };
                    }
                    iterations += 2;
                }
            }
        }
        let rate_slope = if dt > 0.0 {
            y.d_plastic_strain_rate / dt
        } else {
            0.0
        };
        let slope = -three_g - y.d_plastic_strain - rate_slope;
        // Where the logarithmic rate term dominates the slope, `f` is nearly linear in
        // ln Δε, not in Δε, and the root may lie orders of magnitude below the start:
        // Newton on ln Δε, `Δε' = Δε exp(−f / (f' Δε))`, gets there in a few steps
        // where Newton on Δε creeps and halving the bracket takes ~40 steps. The other
        // form is the second choice when the first leaves the bracket.
        let plain = de - f / slope;
        let log = if de > 0.0 {
            de * exp(-f / (slope * de))
        } else {
            f64::NAN
        };
        let (first, second) = if rate_slope > three_g + y.d_plastic_strain {
            (log, plain)
        } else {
            (plain, log)
        };
        let newton = if !force_bisection && slope < 0.0 {
            [first, second].into_iter().find(|&x| x > lo && x < hi)
        } else {
            None
        };
        de = match newton {
            Some(x) => x,
            // A bracket spanning orders of magnitude is halved in ln Δε.
            None if lo > 0.0 && hi > 4.0 * lo => (lo * hi).sqrt(),
            None => 0.5 * (lo + hi),
        };
        let previous = f.abs();
        (f, y) = residual(de);
        // A Newton step that does not halve the residual gives way to one bisection.
        force_bisection = newton.is_some() && f.abs() > 0.5 * previous;
        iterations += 1;
    }
    let q = q_trial - three_g * de;
    ReturnMapping {
        deviatoric_stress: trial.scale(q.max(0.0) / q_trial),
        plastic_increment: de,
        plastic_work: y.yield_stress * de,
        yield_stress: y.yield_stress,
        iterations,
    }
}

/// The two plastic increments on either side of the rate `jump` for step `dt`: the
/// largest whose rate `Δε/Δt` lies below it and the next one up, whose rate does not
/// (`None` where `jump · dt` is not a positive number).
fn jump_increments(jump: f64, dt: f64) -> Option<(f64, f64)> {
    let mut above = jump * dt;
    if !(above.is_finite() && above > 0.0) {
        return None;
    }
    // The neighbouring doubles of a positive finite number (`next_up`, `next_down`).
    let up = |x: f64| f64::from_bits(x.to_bits() + 1);
    let down = |x: f64| f64::from_bits(x.to_bits() - 1);
    // The product is within an ulp or two of the boundary.
    for _ in 0..4 {
        if above / dt < jump {
            above = up(above);
        }
        if down(above) / dt >= jump {
            above = down(above);
        }
    }
    let below = down(above);
    (below / dt < jump && above / dt >= jump).then_some((below, above))
}
