//! Does the goal explorer reach the goals it pursues? (issue 31 § 1): the
//! record's competence numbers, computed by `Run::competence_now`.

use serde::{Deserialize, Serialize};

/// Does the goal explorer reach the goals it pursues (issue 31 § 1)? A goal
/// counts as reached when the episode ends within [`REACHED`] of it (in box
/// diagonals, the coverage diagnostics' 5 %).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Competence {
    /// Fraction of ρ's own episodes since the previous record that ended
    /// within [`REACHED`] of their goal (the random warm-up excluded).
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub own_reached: f64,
    /// Median over them of ‖φ(s_T) − g‖ / D.
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub own_miss: f64,
    /// The same fraction for `goal.competence_episodes` evaluation episodes
    /// toward goals uniform in the declared box, with the mean action (not
    /// added to B).
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub box_reached: f64,
    /// Median miss of those.
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub box_miss: f64,
}

impl Default for Competence {
    fn default() -> Self {
        Self {
            own_reached: f64::NAN,
            own_miss: f64::NAN,
            box_reached: f64::NAN,
            box_miss: f64::NAN,
        }
    }
}

/// A goal is reached within this fraction of the goal box's diagonal.
pub const REACHED: f64 = 0.05;

/// The evaluation episodes toward box goals reset with seeds from here on
/// (above demo seeds 1000+, evaluation seeds 1 000 000+ and the held-out sets).
pub(crate) const COMPETENCE_SEED_BASE: u64 = 3_000_000;

/// (fraction within [`REACHED`], median) of `misses` (NaN, NaN when empty).
pub(crate) fn reached_and_median(misses: Vec<f64>) -> (f64, f64) {
    if misses.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let reached = misses.iter().filter(|m| **m <= REACHED).count() as f64 / misses.len() as f64;
    (reached, crate::coverage::median(misses))
}
