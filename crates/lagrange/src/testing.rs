//! Helpers of the crate's unit tests.

/// A seeded linear congruential generator (Knuth's MMIX constants) of numbers in
/// `[−½, ½)`: the same sequence every run, so a randomised test is reproducible.
pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}
