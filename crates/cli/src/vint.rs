//! The minimum interlocking velocity `V_int` by bisection on the outcome of an impact
//! (anchored or not), as pure functions over a caller's `FnMut(f64) -> Result<Outcome>`, so
//! that they are tested against synthetic outcomes with a known threshold.

use anyhow::{Result, bail};
use coldspray::Outcome;

/// Where the threshold lies after the search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bracket {
    /// The particle does not anchor at `rebounds_m_s` and anchors at `anchors_m_s`
    /// (`anchors_m_s - rebounds_m_s <= tolerance`).
    Found {
        /// Highest velocity tried that did not anchor (m/s).
        rebounds_m_s: f64,
        /// Lowest velocity tried that anchored (m/s).
        anchors_m_s: f64,
    },
    /// The particle anchors already at the low end: `V_int <= low`.
    LowAnchors {
        /// The low end (m/s).
        low_m_s: f64,
    },
    /// The particle does not anchor even at the high end: `V_int > high` (or never).
    HighDoesNotAnchor {
        /// The high end (m/s).
        high_m_s: f64,
    },
}

impl Bracket {
    /// The estimate of `V_int`: the middle of the final bracket, when bracketed.
    pub fn v_int(&self) -> Option<f64> {
        match *self {
            Bracket::Found {
                rebounds_m_s,
                anchors_m_s,
            } => Some(0.5 * (rebounds_m_s + anchors_m_s)),
            _ => None,
        }
    }
}

/// The result of a search: the bracket and every velocity tried with its outcome, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Search {
    /// Where the threshold lies.
    pub bracket: Bracket,
    /// (velocity in m/s, outcome) of each evaluation.
    pub trials: Vec<(f64, Outcome)>,
}

/// Bisection for the lowest velocity at which the particle anchors, between `low` and `high`
/// (m/s), until the bracket is at most `tolerance` wide. `outcome(v)` runs (or looks up) an
/// impact at `v`; `Undecided` counts as not anchored. The ends are checked first (low must
/// not anchor, high must), else the answer is that the threshold is not bracketed.
pub fn bisect(
    low: f64,
    high: f64,
    tolerance: f64,
    mut outcome: impl FnMut(f64) -> Result<Outcome>,
) -> Result<Search> {
    if !(low.is_finite() && high.is_finite() && low >= 0.0 && low < high) {
        bail!("--low {low} --high {high}: need 0 <= low < high, both finite (m/s)");
    }
    if !(tolerance.is_finite() && tolerance > 0.0) {
        bail!("--tolerance {tolerance}: need a positive velocity (m/s)");
    }
    let mut trials = Vec::new();
    let mut anchored = |v: f64, trials: &mut Vec<(f64, Outcome)>| -> Result<bool> {
        let o = outcome(v)?;
        trials.push((v, o));
        Ok(o == Outcome::Anchored)
    };
    if anchored(low, &mut trials)? {
        return Ok(Search {
            bracket: Bracket::LowAnchors { low_m_s: low },
            trials,
        });
    }
    if !anchored(high, &mut trials)? {
        return Ok(Search {
            bracket: Bracket::HighDoesNotAnchor { high_m_s: high },
            trials,
        });
    }
    let (mut lo, mut hi) = (low, high);
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        if anchored(mid, &mut trials)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Search {
        bracket: Bracket::Found {
            rebounds_m_s: lo,
            anchors_m_s: hi,
        },
        trials,
    })
}

/// The outcome of one velocity with retries: `run(k)` runs it with the end time multiplied
/// by `2^k`; an `Undecided` outcome is run again with the end time doubled, at most
/// `max_doublings` times. Returns the last outcome (still `Undecided` when every try was)
/// and the doublings used.
pub fn with_retries(
    max_doublings: u32,
    mut run: impl FnMut(u32) -> Result<Outcome>,
) -> Result<(Outcome, u32)> {
    let mut k = 0;
    loop {
        let o = run(k)?;
        if o != Outcome::Undecided || k >= max_doublings {
            return Ok((o, k));
        }
        k += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn threshold(vt: f64) -> impl FnMut(f64) -> Result<Outcome> {
        move |v| {
            Ok(if v >= vt {
                Outcome::Anchored
            } else {
                Outcome::Rebounded
            })
        }
    }

    #[test]
    fn bisection_brackets_a_known_threshold_within_the_tolerance() {
        for vt in [301.0, 537.0, 612.5, 799.0] {
            let s = bisect(300.0, 800.0, 5.0, threshold(vt)).unwrap();
            let Bracket::Found {
                rebounds_m_s,
                anchors_m_s,
            } = s.bracket
            else {
                panic!("{vt}: {:?}", s.bracket)
            };
            assert!(rebounds_m_s < vt && vt <= anchors_m_s, "{vt}: {s:?}");
            assert!(anchors_m_s - rebounds_m_s <= 5.0);
            assert!((s.bracket.v_int().unwrap() - vt).abs() <= 5.0);
            // The two ends, then ceil(log2(500 / 5)) = 7 halvings.
            assert_eq!(s.trials.len(), 9, "{vt}");
            assert_eq!(s.trials[0], (300.0, Outcome::Rebounded));
            assert_eq!(s.trials[1], (800.0, Outcome::Anchored));
        }
    }

    #[test]
    fn an_unbracketed_threshold_is_an_answer_not_an_error() {
        let s = bisect(300.0, 800.0, 5.0, threshold(250.0)).unwrap();
        assert_eq!(s.bracket, Bracket::LowAnchors { low_m_s: 300.0 });
        assert_eq!(s.trials.len(), 1, "the high end need not run");
        let s = bisect(300.0, 800.0, 5.0, threshold(900.0)).unwrap();
        assert_eq!(s.bracket, Bracket::HighDoesNotAnchor { high_m_s: 800.0 });
        assert_eq!(s.trials.len(), 2);
        assert_eq!(s.bracket.v_int(), None);
    }

    #[test]
    fn bad_brackets_are_errors_that_name_the_arguments() {
        let e = bisect(800.0, 300.0, 5.0, threshold(1.0)).unwrap_err();
        assert!(e.to_string().contains("--low"), "{e}");
        let e = bisect(300.0, 800.0, 0.0, threshold(1.0)).unwrap_err();
        assert!(e.to_string().contains("--tolerance"), "{e}");
        assert!(bisect(f64::NAN, 800.0, 5.0, threshold(1.0)).is_err());
    }

    #[test]
    fn a_failing_run_stops_the_search_with_its_error() {
        let e = bisect(300.0, 800.0, 5.0, |v| {
            if v > 500.0 {
                bail!("run at {v} failed")
            }
            Ok(Outcome::Rebounded)
        })
        .unwrap_err();
        assert!(e.to_string().contains("800"), "{e}");
    }

    #[test]
    fn undecided_runs_are_retried_with_doubled_end_times() {
        // Decided on the second try.
        let mut calls = Vec::new();
        let (o, k) = with_retries(2, |k| {
            calls.push(k);
            Ok(if k == 0 {
                Outcome::Undecided
            } else {
                Outcome::Anchored
            })
        })
        .unwrap();
        assert_eq!((o, k), (Outcome::Anchored, 1));
        assert_eq!(calls, vec![0, 1]);
        // Never decided: three tries, then still undecided.
        let mut n = 0;
        let (o, k) = with_retries(2, |_| {
            n += 1;
            Ok(Outcome::Undecided)
        })
        .unwrap();
        assert_eq!((o, k, n), (Outcome::Undecided, 2, 3));
    }

    #[test]
    fn bisection_over_retried_outcomes_finds_the_threshold_and_counts_undecided_as_not_anchored() {
        // Above 537 m/s the particle anchors, but below 600 m/s the first end time is too
        // short to tell; between 500 and 537 m/s it never settles (counted as not anchored).
        let synthetic = |v: f64, k: u32| {
            if v >= 537.0 {
                if v < 600.0 && k == 0 {
                    Outcome::Undecided
                } else {
                    Outcome::Anchored
                }
            } else if v >= 500.0 {
                Outcome::Undecided
            } else {
                Outcome::Rebounded
            }
        };
        let mut runs = 0;
        let s = bisect(300.0, 800.0, 5.0, |v| {
            with_retries(2, |k| {
                runs += 1;
                Ok(synthetic(v, k))
            })
            .map(|(o, _)| o)
        })
        .unwrap();
        let Bracket::Found {
            rebounds_m_s,
            anchors_m_s,
        } = s.bracket
        else {
            panic!("{s:?}")
        };
        assert!(rebounds_m_s < 537.0 && 537.0 <= anchors_m_s, "{s:?}");
        assert!(runs > s.trials.len(), "some velocities were retried");
        assert!(s.trials.iter().any(|t| t.1 == Outcome::Undecided));
    }
}
