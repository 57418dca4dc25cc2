//! J2 radial return of a [`Hardening`] law: the entry points a solver calls. The
//! iteration itself (module `return_iteration`) is written over the law's flow stress.

use crate::hardening::Hardening;
pub use crate::return_iteration::{ReturnMapping, ReturnSettings};
use crate::tensor::SymTensor;

/// Radial return of the trial deviator `trial` for shear modulus `shear_modulus`,
/// current plastic strain `plastic_strain`, temperature `temperature` and step `dt`;
/// `state` is passed through to the hardening law.
///
/// The iteration starts from the plastic increment `guess`, or, where the guess is not
/// usable, from the perfectly plastic estimate at the flow stress of zero rate
/// ([`radial_return`] always starts there). A solver's estimate from the previous step
/// (the plastic rate it had, or the over-stress of the trial over the old stress) is
/// usually within a few per cent of the root and saves iterations. Any value may be given;
/// one outside the bracket `(0, q*/3G)`, or NaN, is ignored. The result agrees with the
/// cold start to the tolerance of the residual.
///
/// The mapping runs through [`Hardening::return_mapping`], so that a [`crate::HardeningLaw`]
/// matches its variant once per mapping and iterates on the law itself.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn radial_return_warm<H: Hardening + ?Sized>(
    law: &H,
    trial: SymTensor,
    shear_modulus: f64,
    plastic_strain: f64,
    temperature: f64,
    dt: f64,
    state: &[f64],
    settings: &ReturnSettings,
    guess: f64,
) -> ReturnMapping {
    law.return_mapping(
        trial,
        shear_modulus,
        plastic_strain,
        temperature,
        dt,
        state,
        settings,
        guess,
    )
}

/// [`radial_return_warm`] for a law with no extra state and default settings, started
/// from the perfectly plastic estimate at the flow stress of zero rate (no guess).
#[inline]
pub fn radial_return<H: Hardening + ?Sized>(
    law: &H,
    trial: SymTensor,
    shear_modulus: f64,
    plastic_strain: f64,
    temperature: f64,
    dt: f64,
) -> ReturnMapping {
    radial_return_warm(
        law,
        trial,
        shear_modulus,
        plastic_strain,
        temperature,
        dt,
        &[],
        &ReturnSettings::default(),
        f64::NAN,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::HardeningInput;
    use crate::johnson_cook::HardeningLaw;
    use crate::library;
    use crate::return_iteration::JUMP_TEST;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn law(name: &str) -> (HardeningLaw, f64, f64) {
        let m = library::get(name).unwrap();
        let (g, k) = (m.shear_modulus(), m.elastic_bulk_modulus());
        (m.hardening, g, k)
    }

    /// A deviatoric tensor with von Mises equivalent `q` along the direction `d`.
    fn deviator_with_q(d: [f64; 6], q: f64) -> SymTensor {
        let s = SymTensor(d).deviator();
        let s = if s.norm() < 1e-9 {
            SymTensor([2.0, -1.0, -1.0, 0.0, 0.0, 0.0])
        } else {
            s
        };
        s.scale(q / s.von_mises())
    }

    fn sigma(h: &HardeningLaw, eps: f64, rate: f64, t: f64) -> f64 {
        h.flow_stress(&HardeningInput::new(eps, rate, t))
            .yield_stress
    }

    /// An infinite trial stress made the bracket NaN and `clamp` panicked.
    #[test]
    fn a_non_finite_trial_stress_is_returned_not_a_panic() {
        let (h, g, _) = law("copper");
        let trial = SymTensor([f64::INFINITY, 0.0, -1e8, 0.0, 0.0, 0.0]).deviator();
        let r = radial_return(&h, trial, g, 0.3, 400.0, 1e-9);
        assert!(!r.deviatoric_stress.von_mises().is_finite());
        assert_eq!(r.plastic_increment, 0.0);
    }

    #[test]
    fn elastic_step_stays_elastic() {
        let (h, g, _) = law("copper");
        let y = sigma(&h, 0.3, 0.0, 400.0);
        let trial = deviator_with_q([1.0, -0.3, 0.2, 0.5, -0.1, 0.4], 0.99 * y);
        let r = radial_return(&h, trial, g, 0.3, 400.0, 1e-9);
        assert_eq!(r.plastic_increment, 0.0);
        assert_eq!(r.plastic_work, 0.0);
        assert_eq!(r.deviatoric_stress, trial);
        assert_eq!(r.iterations, 0);
    }

    #[test]
    fn at_melting_the_deviatoric_stress_is_returned_to_zero() {
        let (h, g, _) = law("peek");
        let trial = deviator_with_q([1.0, 0.0, -1.0, 0.3, 0.0, 0.0], 50e6);
        let r = radial_return(&h, trial, g, 0.1, 700.0, 1e-9);
        assert!(r.deviatoric_stress.norm() <= 1e-12 * trial.norm());
        assert_relative_eq!(r.plastic_increment, 50e6 / (3.0 * g), max_relative = 1e-12);
        assert_eq!(r.plastic_work, 0.0);
    }

    /// Strain-driven uniaxial stress: the axial strain rises at a constant rate, the
    /// two lateral strains (equal by symmetry) are iterated until the lateral stress
    /// vanishes. Small-strain additive split with logarithmic strains, so that in
    /// uniaxial stress `ε_p = ε − σ/E` and the axial stress must follow the
    /// Johnson–Cook curve `σ = σ_y(ε − σ/E, ε̇, T)` at the driving rate.
    ///
    /// Returns the worst relative deviation from the curve at the plastic rate of each
    /// step, `Δε_p/Δt`, and at the driving total rate `ε̇`.
    fn uniaxial_curve(
        name: &str,
        rate: f64,
        temperature: f64,
        max_strain: f64,
        steps: usize,
    ) -> (f64, f64) {
        let (h, g, k) = law(name);
        let e_mod = 9.0 * k * g / (3.0 * k + g);
        let d_eps = max_strain / steps as f64;
        let dt = d_eps / rate;
        let mut plastic = SymTensor::ZERO;
        let mut eqps = 0.0;
        let mut lateral = 0.0;
        let mut worst_plastic_rate: f64 = 0.0;
        let mut worst_total_rate: f64 = 0.0;
        for step in 1..=steps {
            let axial = d_eps * step as f64;
            let evaluate = |lat: f64| {
                let eps = SymTensor([axial, lat, lat, 0.0, 0.0, 0.0]);
                let trial = (eps.deviator() - plastic).scale(2.0 * g);
                let r = radial_return(&h, trial, g, eqps, temperature, dt);
                let p = k * eps.trace();
                (
                    p + r.deviatoric_stress.0[1],
                    p + r.deviatoric_stress.0[0],
                    trial,
                    r,
                )
            };
            // Secant iteration on the lateral strain.
            let (mut x0, mut x1) = (lateral, lateral - 0.5 * d_eps);
            let (mut f0, mut f1) = (evaluate(x0).0, evaluate(x1).0);
            for _ in 0..50 {
                if f1.abs() < 1e-2 || f1 == f0 {
                    break;
                }
                let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
                (x0, f0) = (x1, f1);
                x1 = x2;
                f1 = evaluate(x1).0;
            }
            lateral = x1;
            let (s_lat, s_axial, trial, r) = evaluate(lateral);
            assert!(
                s_lat.abs() < 1e-2,
                "lateral stress {s_lat} Pa not driven to zero"
            );
            if r.plastic_increment > 0.0 {
                let q_trial = trial.von_mises();
                plastic = plastic.add_scaled(&trial, 1.5 * r.plastic_increment / q_trial);
            }
            eqps += r.plastic_increment;
            // Uniaxial stress: the equivalent plastic strain is the axial plastic strain.
            assert_relative_eq!(
                eqps + s_axial / e_mod,
                axial,
                epsilon = 1e-12,
                max_relative = 1e-9
            );
            let plastic_rate = r.plastic_increment / dt;
            let ep = axial - s_axial / e_mod;
            // Where the law jumps in rate (PEEK at 100 1/s) the return stops at the jump
            // with the stress inside it; such steps are checked in the property tests.
            let at_jump = (sigma(&h, ep, plastic_rate * (1.0 - 1e-9), temperature)
                / sigma(&h, ep, plastic_rate, temperature)
                - 1.0)
                .abs()
                > 1e-6;
            if r.plastic_increment > 0.0 && !at_jump {
                let expected = sigma(&h, axial - s_axial / e_mod, plastic_rate, temperature);
                worst_plastic_rate = worst_plastic_rate.max((s_axial / expected - 1.0).abs());
            }
            if eqps > 0.05 {
                let expected = sigma(&h, axial - s_axial / e_mod, rate, temperature);
                worst_total_rate = worst_total_rate.max((s_axial / expected - 1.0).abs());
            }
        }
        (worst_plastic_rate, worst_total_rate)
    }

    #[test]
    fn uniaxial_strain_driven_test_reproduces_the_johnson_cook_curve() {
        // Copper at 1e3 1/s and 127 °C, PEEK at 1e4 1/s and 77 °C, both to a true strain of 0.5.
        for (name, rate, t, steps) in [("copper", 1e3, 400.0, 200), ("peek", 1e4, 350.0, 500)] {
            let (at_plastic_rate, at_total_rate) = uniaxial_curve(name, rate, t, 0.5, steps);
            // On the curve at the plastic rate to the return's tolerance ...
            assert!(
                at_plastic_rate < 1e-9,
                "{name}: {at_plastic_rate:e} off the curve at the plastic rate"
            );
            // ... and at the driving rate up to the gap ε̇_p = ε̇ − σ̇/E (C ln(1 − σ̇/(E ε̇)), a few 1e-4 once ε_p > 0.05).
            eprintln!(
                "{name}: worst deviation {at_plastic_rate:.2e} at the plastic rate, {at_total_rate:.2e} at the total rate"
            );
            assert!(
                at_total_rate < 1e-3,
                "{name}: {at_total_rate:e} off the curve at the total rate"
            );
        }
    }

    /// PEEK's rate term has `ε̇0 = 0.001 1/s`: a small over-stress at an explicit step is
    /// balanced by an increment up to eight orders of magnitude below the perfectly plastic
    /// estimate. Newton on `Δε` with bisection needed ~30 iterations there; on `ln Δε` a few.
    #[test]
    fn rate_dominated_returns_converge_in_a_few_iterations() {
        let (h, g, _) = law("peek");
        let t = h.reference_temperature();
        for eqps in [0.0, 0.01, 0.2, 0.5] {
            for over in [1.000_000_1, 1.0001, 1.01, 1.05, 1.3, 2.0] {
                for dt in [1e-10, 1e-9, 1e-8] {
                    let y0 = sigma(&h, eqps, 0.0, t);
                    let trial = deviator_with_q([2.0, -1.0, -1.0, 0.3, 0.0, 0.1], over * y0);
                    let r = radial_return(&h, trial, g, eqps, t, dt);
                    let rate = r.plastic_increment / dt;
                    let y = sigma(&h, eqps + r.plastic_increment, rate, t);
                    let q = r.deviatoric_stress.von_mises();
                    assert!(
                        (q - y).abs() <= 1e-9 * y,
                        "ε_p {eqps}, over {over}, dt {dt}"
                    );
                    assert!(
                        r.iterations <= 8,
                        "ε_p {eqps}, over {over}, dt {dt}: {} iterations, rate {rate:.3e}",
                        r.iterations
                    );
                }
            }
        }
    }

    fn warm(
        h: &HardeningLaw,
        s: SymTensor,
        g: f64,
        ep: f64,
        t: f64,
        dt: f64,
        guess: f64,
    ) -> ReturnMapping {
        radial_return_warm(h, s, g, ep, t, dt, &[], &ReturnSettings::default(), guess)
    }

    /// A warm start from any guess, in the bracket or not, agrees with the cold start, and a
    /// guess a few per cent off the root converges in a few iterations.
    #[test]
    fn a_warm_start_agrees_with_the_cold_start_for_any_guess() {
        for name in ["copper", "peek"] {
            let (h, g, _) = law(name);
            let t0 = h.reference_temperature();
            for eqps in [0.0, 0.05, 0.5, 2.0] {
                for over in [1.0001, 1.01, 1.3, 3.0] {
                    for t in [t0, t0 + 150.0] {
                        for dt in [1e-9, 2e-8, 1e-6] {
                            let y0 = sigma(&h, eqps, 0.0, t);
                            let trial =
                                deviator_with_q([2.0, -1.0, -1.0, 0.3, 0.0, -0.2], over * y0);
                            let cold = radial_return(&h, trial, g, eqps, t, dt);
                            let de = cold.plastic_increment;
                            let case = format!("{name} ε_p {eqps} over {over} T {t} dt {dt}");
                            for guess in [0.0, 1.1 * de, 0.5 * de, 1.0, -1.0, f64::NAN] {
                                let r = warm(&h, trial, g, eqps, t, dt, guess);
                                assert!(
                                    (r.plastic_increment - de).abs() <= 1e-7 * de,
                                    "{case} guess {guess}: {} against {de}",
                                    r.plastic_increment
                                );
                                let ds = (r.deviatoric_stress - cold.deviatoric_stress).norm();
                                assert!(ds <= 1e-9 * trial.norm(), "{case} guess {guess}");
                            }
                            let close = warm(&h, trial, g, eqps, t, dt, 1.03 * de);
                            assert!(
                                close.iterations <= 5,
                                "{case}: {} iterations from a close guess, {} cold",
                                close.iterations,
                                cold.iterations
                            );
                        }
                    }
                }
            }
        }
    }

    /// Where the trial stress puts the end of the step inside PEEK's jump at its switch rate
    /// (Table 1's law jumps by 3.8 % at 100 1/s), the consistency condition has no root:
    /// the return stops on the jump, with the rate at the switch and the stress q* − 3GΔε
    /// inside the jump, a few evaluations after its test. Roots just beside the jump are
    /// still found.
    #[test]
    fn a_return_onto_the_rate_jump_stops_on_it() {
        let (h, g, _) = law("peek");
        let (eqps, t, dt) = (0.2, 350.0, 1e-9);
        let de_s = 100.0 * dt;
        let below = sigma(&h, eqps + de_s, 100.0 * (1.0 - 1e-12), t);
        let above = sigma(&h, eqps + de_s, 100.0, t);
        assert!(above > 1.03 * below);
        for frac in [0.01, 0.5, 0.99] {
            let q_end = below + frac * (above - below);
            let trial = deviator_with_q([1.0, -0.3, 0.2, 0.5, -0.1, 0.4], q_end + 3.0 * g * de_s);
            let r = radial_return(&h, trial, g, eqps, t, dt);
            let rate = r.plastic_increment / dt;
            assert!(
                rate >= 100.0 && (r.plastic_increment - de_s).abs() <= 4.0 * f64::EPSILON * de_s
            );
            let q = r.deviatoric_stress.von_mises();
            assert_relative_eq!(q, q_end, max_relative = 1e-12);
            assert!(r.iterations <= JUMP_TEST + 2, "{} iterations", r.iterations);
            assert_relative_eq!(r.yield_stress, q, max_relative = 1e-14);
            assert_eq!(r.plastic_work, r.yield_stress * r.plastic_increment);
        }
        for rate in [99.0, 100.0 * (1.0 - 1e-6), 100.0 * (1.0 + 1e-6), 101.0] {
            let de = rate * dt;
            let y = sigma(&h, eqps + de, rate, t);
            let trial = deviator_with_q([1.0, -0.3, 0.2, 0.5, -0.1, 0.4], y + 3.0 * g * de);
            let r = radial_return(&h, trial, g, eqps, t, dt);
            assert_relative_eq!(r.plastic_increment, de, max_relative = 1e-6);
            let q = r.deviatoric_stress.von_mises();
            assert_relative_eq!(q, y, max_relative = 1e-11);
        }
    }

    fn direction() -> impl Strategy<Value = [f64; 6]> {
        prop::array::uniform6(-1.0f64..1.0)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        #[test]
        fn plastic_step_ends_on_the_yield_surface(
            peek in any::<bool>(),
            d in direction(),
            eqps in 0.0f64..2.0,
            t_frac in -0.2f64..0.995,
            over in 1.0001f64..30.0,
            log_dt in -11.0f64..-3.0,
        ) {
            let (h, g, _) = law(if peek { "peek" } else { "copper" });
            let (t0, tm) = (h.reference_temperature(), h.melting_temperature());
            let t = t0 + t_frac * (tm - t0);
            let dt = 10f64.powf(log_dt);
            let y0 = sigma(&h, eqps, 0.0, t);
            let trial = deviator_with_q(d, over * y0);
            let r = radial_return(&h, trial, g, eqps, t, dt);
            prop_assert!(r.plastic_increment > 0.0);
            let q = r.deviatoric_stress.von_mises();
            let rate = r.plastic_increment / dt;
            // Consistency q = q* − 3GΔε and radial direction.
            prop_assert!((q - (over * y0 - 3.0 * g * r.plastic_increment)).abs() <= 1e-9 * over * y0);
            prop_assert!((r.deviatoric_stress - trial.scale(q / trial.von_mises())).norm() <= 1e-12 * trial.norm());
            if peek && (rate / 100.0 - 1.0).abs() < 1e-6 {
                // The bilinear law jumps at the switch rate: the return stops at the jump,
                // with the stress inside it.
                let below = sigma(&h, eqps + r.plastic_increment, 100.0 * (1.0 - 1e-9), t);
                let above = sigma(&h, eqps + r.plastic_increment, 100.0, t);
                prop_assert!(q >= below * (1.0 - 1e-8) && q <= above * (1.0 + 1e-8));
            } else {
                let y = sigma(&h, eqps + r.plastic_increment, rate, t);
                prop_assert!((q - y).abs() <= 1e-8 * y, "q = {q}, σ_y = {y}, {} iterations", r.iterations);
                prop_assert!((r.yield_stress - y).abs() <= 1e-14 * y);
            }
            prop_assert_eq!(r.plastic_work, r.yield_stress * r.plastic_increment);
        }

        #[test]
        fn plastic_increment_is_never_negative(
            peek in any::<bool>(),
            d in direction(),
            eqps in 0.0f64..3.0,
            t in 150.0f64..1500.0,
            q_mpa in 0.0f64..3000.0,
            log_dt in -12.0f64..0.0,
        ) {
            let (h, g, _) = law(if peek { "peek" } else { "copper" });
            let trial = deviator_with_q(d, q_mpa * 1e6);
            let r = radial_return(&h, trial, g, eqps, t, 10f64.powf(log_dt));
            prop_assert!(r.plastic_increment >= 0.0);
            prop_assert!(r.plastic_work >= 0.0);
            prop_assert!(r.deviatoric_stress.von_mises() <= trial.von_mises() * (1.0 + 1e-12));
            prop_assert!(r.deviatoric_stress.is_finite());
        }
    }
}
