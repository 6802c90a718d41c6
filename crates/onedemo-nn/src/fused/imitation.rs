//! One joint step of E and π(s, z) (Alg. 1 lines 5–10) on plain buffers:
//! the fused counterpart of [`crate::imitation::ImitationLearner::step`]
//! for the default networks (Gaussian-factor encoder, `concat` policy, ReLU),
//! with the same loss, the same reparameterised z and the same Adam.
//!
//! Backward of the Euclidean BC loss L = (1/R) Σ_r Σ_j (tanh u_rj − a_rj)²
//! with u = π's last layer on [s_r, z_{i(r)}]:
//! ∂L/∂u = 2 (â − a) (1 − â²) / R; π's backward gives ∂L/∂[s, z]; ∂L/∂z_i
//! sums the rows of trajectory i; z = μ + √σ² ⊙ ε gives ∂L/∂μ = ∂L/∂z and
//! ∂L/∂σ² = ∂L/∂z ⊙ ε / (2√σ²), which [`FusedEncoder::backward`] takes on.

use super::adam::AdamStep;
use super::encoder::{EncoderPass, FusedEncoder, FusedEncoderError};
use super::stack::{Stack, Tape};
use crate::context_policy::{Conditioning, ContextPolicy};
use crate::convert::{EncoderReads, PaddedBuffers, PaddedSteps, pad_buffers, tensor2, tensor3};
use crate::encoder::GaussianEncoder;
use crate::imitation::{BatchError, ImitationBatch, ImitationConfig, batch_trajectories};
use burn::prelude::Device;
use onedemo_core::buffer::{StepBatch, TrajectoryBuffer};
use onedemo_core::seed::Rng;

// The burn-side view of a fused batch lives here, beside the layout it
// reads, so that `imitation.rs` (the reference) does not import the fused
// engine that is checked against it.
impl ImitationBatch {
    /// The tensors of a batch built as plain buffers (the same rows).
    pub fn from_fused(batch: &FusedImitationBatch, device: &Device) -> Self {
        let p = &batch.trajectories;
        let rows = p.batch * batch.rows_per_trajectory.max(1);
        let ad = batch.actions.len() / rows.max(1);
        Self {
            trajectories: PaddedSteps {
                steps: tensor3(&p.steps, [p.batch, p.t_max, p.width], device),
                mask: tensor2(&p.mask, p.batch, p.t_max, device),
                last_obs: tensor2(&p.last_obs, p.batch, p.obs_dim, device),
            },
            obs: tensor2(&batch.obs, rows, p.obs_dim, device),
            actions: tensor2(&batch.actions, rows, ad, device),
            rows_per_trajectory: batch.rows_per_trajectory.max(1),
        }
    }
}

/// A minibatch as plain buffers: the layout of
/// [`crate::imitation::ImitationBatch`].
#[derive(Debug, Clone, PartialEq)]
pub struct FusedImitationBatch {
    /// The trajectories τ_i, padded.
    pub trajectories: PaddedBuffers,
    /// `[n · rows_per_trajectory, obs_dim]`.
    pub obs: Vec<f32>,
    /// `[n · rows_per_trajectory, act_dim]`, the trajectories' own actions.
    pub actions: Vec<f32>,
    /// Pairs per trajectory.
    pub rows_per_trajectory: usize,
}

impl FusedImitationBatch {
    /// [`crate::imitation::ImitationBatch::from_buffer`] as buffers.
    pub fn from_buffer(
        buffer: &TrajectoryBuffer,
        steps: &StepBatch,
        rows_per_trajectory: usize,
        reads: EncoderReads,
    ) -> Result<Self, BatchError> {
        let (trajs, per) = batch_trajectories(buffer, steps, rows_per_trajectory)?;
        Ok(Self {
            trajectories: pad_buffers(&trajs, reads),
            obs: steps.obs.clone(),
            actions: steps.actions.clone(),
            rows_per_trajectory: per,
        })
    }
}

/// E and π as plain buffers, each with its own Adam (burn's arithmetic).
#[derive(Debug, Clone)]
pub struct FusedImitation {
    /// E.
    pub encoder: FusedEncoder,
    /// π's MLP on [s, z]; the action is tanh of its output.
    pub policy: Stack,
    config: ImitationConfig,
    /// Adam steps taken (both optimizers step together).
    steps: u64,
    rng: Rng,
    // Buffers kept between steps.
    pass: EncoderPass,
    tape: Tape,
    input: Vec<f32>,
    noise: Vec<f32>,
    grad: Vec<f32>,
    scratch: Vec<f32>,
}

/// Both optimizers' state, for checkpoints (`imitation_fused.json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FusedImitationState {
    /// Adam steps taken.
    pub steps: u64,
    /// E's moments, per tensor in burn's order.
    pub encoder: Vec<super::adam::Moments>,
    /// π's moments, per tensor in burn's order.
    pub policy: Vec<super::adam::Moments>,
}

/// Why a fused imitation step could not be built or taken.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FusedImitationError {
    /// The encoder part.
    #[error(transparent)]
    Encoder(#[from] FusedEncoderError),
    /// π uses a conditioning the fused engine does not implement.
    #[error("the fused imitation step implements `concat` conditioning only, not {0:?}")]
    Conditioning(Conditioning),
    /// π's parameters, or a batch that does not fit the networks.
    #[error("{0}")]
    Shape(String),
}

impl FusedImitation {
    /// The same networks as a burn encoder and policy (their current
    /// parameters; Adam starts from zero moments at step `steps_done`, as
    /// burn's state cannot be read). z's noise comes from `rng`, drawn in
    /// the order [`crate::imitation::ImitationLearner`] draws it.
    pub fn from_burn(
        encoder: &GaussianEncoder,
        policy: &ContextPolicy,
        config: ImitationConfig,
        rng: Rng,
    ) -> Result<Self, FusedImitationError> {
        if policy.conditioning() != Conditioning::Concat {
            return Err(FusedImitationError::Conditioning(policy.conditioning()));
        }
        let encoder = FusedEncoder::from_burn(encoder)?;
        let policy = Stack::from_parameters(&crate::convert::parameters(policy), false)
            .map_err(|e| FusedImitationError::Shape(e.to_string()))?;
        Ok(Self {
            encoder,
            policy,
            config,
            steps: 0,
            rng,
            pass: EncoderPass::default(),
            tape: Tape::default(),
            input: Vec::new(),
            noise: Vec::new(),
            grad: Vec::new(),
            scratch: Vec::new(),
        })
    }

    /// The noise stream's state.
    pub fn rng(&self) -> &Rng {
        &self.rng
    }

    /// What a checkpoint needs beyond the parameters and the noise stream:
    /// both optimizers' moments and step count.
    pub fn state(&self) -> FusedImitationState {
        FusedImitationState {
            steps: self.steps,
            encoder: self.encoder.net.moments(),
            policy: self.policy.moments(),
        }
    }

    /// Restores [`FusedImitation::state`]; errors (nothing changed) when the
    /// moments do not fit these networks.
    pub fn restore(&mut self, state: FusedImitationState) -> Result<(), FusedImitationError> {
        let (mut enc, mut pol) = (self.encoder.net.clone(), self.policy.clone());
        enc.set_moments(state.encoder)
            .map_err(|e| FusedImitationError::Shape(format!("encoder optimizer: {e}")))?;
        pol.set_moments(state.policy)
            .map_err(|e| FusedImitationError::Shape(format!("policy optimizer: {e}")))?;
        self.encoder.net = enc;
        self.policy = pol;
        self.steps = state.steps;
        Ok(())
    }

    fn policy_input(&self) -> usize {
        self.policy.layers.first().map_or(0, |l| l.input)
    }

    /// One gradient step of both networks; returns the loss before it.
    pub fn step(&mut self, batch: &FusedImitationBatch) -> Result<f32, FusedImitationError> {
        let d = self.encoder.latent();
        let p = &batch.trajectories;
        let (n, per, od) = (p.batch, batch.rows_per_trajectory.max(1), p.obs_dim);
        let rows = n * per;
        let ad = self.policy.output();
        if self.policy_input() != od + d
            || batch.obs.len() != rows * od
            || batch.actions.len() != rows * ad
        {
            return Err(FusedImitationError::Shape(format!(
                "batch of {n} trajectories × {per} rows (obs {}, actions {}) does not fit \
                 π on {} inputs with {ad} actions and d = {d}",
                batch.obs.len(),
                batch.actions.len(),
                self.policy_input()
            )));
        }
        // E's posteriors, then z = μ + √σ² ε (ε row-major, as convert::normal_noise).
        self.encoder
            .forward_into(&p.steps, &p.mask, n, &mut self.pass)?;
        let post = &self.pass.posterior;
        self.noise.clear();
        if self.config.sample_z {
            let rng = &mut self.rng;
            self.noise
                .extend((0..n * d).map(|_| onedemo_core::seed::standard_normal(rng) as f32));
        } else {
            self.noise.resize(n * d, 0.0);
        }
        // π's input rows [s_r, z_{r / per}].
        self.input.clear();
        for r in 0..rows {
            let i = r / per;
            self.input
                .extend_from_slice(&batch.obs[r * od..(r + 1) * od]);
            for j in 0..d {
                let k = i * d + j;
                self.input
                    .push(post.mean[k] + post.var[k].sqrt() * self.noise[k]);
            }
        }
        self.policy.forward_into(&self.input, rows, &mut self.tape);
        // L and ∂L/∂u through the tanh.
        let scale = 1.0 / rows as f32;
        let mut loss = 0.0f32;
        self.grad.clear();
        for (u, a) in self.tape.output().iter().zip(&batch.actions) {
            let pred = u.tanh();
            let e = pred - a;
            loss += e * e;
            self.grad.push(2.0 * e * scale * (1.0 - pred * pred));
        }
        loss *= scale;
        self.policy.zero_grad();
        self.policy
            .backward_into(&self.tape, &mut self.grad, true, true, &mut self.scratch);
        // ∂L/∂z_i: the z columns of trajectory i's rows; then μ and σ².
        let width = od + d;
        let (mut d_mean, mut d_var) = (vec![0.0f32; n * d], vec![0.0f32; n * d]);
        for r in 0..rows {
            let i = r / per;
            for j in 0..d {
                d_mean[i * d + j] += self.grad[r * width + od + j];
            }
        }
        for k in 0..n * d {
            d_var[k] = d_mean[k] * self.noise[k] * 0.5 / post.var[k].sqrt();
        }
        self.encoder.zero_grad();
        self.encoder.backward(&self.pass, &d_mean, &d_var)?;
        self.steps += 1;
        self.policy
            .adam(&AdamStep::new(self.config.lr_policy, self.steps));
        self.encoder
            .adam(&AdamStep::new(self.config.lr_encoder, self.steps));
        Ok(loss)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::context_policy::ContextPolicyConfig;
    use crate::encoder::GaussianEncoderConfig;
    use crate::imitation::{ImitationBatch, ImitationLearner};
    use onedemo_core::prelude::*;

    /// E (obs 3, act 2, d = 4, hidden 8) and π on it, from `seed`: the
    /// networks the fused step's tests and `crate::imitator`'s share.
    pub(crate) fn networks(
        seed: u64,
        device: &Device,
    ) -> (
        crate::encoder::GaussianEncoder,
        crate::context_policy::ContextPolicy,
    ) {
        let mut init = Seeds::new(seed).rng("init");
        let enc = crate::init::seeded(
            GaussianEncoderConfig::new(3, 2)
                .with_latent(4)
                .with_hidden(8)
                .init(device),
            &mut init,
        );
        let pol = crate::init::seeded(
            ContextPolicyConfig::new(3, 4, 2)
                .with_hidden(8)
                .init(device),
            &mut init,
        );
        (enc, pol)
    }

    /// Six short trajectories (obs 3, act 2) of varied lengths: the fixture
    /// the fused step's tests and `crate::imitator`'s share.
    pub(crate) fn buffer() -> TrajectoryBuffer {
        let mut b = TrajectoryBuffer::new(100);
        for i in 0..6usize {
            let len = 5 + i % 3;
            let f = |k: usize, s: f32| ((k * 31 + i * 17) % 29) as f32 / 14.5 - 1.0 + s;
            b.push(
                Trajectory::new(TrajectoryParts {
                    obs_dim: 3,
                    act_dim: 2,
                    observations: (0..(len + 1) * 3).map(|k| f(k, 0.0)).collect(),
                    actions: (0..len * 2).map(|k| 0.9 * f(k, 0.1).tanh()).collect(),
                    rewards: vec![0.0; len],
                    terminated: false,
                    truncated: true,
                    task: Task::Empty,
                })
                .expect("trajectory"),
            )
            .expect("push");
        }
        b
    }

    #[test]
    fn steps_match_the_burn_learner() {
        for sample_z in [true, false] {
            let device = Device::flex().autodiff();
            let (enc, pol) = networks(5, &device);
            let config = ImitationConfig::new().with_sample_z(sample_z);
            let mut fused =
                FusedImitation::from_burn(&enc, &pol, config.clone(), Seeds::new(9).rng("z"))
                    .expect("default networks");
            let mut learner = ImitationLearner::new(enc, pol, config, Seeds::new(9).rng("z"));
            let buf = buffer();
            let mut rng = Seeds::new(1).rng("minibatch");
            for step in 0..5 {
                // 4 trajectories, 2 rows each (repeated ids).
                let ids = buf.sample_ids(4, &mut rng).expect("ids");
                let ids: Vec<_> = ids.iter().flat_map(|i| [*i, *i]).collect();
                let steps = buf.sample_steps(&ids, &mut rng).expect("steps");
                let burn_batch =
                    ImitationBatch::from_buffer(&buf, &steps, 2, EncoderReads::ALL, &device)
                        .expect("batch");
                let fused_batch =
                    FusedImitationBatch::from_buffer(&buf, &steps, 2, EncoderReads::ALL)
                        .expect("batch");
                let want = learner.step(&burn_batch);
                let got = fused.step(&fused_batch).expect("fits");
                assert!(
                    (got - want).abs() <= 1e-5 * want.abs().max(1.0),
                    "sample_z {sample_z}, step {step}: loss {got} vs {want}"
                );
            }
            let burn_params: Vec<Vec<f32>> = crate::convert::parameters(learner.encoder.net())
                .into_iter()
                .chain(crate::convert::parameters(&learner.policy))
                .map(|(_, v)| v)
                .collect();
            let fused_params: Vec<Vec<f32>> = fused
                .encoder
                .net
                .parameter_values()
                .into_iter()
                .chain(fused.policy.parameter_values())
                .collect();
            assert_eq!(burn_params.len(), fused_params.len());
            for (n, (f, b)) in fused_params.iter().zip(&burn_params).enumerate() {
                for (x, y) in f.iter().zip(b) {
                    assert!(
                        (x - y).abs() <= 1e-5,
                        "sample_z {sample_z}, tensor {n}: fused {x} vs burn {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_restored_state_continues_exactly() {
        let device = Device::flex();
        let enc = GaussianEncoderConfig::new(3, 2)
            .with_latent(4)
            .init(&device);
        let pol = ContextPolicyConfig::new(3, 4, 2).init(&device);
        let mut a =
            FusedImitation::from_burn(&enc, &pol, ImitationConfig::new(), Seeds::new(0).rng("z"))
                .expect("builds");
        let buf = buffer();
        let mut rng = Seeds::new(1).rng("minibatch");
        let mut batch = || {
            let ids = buf.sample_ids(3, &mut rng).expect("ids");
            let steps = buf.sample_steps(&ids, &mut rng).expect("steps");
            FusedImitationBatch::from_buffer(&buf, &steps, 1, EncoderReads::ALL).expect("batch")
        };
        let (b1, b2, b3) = (batch(), batch(), batch());
        a.step(&b1).expect("fits");
        // A copy rebuilt from a's parameters, noise stream and state.
        let enc_b = crate::convert::with_parameters(enc, &a.encoder.net.parameter_values())
            .expect("same shapes");
        let pol_b =
            crate::convert::with_parameters(pol, &a.policy.parameter_values()).expect("same");
        let mut b =
            FusedImitation::from_burn(&enc_b, &pol_b, ImitationConfig::new(), a.rng().clone())
                .expect("builds");
        b.restore(a.state()).expect("fits");
        for batch in [&b2, &b3] {
            assert_eq!(a.step(batch).expect("fits"), b.step(batch).expect("fits"));
        }
        assert_eq!(a.state(), b.state());
        // Moments of other networks are refused, nothing changed.
        let mut wrong = a.state();
        wrong.policy.pop();
        assert!(b.restore(wrong).is_err());
        assert_eq!(a.state(), b.state());
    }

    #[test]
    fn unsupported_networks_and_misfit_batches_are_errors() {
        let device = Device::flex();
        let enc = GaussianEncoderConfig::new(3, 2)
            .with_latent(4)
            .init(&device);
        let cbn = ContextPolicyConfig::new(3, 4, 2)
            .with_conditioning(Conditioning::Cbn)
            .init(&device);
        assert!(matches!(
            FusedImitation::from_burn(&enc, &cbn, ImitationConfig::new(), Seeds::new(0).rng("z")),
            Err(FusedImitationError::Conditioning(Conditioning::Cbn))
        ));
        // π built for d = 5 against an encoder with d = 4.
        let pol = ContextPolicyConfig::new(3, 5, 2).init(&device);
        let mut f =
            FusedImitation::from_burn(&enc, &pol, ImitationConfig::new(), Seeds::new(0).rng("z"))
                .expect("builds");
        let buf = buffer();
        let mut rng = Seeds::new(1).rng("minibatch");
        let ids = buf.sample_ids(3, &mut rng).expect("ids");
        let steps = buf.sample_steps(&ids, &mut rng).expect("steps");
        let batch =
            FusedImitationBatch::from_buffer(&buf, &steps, 1, EncoderReads::ALL).expect("batch");
        assert!(matches!(f.step(&batch), Err(FusedImitationError::Shape(_))));
    }
}
