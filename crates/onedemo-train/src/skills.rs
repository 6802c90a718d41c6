//! What ρ's own skills do under the env's metric (issue 25's diagnosis): a
//! latent explorer's One-Demo can only be as good as the skill π learns to
//! reproduce, so `onedemo eval` rolls out each axis skill ±e_i with ρ's mean
//! action and scores it as the protocol scores an agent. The env's reward is
//! read here and nowhere in training.

use onedemo_core::env::{EnvError, Metric};
use serde::{Deserialize, Serialize};

/// One evaluation episode of a skill.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillEpisode {
    /// The last observation.
    pub final_obs: Vec<f32>,
    /// The env's rewards, step by step.
    pub rewards: Vec<f32>,
    /// Σ v_t·dt of the env's declared forward velocity (`None` without one).
    pub forward: Option<f64>,
}

/// A skill's episodes, summarised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkillScore {
    /// The skill z.
    pub skill: Vec<f32>,
    /// Mean of the env's metric over the episodes.
    pub score: f64,
    /// Mean episode length (steps).
    pub length: f64,
    /// Mean forward position reached (NaN without a forward velocity).
    pub forward: f64,
}

/// Evaluation episodes of skills reset with seeds from here on (apart from
/// demo, evaluation, held-out and competence seeds).
pub const SKILL_SEED_BASE: u64 = 4_000_000;

/// The axis skills of a d-dimensional unit-vector skill space: +e_0, −e_0,
/// +e_1, … (for d = 1, forward and backward).
pub fn axis_skills(d: usize) -> Vec<Vec<f32>> {
    (0..d)
        .flat_map(|i| {
            [1.0f32, -1.0].map(|sign| {
                let mut z = vec![0.0; d];
                z[i] = sign;
                z
            })
        })
        .collect()
}

/// One evaluation episode of skill z from reset seed s.
pub type SkillRollout<'a> = dyn FnMut(&[f32], u64) -> Result<SkillEpisode, EnvError> + 'a;

/// Scores each of `skills` over `episodes` episodes reset with seeds
/// [`SKILL_SEED_BASE`] + k (the same starts for every skill), one episode of
/// skill z from seed s being `rollout(z, s)`.
pub fn measure(
    skills: &[Vec<f32>],
    episodes: usize,
    metric: Metric,
    rollout: &mut SkillRollout<'_>,
) -> Result<Vec<SkillScore>, EnvError> {
    skills
        .iter()
        .map(|z| {
            let (mut score, mut length, mut forward) = (0.0, 0.0, 0.0);
            for k in 0..episodes {
                let e = rollout(z, SKILL_SEED_BASE + k as u64)?;
                score += metric.score(&e.rewards).unwrap_or(f64::NAN);
                length += e.rewards.len() as f64;
                forward += e.forward.unwrap_or(f64::NAN);
            }
            let n = episodes.max(1) as f64;
            Ok(SkillScore {
                skill: z.clone(),
                score: score / n,
                length: length / n,
                forward: forward / n,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_skills_are_the_signed_unit_vectors() {
        assert_eq!(axis_skills(1), vec![vec![1.0], vec![-1.0]]);
        assert_eq!(
            axis_skills(2),
            vec![
                vec![1.0, 0.0],
                vec![-1.0, 0.0],
                vec![0.0, 1.0],
                vec![0.0, -1.0]
            ]
        );
    }

    #[test]
    fn measure_averages_the_metric_length_and_distance_per_skill() {
        let mut seeds = vec![];
        let mut rollout = |z: &[f32], seed: u64| {
            seeds.push(seed);
            let steps = if z[0] > 0.0 { 3 } else { 1 };
            Ok(SkillEpisode {
                final_obs: vec![],
                rewards: vec![z[0] + (seed - SKILL_SEED_BASE) as f32; steps],
                forward: Some(f64::from(z[0])),
            })
        };
        let s = measure(&axis_skills(1), 2, Metric::Return, &mut rollout).expect("measure");
        // +1: returns 3·1 and 3·2; −1: returns −1 and 0.
        assert_eq!((s[0].score, s[0].length, s[0].forward), (4.5, 3.0, 1.0));
        assert_eq!((s[1].score, s[1].length, s[1].forward), (-0.5, 1.0, -1.0));
        assert_eq!(seeds, [4_000_000, 4_000_001, 4_000_000, 4_000_001]);
    }
}
