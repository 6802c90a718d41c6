//! What a run measures and keeps: the references' scores, the points of
//! the learning curve, one evaluation of the agents trained on B.

use crate::diagnostics::Diagnostics;
use onedemo_core::algorithm::PhaseTimes;
use onedemo_core::evaluation::{EvalReport, normalised_score};
use serde::{Deserialize, Serialize};

/// The reference scores of docs/evaluation.md, computed once per run under the
/// same protocol and seeds as One-Demo.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct References {
    /// Uniform random actions.
    pub random: EvalReport,
    /// The env's scripted expert told the demo's task.
    pub expert: EvalReport,
    /// BC (1 demo): one π(s) per demo, trained on that demo only.
    pub bc: EvalReport,
    /// Mean score of the demos themselves (their own episodes).
    pub demos: f64,
    /// BC (n demos), paper §6: per episode one π(s) trained on the n demos
    /// it is given, pooled; only when `eval.demos` n > 1 (absent in runs
    /// from before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bc_pooled: Option<PooledBcReport>,
}

/// BC (n demos)'s evaluation, with its n.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PooledBcReport {
    /// Demos per episode.
    pub demos: usize,
    /// Its evaluation (under `demos` per episode).
    pub report: EvalReport,
}

impl References {
    /// (score − random) / (expert − random), NaN when undefined.
    pub fn normalise(&self, score: f64) -> f64 {
        normalised_score(score, self.random.mean, self.expert.mean).unwrap_or(f64::NAN)
    }
}

/// One evaluation point of the learning curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    /// Outer iterations done.
    pub iteration: usize,
    /// Environment steps collected.
    pub env_steps: u64,
    /// Training wall time so far (seconds, summed over resumed sessions).
    pub wall_s: f64,
    /// One-Demo's score (mean over demos, the env's metric).
    pub one_demo: f64,
    /// Normalised (NaN when expert ≤ random).
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub one_demo_normalised: f64,
    /// The no-encoder baseline's score.
    pub no_encoder: f64,
    /// Normalised.
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub no_encoder_normalised: f64,
    /// The goal-conditioned hindsight baseline's score (NaN in records
    /// written before it existed).
    #[serde(
        default = "crate::nan_json::nan",
        deserialize_with = "crate::nan_json::nan_from_null"
    )]
    pub hindsight: f64,
    /// Normalised.
    #[serde(
        default = "crate::nan_json::nan",
        deserialize_with = "crate::nan_json::nan_from_null"
    )]
    pub hindsight_normalised: f64,
    /// One-Demo's score per demo.
    pub per_demo: Vec<f64>,
    /// Mean imitation loss over the iterations since the last evaluation.
    pub imitation_loss: f64,
    /// Mean diversity reward written in the last iteration (after scaling).
    pub reward_mean: f64,
    /// Its maximum.
    pub reward_max: f64,
    /// SAC's temperature α (NaN for the scripted explorer).
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub alpha: f64,
    /// Buffer and encoder statistics.
    pub diagnostics: Diagnostics,
    /// Episodes collected so far (0 in records written before issue 31).
    #[serde(default)]
    pub episodes: u64,
    /// Goal-reaching competence (issue 31 § 1; NaN but for the goal
    /// explorer): the explorer's episodes since the previous record, and
    /// evaluation episodes toward goals uniform in the goal box.
    #[serde(default)]
    pub competence: crate::competence::Competence,
    /// The explorer's survival and B's forward motion (issue 25 § 2; NaN in
    /// records written before it, and the distances on envs that declare
    /// no forward velocity).
    #[serde(default)]
    pub locomotion: crate::locomotion::Locomotion,
    /// Wall time per phase of Algorithm 1, summed over the run so far.
    pub phase_times: PhaseTimes,
}

/// One evaluation of the agents trained in a run, on the same demos and seeds.
#[derive(Debug, Clone)]
pub struct Evaluations {
    /// One-Demo: π(s, E(demo)).
    pub one_demo: EvalReport,
    /// π(s), trained on B alongside.
    pub no_encoder: EvalReport,
    /// π(s, g), g = the demo's final observation, trained on B alongside.
    pub hindsight: EvalReport,
}
