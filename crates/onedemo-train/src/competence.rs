//! Does the goal explorer reach the goals it pursues? (issue 31 § 1): the
//! record's competence numbers, computed by `Run::competence_now`.

use onedemo_core::env::{Env, EnvError};
use onedemo_core::seed::Seeds;
use onedemo_sac::conditioned::ConditionedSac;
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
const COMPETENCE_SEED_BASE: u64 = 3_000_000;

/// (fraction within [`REACHED`], median) of `misses` (NaN, NaN when empty).
fn reached_and_median(misses: Vec<f64>) -> (f64, f64) {
    if misses.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let reached = misses.iter().filter(|m| **m <= REACHED).count() as f64 / misses.len() as f64;
    (reached, crate::coverage::median(misses))
}

/// The competence of `explorer` after `iteration` iterations: its own
/// episodes with ids ≥ `since` (those since the previous record), and `n`
/// evaluation episodes on `env` toward goals uniform in the box, drawn from
/// `seeds`' stream for this iteration and reset with seeds of their own, so
/// they change nothing the run does next. NaN without a goal space.
pub fn measure(
    explorer: &mut ConditionedSac,
    env: &mut dyn Env,
    seeds: &Seeds,
    iteration: usize,
    n: usize,
    since: u64,
) -> Result<Competence, EnvError> {
    let Some(space) = explorer.inputs().goal.clone() else {
        return Ok(Competence::default());
    };
    let own: Vec<f64> = explorer
        .goal_misses()
        .filter(|(id, _)| id.0 >= since)
        .map(|(_, m)| f64::from(m))
        .collect();
    let (own_reached, own_miss) = reached_and_median(own);
    let mut rng = seeds.rng(&iteration.to_string());
    let goals: Vec<Vec<f32>> = (0..n).map(|_| space.uniform_goal(&mut rng)).collect();
    let resets: Vec<u64> = (0..n as u64)
        .map(|i| COMPETENCE_SEED_BASE + 1000 * iteration as u64 + i)
        .collect();
    let misses = explorer.reach_goals(env, &goals, &resets)?;
    let (box_reached, box_miss) = reached_and_median(misses);
    Ok(Competence {
        own_reached,
        own_miss,
        box_reached,
        box_miss,
    })
}
