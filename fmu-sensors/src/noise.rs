//! The noise source: one ChaCha12 stream per channel and a fixed number of
//! draws per sample, so that sample k of a channel always takes the same
//! words of its stream whatever the other channels or the parameters do.
//!
//! Portability: rand_chacha documents ChaCha's output as portable and
//! reproducible; the conversion to numbers is ours (53-bit uniforms,
//! Box-Muller with the pure-Rust `libm`, whose `log` and `cos` give the same
//! bits on every platform, unlike the platform's C library).

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

/// The 32-bit words of its stream one sample takes: three u64 draws
/// (two for the Gaussian, one for the dropout).
pub const WORDS_PER_SAMPLE: u128 = 6;

/// 2^-53: the spacing of the uniforms.
const UNIT: f64 = 1.0 / (1u64 << 53) as f64;

/// The largest |Gaussian| Box-Muller can return here: sqrt(-2 ln 2^-53) =
/// 8.5717 (the smallest u1 is 2^-53), rounded up. Bounds a measurement for
/// the overflow check.
pub const GAUSSIAN_BOUND: f64 = 8.6;

/// The ChaCha key of a seed: its four little-endian bytes, the rest zero.
pub fn key(seed: i32) -> [u8; 32] {
    let mut k = [0u8; 32];
    k[..4].copy_from_slice(&seed.to_le_bytes());
    k
}

/// The generator of `channel` positioned at the draws of sample `sample`.
pub fn generator(seed: i32, channel: usize, sample: u64) -> ChaCha12Rng {
    let mut g = ChaCha12Rng::from_seed(key(seed));
    g.set_stream(channel as u64);
    g.set_word_pos(WORDS_PER_SAMPLE * u128::from(sample));
    g
}

/// What one sample draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draws {
    /// Standard normal.
    pub gaussian: f64,
    /// Uniform on [0, 1): the sample is lost when it is below the dropout probability.
    pub uniform: f64,
}

/// The next sample's draws (exactly [`WORDS_PER_SAMPLE`] words).
pub fn draw(g: &mut ChaCha12Rng) -> Draws {
    let (a, b, c) = (g.next_u64(), g.next_u64(), g.next_u64());
    Draws { gaussian: box_muller(open_unit(a), unit(b)), uniform: unit(c) }
}

/// The top 53 bits of `x` as a uniform on [0, 1).
pub fn unit(x: u64) -> f64 {
    (x >> 11) as f64 * UNIT
}

/// The top 53 bits of `x` as a uniform on (0, 1] (never 0: its log is taken).
pub fn open_unit(x: u64) -> f64 {
    ((x >> 11) + 1) as f64 * UNIT
}

/// Box-Muller, cosine branch: sqrt(-2 ln u1) cos(2 pi u2) is standard normal
/// for independent uniforms u1 on (0, 1] and u2 on [0, 1).
pub fn box_muller(u1: f64, u2: f64) -> f64 {
    libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(std::f64::consts::TAU * u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_cover_their_intervals_and_the_gaussian_its_bound() {
        assert_eq!(unit(0), 0.0);
        assert_eq!(unit(u64::MAX), 1.0 - UNIT);
        assert_eq!(open_unit(0), UNIT);
        assert_eq!(open_unit(u64::MAX), 1.0);
        let extreme = box_muller(open_unit(0), 0.0);
        assert!(extreme > 8.57 && extreme < GAUSSIAN_BOUND, "{extreme}");
        assert_eq!(box_muller(1.0, 0.3), 0.0);
    }

    #[test]
    fn seeking_to_a_sample_gives_the_draws_of_the_sequence() {
        let mut g = generator(42, 3, 0);
        let sequence: Vec<Draws> = (0..20).map(|_| draw(&mut g)).collect();
        for (k, d) in sequence.iter().enumerate() {
            assert_eq!(draw(&mut generator(42, 3, k as u64)), *d, "sample {k}");
        }
        // Other channels and seeds are other streams.
        assert_ne!(draw(&mut generator(42, 2, 0)), sequence[0]);
        assert_ne!(draw(&mut generator(43, 3, 0)), sequence[0]);
    }

    /// The stream is pinned: these bits are ChaCha12's (rand_chacha, key =
    /// the seed's bytes, stream = the channel) turned into numbers by the
    /// code above, as an independent ChaCha12 in Python (tests/test_sensors.py,
    /// from Bernstein's definition) computes them too. A change of either
    /// (say, a rand_chacha release) changes the noise of every run, which
    /// must be a deliberate decision.
    #[test]
    fn the_first_draws_are_pinned() {
        let g = |seed, ch| draw(&mut generator(seed, ch, 0));
        let pinned = [(0, 0, g(0, 0)), (1, 0, g(1, 0)), (1, 4, g(1, 4))];
        let bits: Vec<(u64, u64)> =
            pinned.iter().map(|(_, _, d)| (d.gaussian.to_bits(), d.uniform.to_bits())).collect();
        assert_eq!(bits, PINNED.to_vec(), "{pinned:?}");
    }

    const PINNED: [(u64, u64); 3] = [
        (4604950630017114663, 4590422426855916328),
        (4598438929062804305, 4588810288711538752),
        (13821977524620282411, 4605286313389993646),
    ];

    /// Mean, variance, skewness and kurtosis of 200,000 Gaussians, and the
    /// uniforms' mean, within about 5 standard errors.
    #[test]
    fn the_draws_have_the_moments_of_their_distributions() {
        let n = 200_000;
        let mut g = generator(7, 0, 0);
        let (mut s1, mut s2, mut s3, mut s4, mut su) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let d = draw(&mut g);
            let z = d.gaussian;
            s1 += z;
            s2 += z * z;
            s3 += z * z * z;
            s4 += z * z * z * z;
            su += d.uniform;
        }
        let n = n as f64;
        let (m1, m2, m3, m4, mu) = (s1 / n, s2 / n, s3 / n, s4 / n, su / n);
        // Standard errors: 1/sqrt(n), sqrt(2/n), sqrt(15/n), sqrt(96/n), sqrt(1/(12 n)).
        assert!(m1.abs() < 5.0 / n.sqrt(), "mean {m1}");
        assert!((m2 - 1.0).abs() < 5.0 * (2.0 / n).sqrt(), "variance {m2}");
        assert!(m3.abs() < 5.0 * (15.0 / n).sqrt(), "third moment {m3}");
        assert!((m4 - 3.0).abs() < 5.0 * (96.0 / n).sqrt(), "fourth moment {m4}");
        assert!((mu - 0.5).abs() < 5.0 / (12.0 * n).sqrt(), "uniform mean {mu}");
    }
}
