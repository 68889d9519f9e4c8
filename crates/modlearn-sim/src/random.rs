//! The one random number generator, and the two ways the simulator draws from it.
//!
//! Draws are made from raw `u64`s with fixed formulas, so that a seed's
//! trajectory does not change when a dependency changes its sampling code.

use rand_core::Rng;
pub use rand_core::SeedableRng;

/// The generator every run draws from: xoshiro256++, seeded from one `u64`.
pub type SimRng = rand_xoshiro::Xoshiro256PlusPlus;

/// A generator seeded from `seed`.
pub fn rng_from_seed(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed)
}

/// A uniform integer in `0..n` (`n > 0`), by Lemire's multiply-and-reject.
#[inline]
pub fn below(rng: &mut SimRng, n: u32) -> u32 {
    debug_assert!(n > 0);
    loop {
        let m = (rng.next_u32() as u64) * (n as u64);
        let low = m as u32;
        if low >= n || low >= n.wrapping_neg() % n {
            return (m >> 32) as u32;
        }
    }
}

/// A uniform `f64` in `[0, 1)` with 53 random bits.
#[inline]
pub fn unit(rng: &mut SimRng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}
