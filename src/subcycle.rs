//! The particle's substeps inside one substrate step, as both impact models (3D and r–z)
//! take them: each substep splits what remains of the step into equal parts no longer than
//! the particle's stable step, the last one closing the step exactly; a substep's impulse
//! on the substrate is shared between its updates at `t^n` and `t^{n+1}` by where in the
//! step it acts, `θ = elapsed / Δt`.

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
