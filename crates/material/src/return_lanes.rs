//! The radial return of a [`JohnsonCook`] law on `N` material points at once, on the lanes
//! of [`F64x`]: the iteration of module `return_iteration` with its branches turned into
//! masks and selects. Every lane iterates until it has converged (or met the iteration
//! limit, or closed its bracket); a lane that is done keeps its values while the others go
//! on, and a lane whose trial is elastic never iterates. Each lane does the scalar
//! iteration's operations in its order, with the same `ln`, `exp` and `pow`
//! ([`coldspray_simd::math`]), so each lane's result has the bits of
//! [`crate::radial_return_warm`] on the law (test
//! `lanes_give_the_bits_of_the_scalar_return`).
//!
//! The law is continuous in rate, so the scalar iteration's test for a root at a rate jump
//! never applies.

use coldspray_simd::{F64x, Mask, from_fn};

use crate::johnson_cook::JohnsonCook;
use crate::return_iteration::{ReturnMapping, ReturnSettings};
use crate::tensor::SymTensor;

/// A symmetric tensor on the lanes, in [`SymTensor`]'s order.
pub type SymLanes<const N: usize> = [F64x<N>; 6];

/// `N` trial states of one material.
#[derive(Clone, Copy, Debug)]
pub struct TrialLanes<const N: usize> {
    /// Trial deviators (Pa), deviatoric.
    pub trial: SymLanes<N>,
    /// Equivalent plastic strains at the start of the step (–).
    pub plastic_strain: F64x<N>,
    /// Temperatures (K), fixed over the return.
    pub temperature: F64x<N>,
    /// First guesses of the plastic increments (any value: see
    /// [`crate::radial_return_warm`]).
    pub guess: F64x<N>,
}

/// `N` outcomes of the return mapping, lane `k` as [`ReturnMapping`]'s fields.
#[derive(Clone, Copy, Debug)]
pub struct ReturnLanes<const N: usize> {
    /// Updated deviatoric stresses (Pa).
    pub deviatoric_stress: SymLanes<N>,
    /// Equivalent plastic strain increments (–).
    pub plastic_increment: F64x<N>,
    /// Plastic work per unit volume (J/m³).
    pub plastic_work: F64x<N>,
    /// Flow stresses at the end of the step (Pa); at zero rate where elastic.
    pub yield_stress: F64x<N>,
    /// Iterations used (0 where elastic).
    pub iterations: [u32; N],
}

impl<const N: usize> ReturnLanes<N> {
    /// Lane `k` as a [`ReturnMapping`].
    #[inline(always)]
    pub fn lane(&self, k: usize) -> ReturnMapping {
        ReturnMapping {
            deviatoric_stress: SymTensor(from_fn(|c| self.deviatoric_stress[c].0[k])),
            plastic_increment: self.plastic_increment.0[k],
            plastic_work: self.plastic_work.0[k],
            yield_stress: self.yield_stress.0[k],
            iterations: self.iterations[k],
        }
    }
}

/// The flow stress and its strain and rate derivatives on the lanes.
#[derive(Clone, Copy)]
struct Flow<const N: usize> {
    yield_stress: F64x<N>,
    d_plastic_strain: F64x<N>,
    d_plastic_strain_rate: F64x<N>,
}

/// `a : b` in [`SymTensor::dot`]'s order.
#[inline(always)]
fn dot<const N: usize>(a: &SymLanes<N>, b: &SymLanes<N>) -> F64x<N> {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
}

impl JohnsonCook {
    /// The thermal factor `1 − T*^m` of each lane (module `johnson_cook`'s
    /// `thermal_term`).
    #[inline(always)]
    fn thermal_lanes<const N: usize>(&self, t: F64x<N>) -> F64x<N> {
        let (t0, tm) = (self.reference_temperature, self.melting_temperature);
        let span = tm - t0;
        let ts = (t - t0) / span;
        let between = F64x::ONE - ts.pow(F64x::splat(self.m));
        let f = t.simd_ge(tm).select(F64x::ZERO, between);
        t.simd_le(t0).select(F64x::ONE, f)
    }

    /// The flow stress at plastic strains `eps` and rates `rate` with the thermal factor
    /// `thermal` (module `johnson_cook`'s `product` of its three terms).
    #[inline(always)]
    fn flow_lanes<const N: usize>(&self, eps: F64x<N>, rate: F64x<N>, thermal: F64x<N>) -> Flow<N> {
        let (a, b, n) = (self.a, self.b, self.n);
        // Strain term; at zero strain the scalar one's bound of the derivative.
        let positive = eps.simd_gt(0.0);
        let e = positive.select(eps, F64x::ZERO);
        let p = e.pow(F64x::splat(n));
        let s0 = positive.select(F64x::splat(b).mul_add(p, F64x::splat(a)), F64x::splat(a));
        let at_zero = crate::johnson_cook::strain_term(a, b, n, 0.0).1;
        let s1 = positive.select(F64x::splat(b * n) * p / e, F64x::splat(at_zero));
        // Rate term.
        let (c, r0) = (self.c, self.reference_rate);
        let above = rate.simd_gt(r0);
        let lr = (rate / r0).ln();
        let q0 = above.select(F64x::splat(c).mul_add(lr, F64x::ONE), F64x::ONE);
        let q1 = above.select(c / rate, F64x::ZERO);
        Flow {
            yield_stress: s0 * q0 * thermal,
            d_plastic_strain: s1 * q0 * thermal,
            d_plastic_strain_rate: s0 * q1 * thermal,
        }
    }

    /// The flow stress after the plastic increments `de` from the plastic strains `ep`
    /// over the step `dt` (closures here would be compiled apart from the caller's
    /// instruction set).
    #[inline(always)]
    fn at_lanes<const N: usize>(
        &self,
        ep: F64x<N>,
        de: F64x<N>,
        dt: f64,
        thermal: F64x<N>,
    ) -> Flow<N> {
        let rate = if dt > 0.0 { de / dt } else { F64x::ZERO };
        self.flow_lanes(ep + de, rate, thermal)
    }

    /// The consistency residual `q* − 3GΔε − σ_y` at the increments `de`, and the flow
    /// stress there.
    #[inline(always)]
    fn residual_lanes<const N: usize>(
        &self,
        q_trial: F64x<N>,
        three_g: f64,
        ep: F64x<N>,
        de: F64x<N>,
        dt: f64,
        thermal: F64x<N>,
    ) -> (F64x<N>, Flow<N>) {
        let y = self.at_lanes(ep, de, dt, thermal);
        (q_trial - de * three_g - y.yield_stress, y)
    }

    /// The radial return of each lane in `lanes` (the others are left elastic with zero
    /// work, their flow stress not meaningful), as [`crate::radial_return_warm`] with
    /// `state = &[]` gives it for each lane: the same bits.
    #[inline(always)]
    pub fn return_mapping_lanes<const N: usize>(
        &self,
        input: &TrialLanes<N>,
        shear_modulus: f64,
        dt: f64,
        settings: &ReturnSettings,
        lanes: Mask<N>,
    ) -> ReturnLanes<N> {
        let trial = input.trial;
        let ep = input.plastic_strain;
        let thermal = self.thermal_lanes(input.temperature);
        let q_trial = (dot(&trial, &trial) * 1.5).sqrt();
        let y0 = self.at_lanes(ep, F64x::ZERO, dt, thermal);
        let elastic = q_trial.simd_le(y0.yield_stress) | !q_trial.abs().simd_lt(f64::INFINITY);
        let plastic = lanes & !elastic;
        let mut out = ReturnLanes {
            deviatoric_stress: trial,
            plastic_increment: F64x::ZERO,
            plastic_work: F64x::ZERO,
            yield_stress: y0.yield_stress,
            iterations: [0; N],
        };
        if !plastic.any() {
            return out;
        }
        let three_g = 3.0 * shear_modulus;
        let mut lo = F64x::<N>::ZERO;
        let mut hi = q_trial / three_g;
        let guess = input.guess;
        let start = (q_trial - y0.yield_stress) / three_g;
        let start = start.simd_lt(0.0).select(F64x::ZERO, start);
        let start = start.simd_gt(hi).select(hi, start);
        let mut de = (guess.simd_gt(lo) & guess.simd_lt(hi)).select(guess, start);
        let tol = q_trial * settings.tolerance;
        let (mut f, mut y) = self.residual_lanes(q_trial, three_g, ep, de, dt, thermal);
        let mut iterations = F64x::<N>::ONE;
        let max_iterations = f64::from(settings.max_iterations);
        let mut force_bisection = Mask::splat(false);
        let mut active = plastic;
        loop {
            active &= f.abs().simd_gt(tol)
                & iterations.simd_lt(max_iterations)
                & (hi - lo).simd_gt(hi * f64::EPSILON);
            if !active.any() {
                break;
            }
            let up = f.simd_gt(0.0);
            lo = (active & up).select(de, lo);
            hi = (active & !up).select(de, hi);
            let rate_slope = if dt > 0.0 {
                y.d_plastic_strain_rate / dt
            } else {
                F64x::ZERO
            };
            let slope = -three_g - y.d_plastic_strain - rate_slope;
            let plain = de - f / slope;
            let log = de
                .simd_gt(0.0)
                .select(de * (-f / (slope * de)).exp(), F64x::splat(f64::NAN));
            let log_first = rate_slope.simd_gt(y.d_plastic_strain + three_g);
            let first = log_first.select(log, plain);
            let second = log_first.select(plain, log);
            let may = !force_bisection & slope.simd_lt(0.0);
            let first_in = may & first.simd_gt(lo) & first.simd_lt(hi);
            let second_in = may & second.simd_gt(lo) & second.simd_lt(hi);
            let newton = first_in | second_in;
            let geometric = lo.simd_gt(0.0) & hi.simd_gt(lo * 4.0);
            let bisection = geometric.select((lo * hi).sqrt(), (lo + hi) * 0.5);
            let next = newton.select(first_in.select(first, second), bisection);
            de = active.select(next, de);
            let previous = f.abs();
            let (f_new, y_new) = self.residual_lanes(q_trial, three_g, ep, de, dt, thermal);
            f = active.select(f_new, f);
            y = Flow {
                yield_stress: active.select(y_new.yield_stress, y.yield_stress),
                d_plastic_strain: active.select(y_new.d_plastic_strain, y.d_plastic_strain),
                d_plastic_strain_rate: active
                    .select(y_new.d_plastic_strain_rate, y.d_plastic_strain_rate),
            };
            let halved = newton & f_new.abs().simd_gt(previous * 0.5);
            force_bisection = (active & halved) | (!active & force_bisection);
            iterations = active.select(iterations + 1.0, iterations);
        }
        let q = q_trial - de * three_g;
        let k = q.simd_gt(0.0).select(q, F64x::ZERO) / q_trial;
        let stress: SymLanes<N> = from_fn(|c| trial[c] * k);
        out.deviatoric_stress = from_fn(|c| plastic.select(stress[c], trial[c]));
        out.plastic_increment = plastic.select(de, F64x::ZERO);
        out.plastic_work = plastic.select(y.yield_stress * de, F64x::ZERO);
        out.yield_stress = plastic.select(y.yield_stress, y0.yield_stress);
        for (i, n) in out.iterations.iter_mut().enumerate() {
            if plastic.lane(i) {
                *n = iterations.0[i] as u32;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::library;
    use crate::radial_return::radial_return_warm;
    use crate::{HardeningInput, HardeningLaw};
    use coldspray_simd::F64x4;

    /// A seeded xorshift generator of uniform numbers in [0, 1).
    fn uniform(mut s: u64) -> impl FnMut() -> f64 {
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn copper() -> (JohnsonCook, HardeningLaw, f64) {
        let m = library::get("copper").unwrap();
        match m.hardening {
            HardeningLaw::JohnsonCook(jc) => (jc, m.hardening.clone(), m.shear_modulus()),
            _ => panic!("copper is a Johnson–Cook law"),
        }
    }

    /// Random trial states four at a time, each of one kind (elastic, plastic, strongly
    /// rate-dominated, hot near the melting point, at or above it, or mixed), every lane
    /// against the scalar return bit for bit; returns how many lanes were plastic.
    fn compare(kind: usize, batches: usize, seed: u64, settings: &ReturnSettings) -> usize {
        let (jc, law, g) = copper();
        let mut u = uniform(seed);
        let (t0, tm) = (jc.reference_temperature, jc.melting_temperature);
        let mut plastic = 0;
        for _ in 0..batches {
            let mut trial = [[0.0; 6]; 4];
            let (mut ep, mut t, mut guess, mut dts) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
            let dt = 10f64.powf(-11.0 + 5.0 * u());
            for k in 0..4 {
                let kind = if kind == 6 {
                    (u() * 6.0) as usize
                } else {
                    kind
                };
                ep[k] = if u() < 0.1 { 0.0 } else { 2.0 * u() * u() };
                t[k] = match kind {
                    3 => tm - (tm - t0) * 1e-3 * u(),
                    4 => tm + 10.0 * u() * u(),
                    _ => t0 - 50.0 + (tm - t0) * 0.9 * u(),
                };
                let y0 = jc
                    .flow_lanes(
                        F64x::<1>::splat(ep[k]),
                        F64x::ZERO,
                        jc.thermal_lanes(F64x::splat(t[k])),
                    )
                    .yield_stress
                    .0[0];
                let over = match kind {
                    0 => 0.2 + 0.8 * u(),
                    1 => 1.0 + 10f64.powf(-4.0 + 5.0 * u()),
                    2 => 1.0 + 10f64.powf(-9.0 + 4.0 * u()),
                    _ => 1.0 + 3.0 * u(),
                };
                // A deviator of equivalent stress over · y0 (or 10 MPa where y0 = 0).
                let d: [f64; 6] = std::array::from_fn(|_| 2.0 * u() - 1.0);
                let s = SymTensor(d).deviator();
                let q = if y0 > 0.0 { over * y0 } else { 1e7 * over };
                trial[k] = s.scale(q / s.von_mises()).0;
                guess[k] = match (u() * 4.0) as usize {
                    0 => f64::NAN,
                    1 => 0.0,
                    2 => 1e7 * dt * u(),
                    _ => q / (3.0 * g) * u(),
                };
                dts[k] = dt;
            }
            let input = TrialLanes {
                trial: std::array::from_fn(|c| F64x4::from_fn(|k| trial[k][c])),
                plastic_strain: F64x4::from_array(ep),
                temperature: F64x4::from_array(t),
                guess: F64x4::from_array(guess),
            };
            let lanes = jc.return_mapping_lanes(&input, g, dt, settings, Mask::splat(true));
            for k in 0..4 {
                let s = radial_return_warm(
                    &law,
                    SymTensor(trial[k]),
                    g,
                    ep[k],
                    t[k],
                    dt,
                    &[],
                    settings,
                    guess[k],
                );
                let v = lanes.lane(k);
                let case = format!(
                    "kind {kind}, lane {k}: ε_p {}, T {}, dt {dt:e}, guess {}",
                    ep[k], t[k], guess[k]
                );
                assert_eq!(v.iterations, s.iterations, "{case}");
                for (a, b) in [
                    (v.plastic_increment, s.plastic_increment),
                    (v.plastic_work, s.plastic_work),
                    (v.yield_stress, s.yield_stress),
                ]
                .into_iter()
                .chain(v.deviatoric_stress.0.into_iter().zip(s.deviatoric_stress.0))
                {
                    assert_eq!(a.to_bits(), b.to_bits(), "{case}: {a:e} against {b:e}");
                }
                if s.plastic_increment > 0.0 {
                    plastic += 1;
                }
                if s.plastic_increment > 0.0 && s.iterations < settings.max_iterations {
                    // On the yield surface, as the scalar return.
                    let rate = s.plastic_increment / dt;
                    let y = law_yield(&law, ep[k] + s.plastic_increment, rate, t[k]);
                    let q = s.deviatoric_stress.von_mises();
                    let q_trial = SymTensor(trial[k]).von_mises();
                    assert!((q - y).abs() <= 1e-9 * q_trial, "{case}: {q} against {y}");
                }
            }
        }
        plastic
    }

    fn law_yield(law: &HardeningLaw, ep: f64, rate: f64, t: f64) -> f64 {
        use crate::Hardening;
        law.flow_stress(&HardeningInput::new(ep, rate, t))
            .yield_stress
    }

    #[test]
    fn lanes_give_the_bits_of_the_scalar_return() {
        let settings = ReturnSettings::default();
        let batches = 500;
        assert_eq!(compare(0, batches, 1, &settings), 0, "elastic");
        for (kind, name) in [
            (1, "plastic"),
            (2, "rate-dominated"),
            (3, "near melting"),
            (6, "mixed"),
        ] {
            let p = compare(kind, batches, 2 + kind as u64, &settings);
            assert!(p >= batches, "{name}: {p} plastic lanes");
        }
        // At and above the melting point the stress returns to zero.
        compare(4, batches, 9, &settings);
        // With an iteration limit that stops some lanes before they converge.
        let short = ReturnSettings {
            max_iterations: 3,
            ..settings
        };
        compare(6, batches, 10, &short);
    }

    #[test]
    fn inactive_lanes_stay_elastic() {
        let (jc, _, g) = copper();
        let s = SymTensor([2.0, -1.0, -1.0, 0.0, 0.0, 0.0]).scale(1e9);
        let input = TrialLanes {
            trial: std::array::from_fn(|c| F64x4::splat(s.0[c])),
            plastic_strain: F64x4::splat(0.1),
            temperature: F64x4::splat(400.0),
            guess: F64x4::splat(f64::NAN),
        };
        let on = Mask::from_array([true, false, true, false]);
        let r = jc.return_mapping_lanes(&input, g, 1e-9, &ReturnSettings::default(), on);
        for k in 0..4 {
            assert_eq!(r.plastic_increment.0[k] > 0.0, on.lane(k));
            assert_eq!(r.iterations[k] > 0, on.lane(k));
        }
        assert_eq!(r.lane(1).deviatoric_stress, s);
    }
}
