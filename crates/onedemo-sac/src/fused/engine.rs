//! SAC's update on the fused engine: the same losses, order and f32
//! arithmetic as the burn engine (`crate::burn_engine`), written as a few
//! matrix products per layer on contiguous buffers instead of a graph of
//! small tensor operations (issue 13: burn's per-operation cost dominates
//! at Table 1's sizes).

use super::actor::{Actor, Sample};
use super::adam::{AdamStep, Moments};
use super::stack::Stack;
use crate::config::{SacConfig, Temperature};
use crate::stats::UpdateStats;
use onedemo_core::buffer::TransitionBatch;

/// Actor, twin critics Q1/Q2, their targets, log α, and the optimizers'
/// state (moments live in the layers; step counts here).
#[derive(Debug, Clone, PartialEq)]
pub struct FusedSac {
    /// π.
    pub actor: Actor,
    /// Q1 and Q2.
    pub critics: [Stack; 2],
    /// Q1' and Q2' (Polyak averages, never trained).
    pub targets: [Stack; 2],
    /// log α.
    pub log_alpha: f32,
    /// Adam moments of log α.
    pub log_alpha_moments: Moments,
    /// Adam steps taken by the actor, critic and temperature optimizers.
    pub steps: OptimizerSteps,
    obs_dim: usize,
}

/// How many Adam steps each optimizer took (Adam's bias correction reads it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct OptimizerSteps {
    /// The actor's.
    pub actor: u64,
    /// The critics'.
    pub critic: u64,
    /// log α's.
    pub alpha: u64,
}

/// [obs | actions] row by row: the critics' input.
fn concat(obs: &[f32], od: usize, actions: &[f32], ad: usize) -> Vec<f32> {
    let mut x = Vec::with_capacity(obs.len() + actions.len());
    for (o, a) in obs.chunks_exact(od).zip(actions.chunks_exact(ad)) {
        x.extend_from_slice(o);
        x.extend_from_slice(a);
    }
    x
}

fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len() as f32
}

impl FusedSac {
    /// The engine from its networks (Adam moments zero, no steps taken).
    pub fn new(actor: Actor, critics: [Stack; 2], targets: [Stack; 2], log_alpha: f32) -> Self {
        let obs_dim = actor.trunk.layers.first().map_or(0, |l| l.input);
        Self {
            actor,
            critics,
            targets,
            log_alpha,
            log_alpha_moments: Moments::zeros(1),
            steps: OptimizerSteps::default(),
            obs_dim,
        }
    }

    /// α = exp(log α), rounded as the burn engine does (f32 exp).
    pub fn alpha(&self) -> f64 {
        f64::from(self.log_alpha.exp())
    }

    /// (Q1, Q2) at rows of (s, a).
    pub fn q_values(&self, obs: &[f32], actions: &[f32]) -> [Vec<f32>; 2] {
        let ad = self.actor.act_dim();
        let rows = actions.len() / ad.max(1);
        let x = concat(obs, self.obs_dim, actions, ad);
        self.critics
            .each_ref()
            .map(|q| q.forward(&x, rows).output().to_vec())
    }

    /// One update in the burn engine's order: temperature (Eq. 18 of
    /// Haarnoja et al. 2018b), critics (Eq. 5), actor (Eq. 7), Polyak step.
    /// `eps_pi` and `eps_next` are the standard-normal draws for ã ~ π(·|s)
    /// and a' ~ π(·|s'), rows × act each.
    pub fn update(
        &mut self,
        batch: &TransitionBatch,
        eps_pi: &[f32],
        eps_next: &[f32],
        config: &SacConfig,
        target_entropy: f64,
    ) -> UpdateStats {
        let pi = self.actor.sample(&batch.obs, batch.rewards.len(), eps_pi);
        let (alpha_loss, entropy) = self.update_temperature(&pi, config, target_entropy);
        let (critic_loss, q_mean) = self.update_critics(batch, eps_next, config);
        let actor_loss = self.update_actor(batch, &pi, config);
        for (t, q) in self.targets.iter_mut().zip(&self.critics) {
            t.polyak_from(q, config.tau);
        }
        UpdateStats {
            critic_loss,
            actor_loss,
            alpha_loss,
            alpha: self.alpha() as f32,
            entropy,
            q_mean,
        }
    }

    /// J(α) = −E[log α (log π + H̄)]; ∂J/∂log α = −E[log π + H̄].
    fn update_temperature(
        &mut self,
        pi: &Sample,
        config: &SacConfig,
        target_entropy: f64,
    ) -> (f32, f32) {
        let entropy = -mean(&pi.log_prob);
        if matches!(config.temperature, Temperature::Fixed { .. }) {
            return (0.0, entropy);
        }
        let h = target_entropy as f32;
        let target: Vec<f32> = pi.log_prob.iter().map(|l| l + h).collect();
        let loss = -mean(
            &target
                .iter()
                .map(|t| self.log_alpha * t)
                .collect::<Vec<_>>(),
        );
        let grad = -mean(&target);
        self.steps.alpha += 1;
        let mut p = [self.log_alpha];
        AdamStep::new(config.lr, self.steps.alpha).apply(
            &mut p,
            &[grad],
            &mut self.log_alpha_moments,
        );
        self.log_alpha = p[0];
        (loss, entropy)
    }

    /// J(Q) = ½ Σ_i E[(Q_i(s, a) − y)²], y = r + γ (1 − terminated)
    /// (min_i Q'_i(s', a') − α log π(a'|s')).
    fn update_critics(
        &mut self,
        batch: &TransitionBatch,
        eps_next: &[f32],
        config: &SacConfig,
    ) -> (f32, f32) {
        let n = batch.rewards.len();
        let (od, ad) = (self.obs_dim, self.actor.act_dim());
        let alpha = self.alpha() as f32;
        let gamma = config.gamma as f32;
        let next = self.actor.sample(&batch.next_obs, n, eps_next);
        let xn = concat(&batch.next_obs, od, &next.action, ad);
        let [t1, t2] = self
            .targets
            .each_ref()
            .map(|t| t.forward(&xn, n).output().to_vec());
        let y: Vec<f32> = (0..n)
            .map(|i| {
                // min_pair keeps Q1' unless Q2' is strictly lower (burn's rule).
                let q = if t2[i] < t1[i] { t2[i] } else { t1[i] };
                let soft = q - next.log_prob[i] * alpha;
                batch.rewards[i] + (1.0 - batch.terminated[i]) * (soft * gamma)
            })
            .collect();
        let x = concat(&batch.obs, od, &batch.actions, ad);
        let tapes = self.critics.each_ref().map(|q| q.forward(&x, n));
        let q_mean = mean(tapes[0].output());
        let mut loss = 0.0f32;
        let step = AdamStep::new(config.lr, self.steps.critic + 1);
        for (q, tape) in self.critics.iter_mut().zip(&tapes) {
            let diff: Vec<f32> = tape.output().iter().zip(&y).map(|(a, b)| a - b).collect();
            loss += mean(&diff.iter().map(|d| d * d).collect::<Vec<_>>());
            // ∂(½ mean d²)/∂Q = d / n.
            let dq: Vec<f32> = diff.iter().map(|d| d / n as f32).collect();
            q.zero_grad();
            q.backward(tape, &dq, true, false);
            q.adam(&step);
        }
        self.steps.critic += 1;
        (loss * 0.5, q_mean)
    }

    /// J(π) = E[α log π(ã|s) − min_i Q_i(s, ã)], through the updated critics.
    fn update_actor(&mut self, batch: &TransitionBatch, pi: &Sample, config: &SacConfig) -> f32 {
        let n = batch.rewards.len();
        let (od, ad) = (self.obs_dim, self.actor.act_dim());
        let alpha = self.alpha() as f32;
        let x = concat(&batch.obs, od, &pi.action, ad);
        let tapes = self.critics.each_ref().map(|q| q.forward(&x, n));
        let (q1, q2) = (tapes[0].output(), tapes[1].output());
        let q_min: Vec<f32> = (0..n)
            .map(|i| if q2[i] < q1[i] { q2[i] } else { q1[i] })
            .collect();
        let loss = mean(
            &(0..n)
                .map(|i| pi.log_prob[i] * alpha - q_min[i])
                .collect::<Vec<_>>(),
        );
        // ∂J/∂min Q = −1/n, routed to the critic min_pair picked.
        let g = -1.0 / n as f32;
        let d1: Vec<f32> = (0..n)
            .map(|i| if q2[i] < q1[i] { 0.0 } else { g })
            .collect();
        let d2: Vec<f32> = (0..n)
            .map(|i| if q2[i] < q1[i] { g } else { 0.0 })
            .collect();
        // Input gradients only: the critics' parameters are not touched.
        let [c1, c2] = &mut self.critics;
        let dx1 = c1.backward(&tapes[0], &d1, false, true).unwrap_or_default();
        let dx2 = c2.backward(&tapes[1], &d2, false, true).unwrap_or_default();
        let width = od + ad;
        let d_action: Vec<f32> = (0..n * ad)
            .map(|k| {
                let at = (k / ad) * width + od + k % ad;
                dx1[at] + dx2[at]
            })
            .collect();
        let d_log_prob = vec![alpha / n as f32; n];
        self.actor.zero_grad();
        self.actor.backward(pi, &d_action, &d_log_prob);
        self.steps.actor += 1;
        self.actor.adam(&AdamStep::new(config.lr, self.steps.actor));
        loss
    }
}
