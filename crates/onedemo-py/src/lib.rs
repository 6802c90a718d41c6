//! # onedemo-py
//!
//! The Python package `onedemo` (issue 27): its native module `_onedemo`,
//! built by maturin with the `python` feature. The Python side
//! (`python/onedemo/__init__.py`) wraps it as Gymnasium environments.
//! Without the feature this crate is the seed rule the bindings use and
//! nothing else, so the workspace builds and tests without Python.

/// The reset seed of episode `k` of an env first reset with `base` (k = 0
/// is `base` itself): SplitMix64 of the pair, so an env reset without a seed
/// after a seeded reset goes on deterministically, as Gymnasium's
/// `reset(seed=None)` continues the env's RNG. The single env and the
/// vectorised one share it, so `make_vec` equals N independent envs. The
/// derived seeds have 63 bits, as every seed a config or numpy's int64 holds.
pub fn episode_seed(base: u64, k: u64) -> u64 {
    if k == 0 {
        return base;
    }
    let mut z = base ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) >> 1
}

#[cfg(feature = "python")]
mod py;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_episode_keeps_the_seed_and_later_ones_differ() {
        assert_eq!(episode_seed(7, 0), 7);
        let seeds: std::collections::HashSet<u64> = (0..1000).map(|k| episode_seed(7, k)).collect();
        assert_eq!(seeds.len(), 1000);
        assert_ne!(episode_seed(7, 1), episode_seed(8, 1));
        assert!((1..1000).all(|k| episode_seed(u64::MAX, k) <= i64::MAX as u64));
    }
}
