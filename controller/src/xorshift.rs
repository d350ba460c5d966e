//! Deterministic pseudo-random test inputs (xorshift64), shared by the crate's unit tests.

/// Values in [0, 1) from a xorshift64 stream started at `seed` (not zero).
pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Values in [−0.5, 0.5): [`uniform`]'s, less one half.
pub(crate) fn centred(seed: u64) -> impl FnMut() -> f64 {
    let mut next = uniform(seed);
    move || next() - 0.5
}
