//! The instruction set of the vector kernels, chosen at run time (function
//! multiversioning, crate `multiversion`).

use std::cell::Cell;

use multiversion::multiversion;

thread_local! {
    /// Whether [`dispatch`] runs the baseline version on this thread.
    static BASELINE: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` compiled for the best instruction set of this processor: x86-64-v4
/// (AVX-512), x86-64-v3 (AVX2 + FMA) or the baseline x86-64 (SSE2).
///
/// `f` (a closure, inlined into each version) and the `#[inline(always)]` lane code it
/// calls are compiled once per instruction set. The versions give the same bits: see the
/// crate documentation. Call it around a whole loop (a chunk of elements or a row of
/// cells), not per element: the choice costs a thread-local and an atomic load per call.
#[inline]
pub fn dispatch<R>(f: impl FnOnce() -> R) -> R {
    if BASELINE.with(Cell::get) {
        f()
    } else {
        best(f)
    }
}

/// Make [`dispatch`] on the calling thread run the baseline x86-64 version (`true`) or the
/// best one (`false`, the default): to compare the versions' results in one process, e.g.
/// from the start handler of a thread pool.
pub fn force_baseline_on_this_thread(on: bool) {
    BASELINE.with(|b| b.set(on));
}

/// [`dispatch`]'s choice of version.
#[multiversion(targets(
    "x86_64+avx+avx2+fma+bmi1+bmi2+f16c+lzcnt+movbe+popcnt+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx+avx2+fma+bmi1+bmi2+f16c+lzcnt+movbe+popcnt",
))]
fn best<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// The instruction set [`dispatch`] runs the kernels with on this processor, as
/// `"x86-64-v3 avx2+fma"`.
#[multiversion(targets(
    "x86_64+avx+avx2+fma+bmi1+bmi2+f16c+lzcnt+movbe+popcnt+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx+avx2+fma+bmi1+bmi2+f16c+lzcnt+movbe+popcnt",
))]
pub fn kernels() -> &'static str {
    multiversion::target::match_target! {
        "x86_64+avx512f" => "x86-64-v4 avx512+fma",
        "x86_64+avx2+fma" => "x86-64-v3 avx2+fma",
        "x86_64" => "x86-64 sse2",
        _ => "scalar",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatch_runs_the_closure_once_and_names_an_instruction_set() {
        let mut calls = 0;
        assert_eq!(
            dispatch(|| {
                calls += 1;
                7
            }),
            7
        );
        assert_eq!(calls, 1);
        #[cfg(target_arch = "x86_64")]
        {
            let k = kernels();
            assert!(k.starts_with("x86-64"), "{k}");
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                assert_ne!(
                    k, "x86-64 sse2",
                    "an AVX2 + FMA processor runs the v3 or v4 kernels"
                );
            }
        }
    }
}
