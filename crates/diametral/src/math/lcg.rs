//! A deterministic stream of pseudo-random numbers for the unit tests' random inputs (a
//! 64-bit linear congruential generator, Knuth's MMIX constants): the same seed, the same
//! cases, on every machine.

/// The generator; its state is the seed.
pub(crate) struct Lcg(pub u64);

impl Lcg {
    /// The next number in [0, 1).
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The next number in [-1, 1).
    pub(crate) fn signed(&mut self) -> f64 {
        self.next() * 2.0 - 1.0
    }
}
