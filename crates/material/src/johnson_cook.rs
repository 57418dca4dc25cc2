//! Johnson–Cook flow stress (G. R. Johnson & W. H. Cook, 7th Int. Symp. Ballistics,
//! 1983), the paper's Eq 1, and its bilinear-rate variant used for PEEK (paper Table 1).
//!
//! `σ_y = [A + B ε_p^n] [1 + C ln(ε̇/ε̇0)] [1 − T*^m]`, `T* = (T − T0)/(Tm − T0)`.
//!
//! Conventions (both laws): below `T0` the thermal factor is 1; at or above `Tm`
//! the yield stress is 0; a rate at or below the reference rate gives a rate
//! factor of 1 (no rate softening below the reference).
//!
//! `ln` and the powers are [`coldspray_simd::math`]'s (within 1 ulp, and `x^y` within
//! `1 + |y ln x|` ulp), whose lane versions give the same bits: the return mapping on
//! lanes (module `return_lanes`) then gives the scalar one's results exactly.

use std::sync::Arc;

use coldspray_simd::math::{ln, pow};
use serde::{Deserialize, Serialize};

use crate::flow::{FlowCache, FlowStress, HardeningInput};
use crate::hardening::{Hardening, return_mapping_of};
use crate::return_iteration::{ReturnMapping, ReturnSettings};
use crate::tensor::SymTensor;

/// Johnson–Cook parameters in SI units (Pa, 1/s, K).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JohnsonCook {
    /// Elastic limit `A` (Pa).
    pub a: f64,
    /// Hardening constant `B` (Pa).
    pub b: f64,
    /// Hardening exponent `n` (–).
    pub n: f64,
    /// Strain-rate constant `C` (–).
    pub c: f64,
    /// Reference strain rate `ε̇0` (1/s).
    pub reference_rate: f64,
    /// Thermal exponent `m` (–).
    pub m: f64,
    /// Reference temperature `T0` (K).
    pub reference_temperature: f64,
    /// Melting temperature `Tm` (K).
    pub melting_temperature: f64,
}

/// Strain-hardening term `A + B ε^n` and its derivative.
///
/// The derivative of `ε^n` at `ε = 0` is infinite for `n < 1`; it is evaluated at
/// `max(ε, 1e-12)`, which only bounds it, so finite differences away from zero agree.
#[inline]
pub(crate) fn strain_term(a: f64, b: f64, n: f64, eps: f64) -> (f64, f64) {
    let e = eps.max(0.0);
    if e == 0.0 {
        return (
            a,
            if n < 1.0 {
                b * n * pow(1e-12, n - 1.0)
            } else if n == 1.0 {
                b
            } else {
                0.0
            },
        );
    }
    let p = pow(e, n);
    (b.mul_add(p, a), b * n * p / e)
}

/// Logarithmic rate factor `1 + C ln(ε̇/ε̇0)` for `ε̇ > ε̇0`, else 1, and its derivative.
#[inline]
pub(crate) fn rate_term(c: f64, reference_rate: f64, rate: f64) -> (f64, f64) {
    if rate > reference_rate {
        (c.mul_add(ln(rate / reference_rate), 1.0), c / rate)
    } else {
        (1.0, 0.0)
    }
}

/// Thermal factor `1 − T*^m` (1 below `T0`, 0 at or above `Tm`) and its derivative in `T`.
#[inline]
pub(crate) fn thermal_term(m: f64, t0: f64, tm: f64, t: f64) -> (f64, f64) {
    if t <= t0 {
        (1.0, 0.0)
    } else if t >= tm {
        (0.0, 0.0)
    } else {
        let span = tm - t0;
        let ts = (t - t0) / span;
        let p = pow(ts, m);
        (1.0 - p, -m * p / ts / span)
    }
}

/// Combine the three factors of a multiplicative Johnson–Cook law.
#[inline]
fn product(s: (f64, f64), r: (f64, f64), t: (f64, f64)) -> FlowStress {
    FlowStress {
        yield_stress: s.0 * r.0 * t.0,
        d_plastic_strain: s.1 * r.0 * t.0,
        d_plastic_strain_rate: s.0 * r.1 * t.0,
        d_temperature: s.0 * r.0 * t.1,
    }
}

impl Hardening for JohnsonCook {
    fn flow_stress(&self, p: &HardeningInput<'_>) -> FlowStress {
        self.flow_stress_cached(p, &mut FlowCache::default())
    }

    #[inline]
    fn flow_stress_cached(&self, p: &HardeningInput<'_>, cache: &mut FlowCache) -> FlowStress {
        let (t0, tm) = (self.reference_temperature, self.melting_temperature);
        product(
            strain_term(self.a, self.b, self.n, p.plastic_strain),
            rate_term(self.c, self.reference_rate, p.plastic_strain_rate),
            cache.factor(p.temperature, || {
                thermal_term(self.m, t0, tm, p.temperature)
            }),
        )
    }

    fn melting_temperature(&self) -> f64 {
        self.melting_temperature
    }

    fn reference_temperature(&self) -> f64 {
        self.reference_temperature
    }

    fn flow_stress_floor(&self, temperature: f64) -> f64 {
        let (t0, tm) = (self.reference_temperature, self.melting_temperature);
        thermal_floor(self.a, self.b, &[self.c], self.m, t0, tm, temperature)
    }
}

/// `A (1 − T*^m)`, the flow stress of a multiplicative Johnson–Cook law at zero strain and
/// any rate at or below the reference, where it bounds the flow stress below: when the
/// strain term cannot fall below `A` (`A, B ≥ 0`), no rate constant in `cs` is negative (the
/// rate factor is then at least 1) and the thermal factor falls with temperature (`m > 0`).
/// The product rounds to at most the law's own, whose factors are at least these. Zero
/// where a condition fails.
fn thermal_floor(a: f64, b: f64, cs: &[f64], m: f64, t0: f64, tm: f64, t: f64) -> f64 {
    if a >= 0.0 && b >= 0.0 && cs.iter().all(|&c| c >= 0.0) && m > 0.0 {
        a * thermal_term(m, t0, tm, t).0
    } else {
        0.0
    }
}

/// One regime of a bilinear rate law: `1 + C ln(ε̇/ε̇0)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RateRegime {
    /// Strain-rate constant `C` (–).
    pub c: f64,
    /// Reference strain rate `ε̇0` (1/s).
    pub reference_rate: f64,
}

/// Johnson–Cook with a rate term that switches constants at a threshold rate,
/// as the paper's VUHARD for PEEK (Table 1: `C = 0.029, ε̇0 = 0.001 1/s` below
/// 100 1/s, `C = 0.0834, ε̇0 = 1 1/s` at and above).
///
/// With Table 1's values the rate factor is not continuous at the switch: it is
/// `1 + 0.029 ln(1e5) = 1.3339` just below 100 1/s and `1 + 0.0834 ln(100) = 1.3841`
/// at 100 1/s, a jump of 3.8 %. The values are kept as published.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BilinearRateJohnsonCook {
    /// Elastic limit `A` (Pa).
    pub a: f64,
    /// Hardening constant `B` (Pa).
    pub b: f64,
    /// Hardening exponent `n` (–).
    pub n: f64,
    /// Rate constants below the switch rate.
    pub low: RateRegime,
    /// Rate constants at and above the switch rate.
    pub high: RateRegime,
    /// Rate at which the constants switch (1/s).
    pub switch_rate: f64,
    /// Thermal exponent `m` (–).
    pub m: f64,
    /// Reference temperature `T0` (K).
    pub reference_temperature: f64,
    /// Melting temperature `Tm` (K).
    pub melting_temperature: f64,
}

impl BilinearRateJohnsonCook {
    /// The rate regime in force at `rate`.
    #[inline]
    pub fn regime(&self, rate: f64) -> &RateRegime {
        if rate < self.switch_rate {
            &self.low
        } else {
            &self.high
        }
    }
}

impl Hardening for BilinearRateJohnsonCook {
    fn flow_stress(&self, p: &HardeningInput<'_>) -> FlowStress {
        self.flow_stress_cached(p, &mut FlowCache::default())
    }

    #[inline]
    fn flow_stress_cached(&self, p: &HardeningInput<'_>, cache: &mut FlowCache) -> FlowStress {
        let r = self.regime(p.plastic_strain_rate);
        let (t0, tm) = (self.reference_temperature, self.melting_temperature);
        product(
            strain_term(self.a, self.b, self.n, p.plastic_strain),
            rate_term(r.c, r.reference_rate, p.plastic_strain_rate),
            cache.factor(p.temperature, || {
                thermal_term(self.m, t0, tm, p.temperature)
            }),
        )
    }

    fn melting_temperature(&self) -> f64 {
        self.melting_temperature
    }

    fn reference_temperature(&self) -> f64 {
        self.reference_temperature
    }

    fn flow_stress_floor(&self, temperature: f64) -> f64 {
        let (t0, tm) = (self.reference_temperature, self.melting_temperature);
        let cs = [self.low.c, self.high.c];
        thermal_floor(self.a, self.b, &cs, self.m, t0, tm, temperature)
    }

    #[inline]
    fn rate_jump(&self) -> Option<f64> {
        let (lo, hi) = (self.low, self.high);
        // The factor is continuous where both regimes agree at the switch.
        let at = |r: RateRegime| rate_term(r.c, r.reference_rate, self.switch_rate).0;
        (at(lo) != at(hi)).then_some(self.switch_rate)
    }
}

/// The hardening law of a [`crate::Material`]: one of the built-in laws, as stored in
/// material files, or a law defined outside the crate ([`HardeningLaw::user`]).
///
/// The solvers call the law through this enum: a built-in law is matched and inlined, a
/// user's law is called through its [`Hardening`] implementation.
///
/// Serde: the built-in laws read and write as before. A user's law has no serialized form:
/// writing a material that holds one fails with an error naming the field `hardening`, and
/// no file can name one (`User` is not a variant a reader accepts).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum HardeningLaw {
    /// Johnson–Cook, Eq 1.
    JohnsonCook(JohnsonCook),
    /// Johnson–Cook with a bilinear rate term (PEEK).
    BilinearRateJohnsonCook(BilinearRateJohnsonCook),
    /// A law defined outside the crate.
    #[serde(skip_deserializing, serialize_with = "refuse_user_law")]
    User(Arc<dyn Hardening>),
}

/// The error of writing a material that holds a user's law.
fn refuse_user_law<S: serde::Serializer>(
    law: &Arc<dyn Hardening>,
    _: S,
) -> Result<S::Ok, S::Error> {
    Err(serde::ser::Error::custom(format!(
        "hardening: a user-defined law ({law:?}) cannot be serialized; only the built-in \
         laws JohnsonCook and BilinearRateJohnsonCook can be written"
    )))
}

impl PartialEq for HardeningLaw {
    /// Built-in laws compare by their constants; user laws are equal when they are the same
    /// law object (one `Arc`).
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (HardeningLaw::JohnsonCook(a), HardeningLaw::JohnsonCook(b)) => a == b,
            (
                HardeningLaw::BilinearRateJohnsonCook(a),
                HardeningLaw::BilinearRateJohnsonCook(b),
            ) => a == b,
            (HardeningLaw::User(a), HardeningLaw::User(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl HardeningLaw {
    /// A law defined outside the crate, for [`crate::Material::hardening`].
    pub fn user(law: impl Hardening + 'static) -> Self {
        HardeningLaw::User(Arc::new(law))
    }

    /// Reference temperature `T0` (K) of the law ([`Hardening::reference_temperature`]).
    pub fn reference_temperature(&self) -> f64 {
        match self {
            HardeningLaw::JohnsonCook(h) => h.reference_temperature,
            HardeningLaw::BilinearRateJohnsonCook(h) => h.reference_temperature,
            HardeningLaw::User(h) => h.reference_temperature(),
        }
    }
}

impl Hardening for HardeningLaw {
    #[inline]
    fn flow_stress(&self, p: &HardeningInput<'_>) -> FlowStress {
        match self {
            HardeningLaw::JohnsonCook(h) => h.flow_stress(p),
            HardeningLaw::BilinearRateJohnsonCook(h) => h.flow_stress(p),
            HardeningLaw::User(h) => h.flow_stress(p),
        }
    }

    #[inline]
    fn flow_stress_cached(&self, p: &HardeningInput<'_>, cache: &mut FlowCache) -> FlowStress {
        match self {
            HardeningLaw::JohnsonCook(h) => h.flow_stress_cached(p, cache),
            HardeningLaw::BilinearRateJohnsonCook(h) => h.flow_stress_cached(p, cache),
            HardeningLaw::User(h) => h.flow_stress_cached(p, cache),
        }
    }

    fn melting_temperature(&self) -> f64 {
        match self {
            HardeningLaw::JohnsonCook(h) => h.melting_temperature,
            HardeningLaw::BilinearRateJohnsonCook(h) => h.melting_temperature,
            HardeningLaw::User(h) => h.melting_temperature(),
        }
    }

    fn reference_temperature(&self) -> f64 {
        HardeningLaw::reference_temperature(self)
    }

    #[inline]
    fn rate_jump(&self) -> Option<f64> {
        match self {
            HardeningLaw::JohnsonCook(h) => h.rate_jump(),
            HardeningLaw::BilinearRateJohnsonCook(h) => h.rate_jump(),
            HardeningLaw::User(h) => h.rate_jump(),
        }
    }

    fn flow_stress_floor(&self, temperature: f64) -> f64 {
        match self {
            HardeningLaw::JohnsonCook(h) => h.flow_stress_floor(temperature),
            HardeningLaw::BilinearRateJohnsonCook(h) => h.flow_stress_floor(temperature),
            HardeningLaw::User(h) => h.flow_stress_floor(temperature),
        }
    }

    /// One match per mapping: the iteration runs on the built-in law itself, and a user's
    /// law runs its own [`Hardening::return_mapping`] (one call through its vtable).
    #[inline(always)]
    fn return_mapping(
        &self,
        trial: SymTensor,
        g: f64,
        plastic_strain: f64,
        temperature: f64,
        dt: f64,
        state: &[f64],
        settings: &ReturnSettings,
        guess: f64,
    ) -> ReturnMapping {
        let (ep, t) = (plastic_strain, temperature);
        match self {
            HardeningLaw::JohnsonCook(h) => {
                return_mapping_of(h, trial, g, ep, t, dt, state, settings, guess)
            }
            HardeningLaw::BilinearRateJohnsonCook(h) => {
                return_mapping_of(h, trial, g, ep, t, dt, state, settings, guess)
            }
            HardeningLaw::User(h) => h.return_mapping(trial, g, ep, t, dt, state, settings, guess),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// Copper of Table 1 in SI.
    fn copper() -> JohnsonCook {
        JohnsonCook {
            a: 90e6,
            b: 292e6,
            n: 0.31,
            c: 0.025,
            reference_rate: 1.0,
            m: 1.09,
            reference_temperature: 298.15,
            melting_temperature: 1356.15,
        }
    }

    /// PEEK of Table 1 in SI.
    fn peek() -> BilinearRateJohnsonCook {
        BilinearRateJohnsonCook {
            a: 132e6,
            b: 10e6,
            n: 1.2,
            low: RateRegime {
                c: 0.029,
                reference_rate: 0.001,
            },
            high: RateRegime {
                c: 0.0834,
                reference_rate: 1.0,
            },
            switch_rate: 100.0,
            m: 0.634,
            reference_temperature: 296.15,
            melting_temperature: 614.15,
        }
    }

    fn sigma<H: Hardening>(h: &H, eps: f64, rate: f64, t: f64) -> f64 {
        h.flow_stress(&HardeningInput::new(eps, rate, t))
            .yield_stress
    }

    /// Only a bilinear law whose two regimes disagree at the switch has a rate jump.
    #[test]
    fn only_a_discontinuous_rate_law_reports_a_jump() {
        assert_eq!(HardeningLaw::JohnsonCook(copper()).rate_jump(), None);
        assert_eq!(
            HardeningLaw::BilinearRateJohnsonCook(peek()).rate_jump(),
            Some(100.0)
        );
        // The same constants above and below the switch: one law, no jump.
        let mut continuous = peek();
        continuous.high = continuous.low;
        assert_eq!(continuous.rate_jump(), None);
    }

    /// The cached evaluation gives the uncached one's bits, with one cache carried through
    /// changing temperatures (it must form the factor again at each) and both rate regimes.
    #[test]
    fn cached_flow_stress_gives_the_same_bits() {
        let laws = [
            HardeningLaw::JohnsonCook(copper()),
            HardeningLaw::BilinearRateJohnsonCook(peek()),
        ];
        for law in laws {
            let mut cache = FlowCache::default();
            for t in [
                250.0, 296.15, 296.15, 400.0, 400.0, 500.0, 614.15, 1400.0, 1400.0,
            ] {
                for (eps, rate) in [(0.0, 0.0), (0.2, 50.0), (0.2, 100.0), (1.5, 3e6)] {
                    let input = HardeningInput::new(eps, rate, t);
                    let (a, b) = (
                        law.flow_stress(&input),
                        law.flow_stress_cached(&input, &mut cache),
                    );
                    for (x, y) in [
                        (a.yield_stress, b.yield_stress),
                        (a.d_plastic_strain, b.d_plastic_strain),
                        (a.d_plastic_strain_rate, b.d_plastic_strain_rate),
                        (a.d_temperature, b.d_temperature),
                    ] {
                        assert_eq!(x.to_bits(), y.to_bits(), "{law:?} at {t} K, {eps}, {rate}");
                    }
                }
            }
        }
    }

    #[test]
    fn copper_at_reference_conditions_is_a_plus_b_eps_n() {
        let s = copper()
            .flow_stress(&HardeningInput::new(0.5, 1.0, 298.15))
            .yield_stress;
        assert_relative_eq!(s, 90e6 + 292e6 * 0.5f64.powf(0.31), max_relative = 1e-14);
    }

    /// Hand-computed (independent script) values of Eq 1 with Table 1's copper constants.
    #[test]
    fn copper_flow_stress_matches_hand_computed_values() {
        let h = copper();
        // (90 + 292 0.1^0.31)(1 + 0.025 ln 1e4)(1 − (201.85/1058)^1.09) MPa
        assert_relative_eq!(
            sigma(&h, 0.1, 1e4, 500.0),
            239_552_700.402_848_84,
            max_relative = 1e-12
        );
        // cold-spray-like: ε = 0.5, 1e7 1/s, 150 °C
        assert_relative_eq!(
            sigma(&h, 0.5, 1e7, 423.15),
            412_192_799.197_789_7,
            max_relative = 1e-12
        );
        // below T0 and below the reference rate: both factors are 1, A + B = 382 MPa
        assert_relative_eq!(sigma(&h, 1.0, 0.5, 250.0), 382e6, max_relative = 1e-14);
        // at Tm the stress vanishes
        assert_eq!(sigma(&h, 0.2, 1e3, 1356.15), 0.0);
    }

    /// Hand-computed values of the bilinear law with Table 1's PEEK constants, both regimes.
    #[test]
    fn peek_flow_stress_matches_hand_computed_values_in_both_regimes() {
        let h = peek();
        // low regime, 1 1/s: 1 + 0.029 ln(1000)
        assert_relative_eq!(
            sigma(&h, 0.3, 1.0, 350.0),
            108_961_987.501_887_47,
            max_relative = 1e-12
        );
        // high regime, 1e6 1/s: 1 + 0.0834 ln(1e6)
        assert_relative_eq!(
            sigma(&h, 0.8, 1e6, 400.0),
            152_718_448.791_495_56,
            max_relative = 1e-12
        );
        // below both the low reference rate and T0: A + B ε^n only
        assert_relative_eq!(
            sigma(&h, 0.05, 1e-4, 200.0),
            132_274_640.135_826_53,
            max_relative = 1e-12
        );
        // just below the switch, at T0
        assert_relative_eq!(
            sigma(&h, 0.3, 99.0, 296.15),
            179_177_607.946_039_2,
            max_relative = 1e-12
        );
        // at Tm
        assert_eq!(sigma(&h, 1.5, 1e5, 614.15), 0.0);
    }

    /// Table 1 as printed makes the PEEK rate factor jump at 100 1/s:
    /// 1 + 0.029 ln(1e5) = 1.3339 below, 1 + 0.0834 ln(100) = 1.3841 at the switch (+3.8 %).
    #[test]
    fn peek_rate_factor_jumps_by_3_8_percent_at_the_switch_rate() {
        let h = peek();
        let below = sigma(&h, 0.2, 100.0 * (1.0 - 1e-12), 296.15);
        let at = sigma(&h, 0.2, 100.0, 296.15);
        let jump = at / below - 1.0;
        assert_relative_eq!(
            below / (132e6 + 10e6 * 0.2f64.powf(1.2)),
            1.0 + 0.029 * 1e5f64.ln(),
            max_relative = 1e-10
        );
        assert_relative_eq!(
            jump,
            (1.0 + 0.0834 * 100f64.ln()) / (1.0 + 0.029 * 1e5f64.ln()) - 1.0,
            max_relative = 1e-9
        );
        assert!((0.037..0.038).contains(&jump), "jump = {jump}");
    }

    #[test]
    fn thermal_factor_is_one_below_t0_and_zero_at_tm() {
        let h = copper();
        let cold = h
            .flow_stress(&HardeningInput::new(0.1, 1.0, 200.0))
            .yield_stress;
        let ref_ = h
            .flow_stress(&HardeningInput::new(0.1, 1.0, 298.15))
            .yield_stress;
        assert_eq!(cold, ref_);
        assert_eq!(
            h.flow_stress(&HardeningInput::new(0.1, 1e5, 1356.15))
                .yield_stress,
            0.0
        );
        assert_eq!(
            h.flow_stress(&HardeningInput::new(0.1, 1e5, 2000.0))
                .yield_stress,
            0.0
        );
    }

    /// Central differences of σ_y in each argument against the law's derivatives.
    fn check_derivatives<H: Hardening>(
        h: &H,
        eps: f64,
        rate: f64,
        t: f64,
    ) -> Result<(), TestCaseError> {
        let f = |e: f64, r: f64, tt: f64| sigma(h, e, r, tt);
        let d = h.flow_stress(&HardeningInput::new(eps, rate, t));
        let scale = d.yield_stress.abs().max(1.0);
        let he = 1e-6 * eps;
        let hr = 1e-6 * rate;
        let ht = 1e-4;
        let fd_e = (f(eps + he, rate, t) - f(eps - he, rate, t)) / (2.0 * he);
        let fd_r = (f(eps, rate + hr, t) - f(eps, rate - hr, t)) / (2.0 * hr);
        let fd_t = (f(eps, rate, t + ht) - f(eps, rate, t - ht)) / (2.0 * ht);
        // Tolerances: truncation O(h²) plus round-off ~1e-16 σ / h, in units of each derivative.
        prop_assert!(
            (fd_e - d.d_plastic_strain).abs()
                <= 1e-6 * d.d_plastic_strain.abs() + 1e-8 * scale / eps,
            "dσ/dε: fd {fd_e} vs {}",
            d.d_plastic_strain
        );
        prop_assert!(
            (fd_r - d.d_plastic_strain_rate).abs()
                <= 1e-6 * d.d_plastic_strain_rate.abs() + 1e-8 * scale / rate,
            "dσ/dε̇: fd {fd_r} vs {}",
            d.d_plastic_strain_rate
        );
        prop_assert!(
            (fd_t - d.d_temperature).abs() <= 1e-5 * d.d_temperature.abs() + 1e-8 * scale,
            "dσ/dT: fd {fd_t} vs {}",
            d.d_temperature
        );
        Ok(())
    }

    /// A log-uniform rate from 1e-5 to 1e9 1/s kept 1 % away from the kinks `kinks`.
    fn rate_away_from(kinks: &'static [f64]) -> impl Strategy<Value = f64> {
        (-5.0f64..9.0)
            .prop_map(|x| 10f64.powf(x))
            .prop_filter("near a kink in rate", move |r| {
                kinks.iter().all(|k| (r / k).ln().abs() > 0.01)
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        #[test]
        fn copper_derivatives_match_central_differences(
            eps in 1e-3f64..3.0,
            rate in rate_away_from(&[1.0]),
            t in prop_oneof![150.0f64..297.0, 299.0f64..1355.0],
        ) {
            check_derivatives(&copper(), eps, rate, t)?;
        }

        #[test]
        fn peek_derivatives_match_central_differences(
            eps in 1e-3f64..3.0,
            rate in rate_away_from(&[1e-3, 1.0, 100.0]),
            t in prop_oneof![150.0f64..295.0, 297.0f64..613.0],
        ) {
            check_derivatives(&peek(), eps, rate, t)?;
        }

        #[test]
        fn derivatives_vanish_where_the_factors_are_flat(eps in 1e-3f64..3.0, rate in 1e-6f64..0.99) {
            // Below the reference rate and below T0, σ depends on ε only.
            let d = copper().flow_stress(&HardeningInput::new(eps, rate, 250.0));
            prop_assert_eq!(d.d_plastic_strain_rate, 0.0);
            prop_assert_eq!(d.d_temperature, 0.0);
            // At or above Tm everything vanishes.
            let d = copper().flow_stress(&HardeningInput::new(eps, rate * 1e6, 1356.15 + rate * 1e3));
            prop_assert_eq!(d, FlowStress::default());
        }
    }
}
