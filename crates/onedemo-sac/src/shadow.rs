//! The lockstep diagnostic of issue 24: a second copy of SAC's networks (a
//! *shadow*), on another engine or with a rounding-level change of one
//! setting, fed exactly the primary's batches and noise at every update, so
//! that the only differences between the two are the engines' arithmetic.
//! Each update records how far the shadow's parameters have drifted from the
//! primary's ([`Divergence`]). Drift that grows faster than the control's
//! (burn shadowing burn with τ moved by 2 ulps), or jumps at one update,
//! points at a difference in what the engines compute, not in rounding.
//!
//! The shadow never acts: the primary collects the data, as in a run on the
//! primary engine alone.

use crate::config::{Engine, SacConfig};
use crate::stats::{SacParameters, UpdateStats};
use onedemo_nn::fused::shadow::relative_distance as relative;

/// Why a shadow cannot be attached.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ShadowError {
    /// The primary has already been updated: the shadow would not start from
    /// the same networks and optimizer state.
    #[error("a shadow must be attached before the first update (this agent has {0})")]
    AfterUpdates(u64),
    /// A bad setting.
    #[error("shadow: {0}")]
    Invalid(String),
}

/// What the shadow is: the engine it runs on, and its τ (the control moves
/// τ by a few ulps on the primary's engine).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowConfig {
    /// The shadow's engine.
    pub engine: Engine,
    /// The shadow's Polyak coefficient (the primary's τ for an engine
    /// comparison).
    pub tau: f64,
    /// Record every `every`-th update (≥ 1): a whole run is 80 000 updates.
    pub every: u64,
}

/// How far the shadow is from the primary after one update.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Divergence {
    /// The primary's update count after this update (1-based).
    pub update: u64,
    /// max |θ_primary − θ_shadow| over every parameter (actor, critics,
    /// targets, log α).
    pub max_abs: f32,
    /// ‖θ_p − θ_s‖ / ‖θ_p‖ over the actor's parameters.
    pub actor_rel: f64,
    /// The same over both critics.
    pub critic_rel: f64,
    /// The same over both target critics.
    pub target_rel: f64,
    /// log α_primary − log α_shadow.
    pub log_alpha_diff: f32,
    /// The primary's critic loss at this update.
    pub critic_loss: f32,
    /// The shadow's critic loss on the same batch.
    pub shadow_critic_loss: f32,
    /// The primary's actor loss.
    pub actor_loss: f32,
    /// The shadow's actor loss.
    pub shadow_actor_loss: f32,
    /// max |a_primary − a_shadow| over the actions taken since the last
    /// record, each engine acting on the same observation and noise (the
    /// acting path: the collected data are the primary's).
    pub action_diff: f32,
}

fn max_abs(a: &[Vec<f32>], b: &[Vec<f32>]) -> f32 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f32::max)
}

impl Divergence {
    /// The divergence between the primary's parameters `p` and the shadow's
    /// `s` after update `update`, with both updates' statistics.
    pub fn between(
        update: u64,
        p: &SacParameters,
        s: &SacParameters,
        primary: &UpdateStats,
        shadow: &UpdateStats,
    ) -> Self {
        Self {
            update,
            max_abs: max_abs(&p.actor, &s.actor)
                .max(max_abs(&p.critic, &s.critic))
                .max(max_abs(&p.target, &s.target))
                .max((p.log_alpha - s.log_alpha).abs()),
            actor_rel: relative(&p.actor, &s.actor),
            critic_rel: relative(&p.critic, &s.critic),
            target_rel: relative(&p.target, &s.target),
            log_alpha_diff: p.log_alpha - s.log_alpha,
            critic_loss: primary.critic_loss,
            shadow_critic_loss: shadow.critic_loss,
            actor_loss: primary.actor_loss,
            shadow_actor_loss: shadow.actor_loss,
            action_diff: 0.0,
        }
    }
}

impl ShadowConfig {
    /// The shadow's SAC settings: the primary's with this engine and τ.
    pub(crate) fn sac_config(&self, primary: &SacConfig) -> SacConfig {
        SacConfig {
            engine: self.engine,
            tau: self.tau,
            ..primary.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(x: f32) -> SacParameters {
        SacParameters {
            actor: vec![vec![1.0, x]],
            critic: vec![vec![2.0]],
            target: vec![vec![2.0]],
            log_alpha: 0.5,
        }
    }

    #[test]
    fn divergence_measures_the_largest_and_relative_differences() {
        let s = UpdateStats::default();
        let d = Divergence::between(7, &params(0.0), &params(0.5), &s, &s);
        assert_eq!(d.update, 7);
        assert_eq!(d.max_abs, 0.5);
        assert!((d.actor_rel - 0.5).abs() < 1e-12, "{}", d.actor_rel);
        assert_eq!(
            (d.critic_rel, d.target_rel, d.log_alpha_diff),
            (0.0, 0.0, 0.0)
        );
        let same = Divergence::between(1, &params(0.3), &params(0.3), &s, &s);
        assert_eq!(same.max_abs, 0.0);
    }
}
