//! What a hardening law reads and returns at one material point: its input, the flow
//! stress with its derivatives (as Abaqus/Explicit's VUHARD returns them), and the cache
//! a law may keep over one return mapping.

/// What a hardening law is evaluated at: one material point, SI units.
#[derive(Clone, Copy, Debug)]
pub struct HardeningInput<'a> {
    /// Equivalent plastic strain (–).
    pub plastic_strain: f64,
    /// Equivalent plastic strain rate (1/s).
    pub plastic_strain_rate: f64,
    /// Temperature (K).
    pub temperature: f64,
    /// Optional solution-dependent state of a user's law (empty for the built-in laws).
    pub state: &'a [f64],
}

impl HardeningInput<'static> {
    /// A point with no extra state.
    #[inline]
    pub fn new(plastic_strain: f64, plastic_strain_rate: f64, temperature: f64) -> Self {
        HardeningInput {
            plastic_strain,
            plastic_strain_rate,
            temperature,
            state: &[],
        }
    }
}

/// The flow stress and its partial derivatives, as VUHARD returns them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlowStress {
    /// Yield (flow) stress σ_y (Pa).
    pub yield_stress: f64,
    /// ∂σ_y/∂ε_p (Pa).
    pub d_plastic_strain: f64,
    /// ∂σ_y/∂ε̇_p (Pa·s).
    pub d_plastic_strain_rate: f64,
    /// ∂σ_y/∂T (Pa/K).
    pub d_temperature: f64,
}

/// What a hardening law keeps between the evaluations of one return mapping (see
/// [`crate::Hardening::flow_stress_cached`]): a factor of the flow stress and its derivative at
/// one temperature. A new cache holds nothing.
#[derive(Clone, Copy, Debug)]
pub struct FlowCache {
    temperature: f64,
    factor: (f64, f64),
}

impl Default for FlowCache {
    fn default() -> Self {
        FlowCache {
            temperature: f64::NAN,
            factor: (f64::NAN, f64::NAN),
        }
    }
}

impl FlowCache {
    /// The factor at `temperature`: the one kept if it was formed at this temperature,
    /// else `form()`, kept for the next call.
    #[inline]
    pub fn factor(&mut self, temperature: f64, form: impl FnOnce() -> (f64, f64)) -> (f64, f64) {
        if self.temperature.to_bits() != temperature.to_bits() {
            self.factor = form();
            self.temperature = temperature;
        }
        self.factor
    }
}
