//! The particle's substeps inside one substrate step, as both impact models (3D and r–z)
//! take them: each substep splits what remains of the step into equal parts no longer than
//! the particle's stable step, the last one closing the step exactly; a substep's impulse
//! on the substrate is shared between its updates at `t^n` and `t^{n+1}` by where in the
//! step it acts, `θ = elapsed / Δt`. [`coupled_step`] is the one subcycled coupled step
//! of both models, over what each model gives it ([`Subcycled`]).

use coldspray_coupling::{CouplingStep, Window};

use crate::impact::ImpactStep;

/// Most particle substeps one substrate step may take: more means a collapsing element.
pub const MAX_SUBSTEPS: u32 = 10_000;

/// One substep: its length, whether it closes the substrate step, and where it starts in
/// the step (`θ`, from 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Substep {
    pub h: f64,
    pub last: bool,
    pub theta: f64,
}

/// Why no substep could be planned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum SubstepError {
    /// More than [`MAX_SUBSTEPS`] substeps at the particle's step `dt`.
    TooMany { dt: f64 },
    /// A substep of this length (not positive or not finite).
    Length { h: f64 },
}

/// The substeps taken so far in a substrate step of length `dt`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Substeps {
    dt: f64,
    elapsed: f64,
    /// Substeps taken.
    pub count: u32,
    /// The shortest substep taken (s); `dt` before the first.
    pub smallest: f64,
}

impl Substeps {
    /// No substep taken yet of a substrate step of length `dt`.
    pub fn new(dt: f64) -> Substeps {
        Substeps {
            dt,
            elapsed: 0.0,
            count: 0,
            smallest: dt,
        }
    }

    /// The next substep at the particle's stable step `particle_dt`.
    pub fn next(&self, particle_dt: f64) -> Result<Substep, SubstepError> {
        let remaining = self.dt - self.elapsed;
        let parts = (remaining / particle_dt).ceil();
        if parts > MAX_SUBSTEPS as f64 {
            return Err(SubstepError::TooMany { dt: particle_dt });
        }
        let last = parts <= 1.0;
        let h = if last { remaining } else { remaining / parts };
        if !(h > 0.0 && h.is_finite()) {
            return Err(SubstepError::Length { h });
        }
        Ok(Substep {
            h,
            last,
            theta: self.elapsed / self.dt,
        })
    }

    /// Count the substep `s` as taken.
    pub fn taken(&mut self, s: &Substep) {
        self.count += 1;
        self.smallest = self.smallest.min(s.h);
        if !s.last {
            self.elapsed += s.h;
        }
    }
}

/// Add the impulses the substeps of the step before left in `pending` (N s) to the
/// substrate's `forces` as forces over its velocity interval, and clear them.
pub(crate) fn release_pending<const D: usize>(
    forces: &mut [[f64; D]],
    pending: &mut [[f64; D]],
    interval: f64,
) {
    for (f, p) in forces.iter_mut().zip(pending) {
        if *p != [0.0; D] {
            for d in 0..D {
                f[d] += p[d] / interval;
            }
            *p = [0.0; D];
        }
    }
}

/// Add `forces` to `into`, node by node.
pub(crate) fn add_forces<const D: usize>(into: &mut [[f64; D]], forces: &[[f64; D]]) {
    for (fe, fc) in into.iter_mut().zip(forces) {
        for d in 0..D {
            fe[d] += fc[d];
        }
    }
}

/// The substrate's velocity history and the impulses in flight, as the subcycled step keeps
/// them between steps (`D` coordinates per node).
#[derive(Clone, Debug)]
pub(crate) struct SubcycleHistory<const D: usize> {
    /// The substrate's node velocities after the step before (`v^{n−½}` once it has
    /// stepped) and that step's velocity interval (s), for the predicted velocities.
    pub previous_velocities: Vec<[f64; D]>,
    /// See `previous_velocities`.
    pub previous_interval: f64,
    /// The substrate's predicted node velocities over the present step (scratch).
    pub predicted: Vec<[f64; D]>,
    /// Impulses of the particle's substeps still to reach the substrate (N s).
    pub pending: Vec<[f64; D]>,
}

impl<const D: usize> SubcycleHistory<D> {
    /// No history yet, the substrate's nodes at `velocities`.
    pub fn new(velocities: &[[f64; D]]) -> Self {
        SubcycleHistory {
            previous_velocities: velocities.to_vec(),
            previous_interval: 0.0,
            predicted: Vec::new(),
            pending: vec![[0.0; D]; velocities.len()],
        }
    }

    /// The substrate's velocities over the step of velocity interval `interval` predicted
    /// from its last two, `v^{n+½} ≈ v^{n−½} + (v^{n−½} − v^{n−3/2}) · interval / previous
    /// interval` (the velocities `now` where there is no history yet): what the coupling
    /// takes for the substrate's motion in the particle's substeps after the first, whose
    /// interval the substrate covers at `v^{n+½}`, not at the `v^{n−½}` it holds.
    fn predict(&mut self, now: &[[f64; D]], interval: f64) {
        self.predicted.resize(now.len(), [0.0; D]);
        if self.previous_interval > 0.0 {
            let r = interval / self.previous_interval;
            for ((p, v), w) in self
                .predicted
                .iter_mut()
                .zip(now)
                .zip(&self.previous_velocities)
            {
                for d in 0..D {
                    p[d] = r.mul_add(v[d] - w[d], v[d]);
                }
            }
        } else {
            self.predicted.copy_from_slice(now);
        }
    }
}

/// What a coupled model (3D or r–z, `D` coordinates per node) gives [`coupled_step`].
pub(crate) trait Subcycled<const D: usize> {
    /// The model's error.
    type Error;

    /// The particle's internal forces at its present state; its stable step (s).
    fn particle_forces(&mut self) -> Result<f64, Self::Error>;

    /// The coupling over the particle's last (sub)step, with the substrate as it stands
    /// (at the predicted velocities of [`SubcycleHistory`] when `predicted`); its forces
    /// wait in the coupling for [`Subcycled::scatter`].
    fn couple(&mut self, window: Window, predicted: bool) -> Result<CouplingStep, Self::Error>;

    /// The substrate's step limit (s), `coupling` the coupling at the step's start.
    fn substrate_limit(&self, coupling: &CouplingStep) -> f64;

    /// The particle's last (sub)step (s).
    fn particle_last_dt(&self) -> f64;

    /// The substrate's velocity interval over a step `dt` (s).
    fn velocity_interval(&self, dt: f64) -> f64;

    /// The substrate's node velocities and external forces, and the history.
    fn history(&mut self) -> (&[[f64; D]], &mut [[f64; D]], &mut SubcycleHistory<D>);

    /// The coupling's forces: all of them on the particle's external forces, on the
    /// substrate's external forces times `now`, and as impulses times `later` into the
    /// history's pending impulses when there is a `later`.
    fn scatter(&mut self, now: f64, later: Option<f64>) -> Result<(), Self::Error>;

    /// The particle's (sub)step of length `h` (s).
    fn advance_particle(&mut self, h: f64) -> Result<(), Self::Error>;

    /// The substrate's step of length `dt` (s) and what follows it (the heat).
    fn advance_substrate(&mut self, dt: f64) -> Result<(), Self::Error>;

    /// The error of a step of length `dt` (not positive or not finite).
    fn time_step_error(&self, dt: f64) -> Self::Error;

    /// The error of more than [`MAX_SUBSTEPS`] particle steps `dt` in a substrate step
    /// `substrate_dt`.
    fn substeps_error(&self, dt: f64, substrate_dt: f64) -> Self::Error;
}

/// One subcycled coupled step of `model`, as the module documentation of
/// [`crate::impact`] gives it: the particle at `cfl` times its stable step, in substeps
/// inside the substrate's step (`subcycling`) or in one common step.
pub(crate) fn coupled_step<const D: usize, M: Subcycled<D>>(
    model: &mut M,
    cfl: f64,
    subcycling: bool,
) -> Result<ImpactStep, M::Error> {
    let estimate = model.particle_forces()?;
    let mut coupling = model.couple(Window::New, false)?;
    let mut dt = model.substrate_limit(&coupling);
    if !subcycling {
        dt = dt.min(cfl * estimate).min(coupling.lagrange_dt);
    }
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(model.time_step_error(dt));
    }
    let interval = model.velocity_interval(dt);
    // The impulses the substeps of the step before left for this update.
    {
        let (_, forces, history) = model.history();
        release_pending(forces, &mut history.pending, interval);
    }
    let mut particle_dt = (cfl * estimate).min(coupling.lagrange_dt);
    let mut substeps = Substeps::new(dt);
    let mut heat = 0.0;
    loop {
        let sub = substeps.next(particle_dt).map_err(|e| match e {
            SubstepError::TooMany { dt: particle_dt } => model.substeps_error(particle_dt, dt),
            SubstepError::Length { h } => model.time_step_error(h),
        })?;
        // Each substep's force reaches the substrate as the same impulse the particle
        // gets, shared between the substrate's updates at `t^n` and `t^{n+1}` in
        // proportion to where in the step it acts (`θ`): centred in time, momentum
        // exchanged exactly.
        let impulse = 0.5 * (model.particle_last_dt() + sub.h);
        let theta = sub.theta;
        let later = (theta > 0.0).then_some(theta * impulse);
        model.scatter((1.0 - theta) * impulse / interval, later)?;
        model.advance_particle(sub.h)?;
        heat += coupling.friction_heat;
        substeps.taken(&sub);
        if sub.last {
            break;
        }
        if substeps.count == 1 {
            let (now, _, history) = model.history();
            history.predict(now, interval);
        }
        let estimate = model.particle_forces()?;
        coupling = model.couple(Window::Continue, true)?;
        particle_dt = (cfl * estimate).min(coupling.lagrange_dt);
    }
    coupling.friction_heat = heat;
    if subcycling {
        let (now, _, history) = model.history();
        history.previous_velocities.copy_from_slice(now);
        history.previous_interval = interval;
    }
    model.advance_substrate(dt)?;
    Ok(ImpactStep {
        dt,
        particle_dt: substeps.smallest,
        substeps: substeps.count,
        coupling,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substeps_split_the_step_evenly_and_close_it_exactly() {
        let dt = 1.0;
        let mut s = Substeps::new(dt);
        let mut total = 0.0;
        let mut thetas = Vec::new();
        loop {
            let sub = s.next(0.3).unwrap();
            thetas.push(sub.theta);
            total += sub.h;
            s.taken(&sub);
            if sub.last {
                assert_eq!(sub.h, dt - 0.75);
                break;
            }
            assert_eq!(sub.h, 0.25);
        }
        assert_eq!(s.count, 4);
        assert_eq!(total, dt);
        assert_eq!(thetas, [0.0, 0.25, 0.5, 0.75]);
        assert_eq!(s.smallest, 0.25);
        // A stable step above the step's: one substep, the whole step.
        let one = Substeps::new(dt).next(2.0).unwrap();
        assert_eq!((one.h, one.last, one.theta), (dt, true, 0.0));
    }

    #[test]
    fn a_collapsing_particle_step_is_an_error_not_a_hang() {
        let s = Substeps::new(1.0);
        assert_eq!(
            s.next(1.0 / (2.0 * MAX_SUBSTEPS as f64)),
            Err(SubstepError::TooMany {
                dt: 1.0 / (2.0 * MAX_SUBSTEPS as f64)
            })
        );
        assert!(matches!(s.next(f64::NAN), Err(SubstepError::Length { .. })));
        assert!(matches!(
            Substeps::new(0.0).next(1.0),
            Err(SubstepError::Length { .. })
        ));
    }

    #[test]
    fn pending_impulses_become_forces_once() {
        let mut f = vec![[1.0, 2.0]; 2];
        let mut p = vec![[0.5, 0.0], [0.0, 0.0]];
        release_pending(&mut f, &mut p, 0.5);
        assert_eq!(f, [[2.0, 2.0], [1.0, 2.0]]);
        assert_eq!(p, [[0.0; 2]; 2]);
        release_pending(&mut f, &mut p, 0.5);
        assert_eq!(f, [[2.0, 2.0], [1.0, 2.0]]);
        add_forces(&mut f, &[[1.0, -1.0], [0.0, 1.0]]);
        assert_eq!(f, [[3.0, 1.0], [1.0, 3.0]]);
    }
}
