//! Named, portable random streams.
//!
//! Every sample has its own 64-bit *sample seed*, derived from the run's master seed
//! and the sample's index, so sample `i` is the same whatever the number of samples or
//! threads. From a sample seed, ChaCha8 streams (one per [`Stream`]) give the porosity
//! pattern, the thermal noise, the disordered thresholds and stiffnesses independently of each
//! other.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The independent random streams of one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Which springs are absent.
    Porosity = 0,
    /// Thermal force noise.
    Noise = 1,
    /// Disordered breaking thresholds.
    Thresholds = 2,
    /// Disordered spring stiffnesses.
    Stiffness = 3,
}

/// The SplitMix64 finaliser: a bijective 64-bit mix.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The sample seed of sample `index` of a run with master seed `master`:
/// `splitmix64(master ⊕ splitmix64(index))`. Distinct runs do not share samples
/// (unlike `master + index`).
pub fn sample_seed(master: u64, index: u64) -> u64 {
    splitmix64(master ^ splitmix64(index))
}

/// The generator of one stream of a sample seed: ChaCha8 seeded from the seed, on the
/// stream's own ChaCha stream number.
pub fn stream_rng(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream as u64);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_and_repeat() {
        let a: u64 = stream_rng(7, Stream::Porosity).random();
        let b: u64 = stream_rng(7, Stream::Noise).random();
        assert_ne!(a, b);
        assert_eq!(a, stream_rng(7, Stream::Porosity).random::<u64>());
        assert_ne!(sample_seed(0, 1), sample_seed(1, 0));
        assert_ne!(sample_seed(0, 0), sample_seed(0, 1));
    }
}
