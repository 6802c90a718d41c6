//! Seeding: one master seed per run, split into named, independent streams.
//!
//! Every source of randomness in a run (environment resets, exploration noise,
//! minibatch sampling, network initialisation, evaluation) draws from its own
//! stream, derived from the master seed and the stream's name. Adding a new
//! stream therefore never shifts the numbers another stream produces, and the
//! same master seed gives the same run on the same build.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The random number generator used throughout the project.
///
/// ChaCha8 is portable (same sequence on every platform) and fast enough for
/// everything outside the networks' own kernels.
pub type Rng = ChaCha8Rng;

/// A master seed from which named streams are derived.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Seeds {
    master: u64,
}

impl Seeds {
    /// Wraps a master seed.
    pub fn new(master: u64) -> Self {
        Self { master }
    }

    /// The master seed.
    pub fn master(&self) -> u64 {
        self.master
    }

    /// A 64-bit seed for the stream called `name`.
    ///
    /// The name is hashed with FNV-1a (stable across Rust versions, unlike
    /// `std`'s hasher) and mixed with the master seed by SplitMix64.
    pub fn seed(&self, name: &str) -> u64 {
        splitmix64(self.master ^ splitmix64(fnv1a(name.as_bytes())))
    }

    /// A generator for the stream called `name`.
    pub fn rng(&self, name: &str) -> Rng {
        Rng::seed_from_u64(self.seed(name))
    }

    /// A child seed set for a sub-component (e.g. one run of an experiment).
    pub fn child(&self, name: &str) -> Seeds {
        Seeds::new(self.seed(name))
    }
}

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Draws a standard normal variate by the Box–Muller transform.
///
/// Written out rather than taken from `rand_distr` on purpose: every env
/// reset, demo and committed result is a function of these exact numbers,
/// and `rand_distr`'s samplers (ziggurat) are free to change their output
/// between versions. Two uniforms in, one normal out, fixed here.
pub fn standard_normal(rng: &mut Rng) -> f64 {
    use rand::Rng as _;
    // u1 in (0, 1] so that ln(u1) is finite.
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Draws uniformly from `[lo, hi)` (lo + (hi − lo)·u, fixed for the same
/// bit-stability reason as [`standard_normal`]).
pub fn uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    use rand::Rng as _;
    lo + (hi - lo) * rng.random::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn same_master_same_streams() {
        let a = Seeds::new(7);
        let b = Seeds::new(7);
        assert_eq!(a.seed("env"), b.seed("env"));
        let x: u64 = a.rng("sac").random();
        let y: u64 = b.rng("sac").random();
        assert_eq!(x, y);
    }

    #[test]
    fn streams_differ_by_name_and_master() {
        let s = Seeds::new(7);
        assert_ne!(s.seed("env"), s.seed("sac"));
        assert_ne!(Seeds::new(7).seed("env"), Seeds::new(8).seed("env"));
        assert_ne!(s.child("run0").seed("env"), s.child("run1").seed("env"));
    }

    #[test]
    fn normal_has_unit_moments() {
        let mut rng = Seeds::new(1).rng("test");
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "var {var}");
    }
}
