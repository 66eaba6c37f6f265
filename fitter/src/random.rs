//! The seeded random numbers of the host crates: ChaCha8 from `rand_chacha`, whose
//! stream for a seed is the same on every platform (a named generator, unlike
//! `rand::rngs::StdRng`, whose algorithm may change), so that the generator's sample
//! poses and a simulation's noise are reproducible for a given `Cargo.lock`.

use rand::SeedableRng;

/// The generator.
pub type Rng = rand_chacha::ChaCha8Rng;

/// A generator seeded with `seed`.
pub fn seeded(seed: u64) -> Rng {
    Rng::seed_from_u64(seed)
}
