//! The explorer's reward family (`[loop.reward]`; docs/algorithm.md §
//! "Why Eq. 6 goes to the corners"): which diversity R_i the relabelling
//! computes, and how it is written into a trajectory's per-step rewards.

use crate::diversity::RewardNormalisation;
use crate::knn::KnnDistance;

/// Which diversity reward the relabelling step computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DiversityReward {
    /// Eq. 6: R_i = Σ_j KL(N_i ‖ N_j) at the terminal step (the paper).
    #[default]
    KlSum,
    /// APT-style particle entropy, log(1 + kNN-mean D / D̄) (`crate::knn`).
    Knn {
        /// Neighbours (URLB: 12). While the comparison set holds fewer than
        /// k + 1 trajectories (the first iterations), all the others are used.
        k: usize,
        /// D(i, j).
        #[serde(default)]
        distance: KnnDistance,
    },
    /// Eq. 9 (paper Q9): R_i = Σ_j ‖z_i − z_j‖², z_i ~ N(μ_i, σ²_i) drawn
    /// afresh for every trajectory of B at each relabelling (the loop's
    /// `diversity-noise` stream), at the terminal step (`crate::diversity::
    /// euclidean_diversity`).
    Euclidean,
    /// Eqs. 7–8: a reward at every step from the prefix posteriors
    /// (`crate::prefix`).
    PrefixKl {
        /// What SAC receives at step j.
        #[serde(default)]
        signal: PrefixSignal,
    },
}

/// What SAC receives at step j under [`DiversityReward::PrefixKl`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PrefixSignal {
    /// R_{i,j} − R_{i,j−1} (R_{i,−1} = 0): the undiscounted return of a
    /// trajectory is then exactly its terminal R_{i,T}, Eq. 6's quantity
    /// measured on the same encoder, so the per-step form changes *when* the
    /// explorer learns of novelty, not *what* it maximises (the default).
    #[default]
    Increment,
    /// R_{i,j} itself at every step (Eq. 8 read literally): the return is
    /// Σ_j R_{i,j}, which favours trajectories that become novel early.
    Level,
}

/// Why a reward setting cannot be used with the rest of the loop config.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RewardConfigError {
    /// A setting is out of range; names the key.
    #[error("loop.{key}: {why}")]
    Invalid {
        /// The key under `loop`.
        key: &'static str,
        /// What is wrong.
        why: String,
    },
}

impl DiversityReward {
    /// Checks this reward against the rest of the loop's settings:
    /// `comparison_size` is the most trajectories a comparison set can hold
    /// (the buffer's capacity in trajectories, or those of one iteration).
    pub fn validate(
        &self,
        comparison_size: usize,
        normalisation: RewardNormalisation,
        reward_steps: usize,
    ) -> Result<(), RewardConfigError> {
        if reward_steps == 0 {
            return Err(RewardConfigError::Invalid {
                key: "reward_steps",
                why: "must be at least 1 (1 = the terminal step only)".into(),
            });
        }
        match *self {
            DiversityReward::KlSum | DiversityReward::Euclidean => Ok(()),
            DiversityReward::Knn { k, .. } => {
                if k == 0 || k >= comparison_size {
                    return Err(RewardConfigError::Invalid {
                        key: "reward.k",
                        why: format!(
                            "k = {k} must be in 1..{comparison_size} (the comparison set holds at \
                             most {comparison_size} trajectories)"
                        ),
                    });
                }
                Ok(())
            }
            DiversityReward::PrefixKl { .. } => {
                if reward_steps != 1 {
                    return Err(RewardConfigError::Invalid {
                        key: "reward_steps",
                        why: "prefix_kl already rewards every step; leave reward_steps = 1".into(),
                    });
                }
                if normalisation == RewardNormalisation::Rank {
                    return Err(RewardConfigError::Invalid {
                        key: "normalisation",
                        why: "rank is not an affine map, so it cannot be applied to per-step \
                              prefix rewards; use none, divide_by_mean or standardise"
                            .into(),
                    });
                }
                Ok(())
            }
        }
    }
}

/// A trajectory's per-step rewards from its terminal reward `total`: spread
/// evenly over its last `steps` transitions (all of them when shorter), 0
/// elsewhere. `steps` = 1 is the paper's terminal-only reward; a wider
/// spread shortens the credit assignment SAC must do through γ.
pub fn spread_terminal(total: f64, len: usize, steps: usize) -> Vec<f32> {
    let k = steps.clamp(1, len.max(1));
    let mut r = vec![0.0f32; len];
    for x in r.iter_mut().skip(len.saturating_sub(k)) {
        *x = (total / k as f64) as f32;
    }
    r
}

/// Per-step rewards from prefix rewards R_{i,j} after the normalisation's
/// affine map R ↦ a·R + b (a applied to every step; b once, at the terminal
/// step, so that the increments' sum is the normalised terminal reward).
pub fn prefix_signal(levels: &[f64], signal: PrefixSignal, a: f64, b: f64) -> Vec<f32> {
    let n = levels.len();
    let mut out: Vec<f32> = match signal {
        PrefixSignal::Increment => levels
            .iter()
            .enumerate()
            .map(|(j, r)| (a * (r - if j == 0 { 0.0 } else { levels[j - 1] })) as f32)
            .collect(),
        PrefixSignal::Level => levels.iter().map(|r| (a * r + b) as f32).collect(),
    };
    if signal == PrefixSignal::Increment && n > 0 {
        out[n - 1] += b as f32;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreading_keeps_the_total_and_fills_only_the_last_steps() {
        let r = spread_terminal(6.0, 5, 3);
        assert_eq!(r, vec![0.0, 0.0, 2.0, 2.0, 2.0]);
        assert_eq!(spread_terminal(6.0, 5, 1), vec![0.0, 0.0, 0.0, 0.0, 6.0]);
        // Wider than the trajectory: every step.
        assert_eq!(spread_terminal(4.0, 2, 10), vec![2.0, 2.0]);
    }

    #[test]
    fn increments_telescope_to_the_normalised_terminal_reward() {
        let levels = [1.0, 3.0, 2.5, 7.0];
        let r = prefix_signal(&levels, PrefixSignal::Increment, 0.5, -1.0);
        let sum: f32 = r.iter().sum();
        assert!((sum - (0.5 * 7.0 - 1.0)).abs() < 1e-6);
        assert_eq!(r[0], 0.5);
        let l = prefix_signal(&levels, PrefixSignal::Level, 2.0, 1.0);
        assert_eq!(l, vec![3.0, 7.0, 6.0, 15.0]);
    }

    #[test]
    fn bad_settings_name_their_key() {
        let knn = DiversityReward::Knn {
            k: 12,
            distance: KnnDistance::Kl,
        };
        assert!(knn.validate(250, RewardNormalisation::None, 1).is_ok());
        let e = knn.validate(12, RewardNormalisation::None, 1).unwrap_err();
        assert!(e.to_string().starts_with("loop.reward.k:"), "{e}");
        let zero = DiversityReward::Knn {
            k: 0,
            distance: KnnDistance::Kl,
        };
        assert!(zero.validate(250, RewardNormalisation::None, 1).is_err());
        let e = DiversityReward::KlSum
            .validate(250, RewardNormalisation::None, 0)
            .unwrap_err();
        assert!(e.to_string().starts_with("loop.reward_steps:"), "{e}");
        let prefix = DiversityReward::PrefixKl {
            signal: PrefixSignal::Increment,
        };
        assert!(prefix.validate(250, RewardNormalisation::Rank, 1).is_err());
        assert!(prefix.validate(250, RewardNormalisation::None, 4).is_err());
        assert!(
            prefix
                .validate(250, RewardNormalisation::DivideByMean, 1)
                .is_ok()
        );
    }
}
