//! The hardening interface, shaped like Abaqus/Explicit's VUHARD user subroutine.

pub use crate::flow::{FlowCache, FlowStress, HardeningInput};
use crate::return_iteration::{ReturnMapping, ReturnSettings, iterate};
use crate::tensor::SymTensor;

/// An isotropic hardening law: the flow stress from strain, rate and temperature.
///
/// The built-in laws are [`crate::JohnsonCook`] and [`crate::BilinearRateJohnsonCook`].
/// A law of one's own implements this trait (at least [`Self::flow_stress`], with its three
/// derivatives, and [`Self::melting_temperature`]) and goes into a [`crate::Material`] as
/// [`crate::HardeningLaw::user`]: the radial return, the Lagrangian solid and the Eulerian
/// substrate then use it as they use the built-in laws.
pub trait Hardening: Send + Sync + std::fmt::Debug {
    /// Flow stress and its derivatives at one material point.
    fn flow_stress(&self, input: &HardeningInput<'_>) -> FlowStress;

    /// [`Self::flow_stress`] for one of the evaluations of a return mapping, which holds the
    /// temperature fixed: a law may keep in `cache` what depends on the temperature alone
    /// and form it once per mapping. It must give the same numbers as `flow_stress`. The
    /// default ignores the cache.
    #[inline]
    fn flow_stress_cached(&self, input: &HardeningInput<'_>, cache: &mut FlowCache) -> FlowStress {
        let _ = cache;
        self.flow_stress(input)
    }

    /// Temperature (K) at and above which the material carries no deviatoric stress.
    fn melting_temperature(&self) -> f64;

    /// Reference temperature (K) of the law: a solver starts a body of this material at it,
    /// and [`crate::FlowFloor`] tabulates the law's floor from it to the melting temperature.
    /// The Johnson–Cook laws give their `T0`; the default is room temperature, 293.15 K.
    #[inline]
    fn reference_temperature(&self) -> f64 {
        293.15
    }

    /// A plastic strain rate (1/s) at which the flow stress jumps, if the law has one (a law
    /// whose rate constants switch there): the return mapping then tests whether the
    /// consistency condition has its root at the jump instead of closing a bracket on it by
    /// bisection. The default has none.
    #[inline]
    fn rate_jump(&self) -> Option<f64> {
        None
    }

    /// A lower bound of the flow stress at `temperature` (K) over every plastic strain and
    /// plastic strain rate (both ≥ 0) and state, non-increasing in temperature: a trial
    /// stress at or below it is elastic without an evaluation of the law (see
    /// [`crate::FlowFloor`]). Zero, the default, where the law gives none.
    #[inline]
    fn flow_stress_floor(&self, temperature: f64) -> f64 {
        let _ = temperature;
        0.0
    }

    /// The radial return of this law ([`crate::radial_return_warm`] calls it). A law keeps
    /// the default, which iterates on the law itself; [`crate::HardeningLaw`] overrides it
    /// to match its variant once per mapping instead of once per evaluation of the law.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn return_mapping(
        &self,
        trial: SymTensor,
        shear_modulus: f64,
        plastic_strain: f64,
        temperature: f64,
        dt: f64,
        state: &[f64],
        settings: &ReturnSettings,
        guess: f64,
    ) -> ReturnMapping {
        return_mapping_of(
            self,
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
}

/// The radial return iterating on `law` itself (the default of
/// [`Hardening::return_mapping`]): the temperature is fixed, so a law forms its temperature
/// factor once, in one [`FlowCache`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn return_mapping_of<H: Hardening + ?Sized>(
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
    let mut cache = FlowCache::default();
    iterate(
        |input| law.flow_stress_cached(input, &mut cache),
        || law.rate_jump(),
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
