//! Warm-started J2 radial return for the explicit step.
//!
//! The same consistency condition as [`coldspray_material::radial_return`],
//! `f(Δε) = q* − 3GΔε − σ_y(ε_p + Δε, Δε/Δt, T) = 0`, solved by Newton's method kept
//! inside the bracket `[0, q*/3G]` (bisection when a step leaves it), but started from
//! the element's plastic increment of the previous step (`ε̇_p^{n−1} Δt`). In steady
//! plastic flow that guess is within a few per cent of the root, and two or three Newton
//! iterations replace the dozen a cold start takes with a logarithmic rate term.

use coldspray_material::{FlowCache, Hardening, HardeningInput, ReturnMapping, SymTensor};

/// Relative tolerance on the consistency residual, scaled by `q*`.
const TOLERANCE: f64 = 1e-11;
/// Iteration limit (bisection alone reaches round-off well within it).
const MAX_ITERATIONS: u32 = 80;

/// Radial return of the trial deviator with the initial guess `guess` for `Δε_p` (any value;
/// ignored when outside the bracket). Results agree with
/// [`coldspray_material::radial_return`] to the tolerance of the residual.
#[inline]
pub fn radial_return_warm<H: Hardening + ?Sized>(
    law: &H,
    trial: SymTensor,
    shear_modulus: f64,
    plastic_strain: f64,
    temperature: f64,
    dt: f64,
    guess: f64,
) -> ReturnMapping {
    let q_trial = (1.5 * trial.dot(&trial)).sqrt();
    let inv_dt = if dt > 0.0 { 1.0 / dt } else { 0.0 };
    // The temperature is fixed: a law forms its temperature factor once.
    let mut cache = FlowCache::default();
    let mut at = |de: f64| {
        let input = HardeningInput::new(plastic_strain + de, de * inv_dt, temperature);
        law.flow_stress_cached(&input, &mut cache)
    };
    let y0 = at(0.0);
    // A non-finite trial stress is handed back as it is, for the caller's finiteness check
    // to name the element (the bracket below would be NaN).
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
    let (mut lo, mut hi) = (0.0, q_trial / three_g);
    let cold =
        ((q_trial - y0.yield_stress) / (three_g + y0.d_plastic_strain.max(0.0))).clamp(0.0, hi);
    let mut de = if guess > lo && guess < hi {
        guess
    } else {
        cold
    };
    let tol = TOLERANCE * q_trial;
    let mut y = at(de);
    let mut f = q_trial - three_g * de - y.yield_stress;
    let mut iterations = 1;
    while f.abs() > tol && iterations < MAX_ITERATIONS && hi - lo > f64::EPSILON * hi {
        if f > 0.0 {
            lo = de;
        } else {
            hi = de;
        }
        let slope = -three_g - y.d_plastic_strain - y.d_plastic_strain_rate * inv_dt;
        let newton = de - f / slope;
        de = if slope < 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        y = at(de);
        f = q_trial - three_g * de - y.yield_stress;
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

#[cfg(test)]
mod tests {
    use super::*;
    use coldspray_material::{library, radial_return};

    #[test]
    fn agrees_with_the_material_crates_return_for_any_guess() {
        let m = library::get("copper").unwrap();
        let g = m.shear_modulus();
        let mut worst: f64 = 0.0;
        for &eqps in &[0.0, 0.05, 0.5, 2.0] {
            for &over in &[1.0001, 1.01, 1.3, 3.0] {
                for &t in &[300.0, 800.0, 1300.0] {
                    for &dt in &[1e-9, 2e-8, 1e-6] {
                        let y = m.flow_stress(eqps, 0.0, t).yield_stress;
                        let s = SymTensor([2.0, -1.0, -1.0, 0.3, 0.0, -0.2]).deviator();
                        let s = s.scale(over * y / s.von_mises());
                        let reference = radial_return(&m.hardening, s, g, eqps, t, dt);
                        for guess in [
                            0.0,
                            reference.plastic_increment * 1.1,
                            0.5 * reference.plastic_increment,
                            1.0,
                            -1.0,
                        ] {
                            let r = radial_return_warm(&m.hardening, s, g, eqps, t, dt, guess);
                            let e = (r.plastic_increment - reference.plastic_increment).abs()
                                / reference.plastic_increment.max(1e-300);
                            worst = worst.max(e);
                            assert!(
                                e < 1e-7,
                                "eqps {eqps} over {over} T {t} dt {dt} guess {guess}: {e:e}"
                            );
                            assert!(
                                (r.deviatoric_stress - reference.deviatoric_stress).norm()
                                    < 1e-9 * s.norm()
                            );
                        }
                    }
                }
            }
        }
        assert!(worst.is_finite());
    }

    #[test]
    fn a_close_guess_converges_in_a_few_iterations() {
        let m = library::get("copper").unwrap();
        let g = m.shear_modulus();
        let y = m.flow_stress(0.1, 0.0, 300.0).yield_stress;
        let s = SymTensor([2.0, -1.0, -1.0, 0.0, 0.0, 0.0]).scale(1.05 * y / 3.0);
        let reference = radial_return(&m.hardening, s, g, 0.1, 300.0, 2e-8);
        let r = radial_return_warm(
            &m.hardening,
            s,
            g,
            0.1,
            300.0,
            2e-8,
            1.03 * reference.plastic_increment,
        );
        assert!(
            r.iterations <= 5,
            "{} iterations (cold start took {})",
            r.iterations,
            reference.iterations
        );
    }
}
