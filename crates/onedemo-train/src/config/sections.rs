//! The sections of a run's config that belong to no lower crate: the
//! encoder E, the context policy π, the imitation step, the evaluation
//! protocol and the baselines — each with its defaults (Table 1) and its own
//! range checks. Checks that span sections are [`super::TrainConfig::validate`]'s.

use super::ConfigError;
use onedemo_core::evaluation::EvalSettings;
use onedemo_sac::config::{MAX_LAYERS, MAX_WIDTH};
use serde::{Deserialize, Serialize};

/// Which encoder E is (`encoder.kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EncoderKind {
    /// The paper's product of per-step Gaussian factors (Eqs. 3–5).
    #[default]
    Gaussian,
    /// Fig. 3's baseline "MLP + last-obs encoding": z = h = MLP(s_T), a point
    /// (σ² = the encoder's floor 1e-6 wherever a posterior is read). Its
    /// diversity is Euclidean on h: `loop.reward = { kind = "euclidean" }`
    /// (Eq. 9) or kNN with `distance = "euclidean"`; KL rewards are refused.
    LastObs,
    /// Fig. 3's One-Shot Imitation (Duan et al. 2017): z = h = Linear(GRU
    /// state after the whole (s, a) sequence), a point like `last_obs` (the
    /// same rewards only). `encoder.hidden` is the GRU's state size.
    Gru,
    /// Fig. 7's VAE encoder (App. Q4): q(z | τ) = N(μ, σ²) from a masked mean
    /// of per-step features (2 layers of `encoder.hidden`), the imitation loss
    /// plus `encoder.vae_beta` · KL(q ‖ N(0, I)).
    Vae,
}

impl EncoderKind {
    /// Its config name (`encoder.kind`).
    pub fn name(self) -> &'static str {
        match self {
            EncoderKind::Gaussian => "gaussian",
            EncoderKind::LastObs => "last_obs",
            EncoderKind::Gru => "gru",
            EncoderKind::Vae => "vae",
        }
    }
}

/// The encoder (docs/algorithm.md: 3 × 32 ReLU, d = 16).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EncoderConfig {
    /// Gaussian factors (the paper) or the last-obs baseline.
    pub kind: EncoderKind,
    /// Latent size d.
    pub latent: usize,
    /// Hidden width of f_φ.
    pub hidden: usize,
    /// Hidden layers of f_φ.
    pub layers: usize,
    /// Multiply in an N(0, I) prior factor (off, as in the paper; Gaussian only).
    pub prior: bool,
    /// β of the VAE encoder's KL term (`kind = "vae"`).
    pub vae_beta: f64,
    /// Encode only each trajectory's (and demo's) last k steps (paper Q8,
    /// Fig. 10); absent: every step.
    pub last_k: Option<usize>,
    /// E reads each step's action as well as its state (the paper's
    /// f_φ(s_k, a_k), Eq. 3); `false`: states only, the actions read as 0
    /// (issue 31: an explorer's noisy actions make an expert's clean ones
    /// unlike anything in B).
    pub actions: bool,
}

// Table 1's values are declared once, in onedemo-nn's network configs
// (their `#[config(default)]`s); the run's sections read them from there.
impl Default for EncoderConfig {
    fn default() -> Self {
        let gaussian = onedemo_nn::encoder::GaussianEncoderConfig::new(1, 1);
        Self {
            kind: EncoderKind::Gaussian,
            latent: gaussian.latent,
            hidden: gaussian.hidden,
            layers: gaussian.layers,
            prior: gaussian.prior,
            vae_beta: onedemo_nn::vae_encoder::VaeEncoderConfig::new(1).beta,
            last_k: None,
            actions: true,
        }
    }
}

impl EncoderConfig {
    /// What E reads of each trajectory, in training and at evaluation alike.
    pub fn reads(&self) -> onedemo_nn::convert::EncoderReads {
        onedemo_nn::convert::EncoderReads {
            last_k: self.last_k,
            actions: self.actions,
        }
    }

    /// Its sizes, β and `last_k` in range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        in_range("encoder.latent", self.latent, 1 << 12)?;
        in_range("encoder.hidden", self.hidden, MAX_WIDTH)?;
        in_range("encoder.layers", self.layers, MAX_LAYERS)?;
        if !(self.vae_beta.is_finite() && self.vae_beta >= 0.0) {
            return Err(ConfigError::Invalid(format!(
                "encoder.vae_beta = {} must be ≥ 0",
                self.vae_beta
            )));
        }
        if self.last_k == Some(0) {
            return Err(ConfigError::Invalid(
                "encoder.last_k = 0: encode at least 1 step (or leave it out)".into(),
            ));
        }
        Ok(())
    }
}

/// How z enters π (paper App. Q7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConditioningMode {
    /// [s, z] into one MLP.
    #[default]
    Concat,
    /// Separate embeddings of s and z.
    Net,
    /// FiLM / conditional batch norm.
    Cbn,
}

/// π(s, z) (docs/algorithm.md: 3 × 32 ReLU); the BC and no-encoder baselines use
/// the same trunk without z.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PolicyConfig {
    /// Hidden width.
    pub hidden: usize,
    /// Hidden layers.
    pub layers: usize,
    /// How z is used.
    pub conditioning: ConditioningMode,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        let policy = onedemo_nn::context_policy::ContextPolicyConfig::new(1, 1, 1);
        Self {
            hidden: policy.hidden,
            layers: policy.layers,
            conditioning: policy.conditioning.into(),
        }
    }
}

impl From<onedemo_nn::context_policy::Conditioning> for ConditioningMode {
    fn from(c: onedemo_nn::context_policy::Conditioning) -> Self {
        use onedemo_nn::context_policy::Conditioning;
        match c {
            Conditioning::Concat => ConditioningMode::Concat,
            Conditioning::Net => ConditioningMode::Net,
            Conditioning::Cbn => ConditioningMode::Cbn,
        }
    }
}

impl PolicyConfig {
    /// Its sizes in range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        in_range("policy.hidden", self.hidden, MAX_WIDTH)?;
        in_range("policy.layers", self.layers, MAX_LAYERS)
    }
}

/// The imitation step's optimisers (docs/algorithm.md: α = β = 1e-3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImitationSettings {
    /// α, the policy's learning rate.
    pub lr_policy: f64,
    /// β, the encoder's learning rate.
    pub lr_encoder: f64,
    /// Train with z sampled from the posterior (else its mean).
    pub sample_z: bool,
    /// How π(s, z) and E learn from B.
    pub learner: ImitationLearnerKind,
    /// Which implementation runs the BC step (the same function).
    pub engine: ImitationEngine,
}

impl Default for ImitationSettings {
    fn default() -> Self {
        let step = onedemo_nn::imitation::ImitationConfig::new();
        Self {
            lr_policy: step.lr_policy,
            lr_encoder: step.lr_encoder,
            sample_z: step.sample_z,
            learner: ImitationLearnerKind::Bc,
            engine: ImitationEngine::Auto,
        }
    }
}

impl ImitationSettings {
    /// Its learning rates positive and finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        learning_rate("imitation.lr_policy", self.lr_policy)?;
        learning_rate("imitation.lr_encoder", self.lr_encoder)
    }
}

/// The implementation of the joint E + π(s, z) BC step. Both compute the
/// same loss from the same weights, batch and noise with the same Adam; they
/// differ in f32 summation order only (`onedemo_nn::fused::imitation`'s test
/// bounds the difference to 1e-5 after 5 steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImitationEngine {
    /// `fused` where the fused engine implements the configured networks
    /// (the Gaussian-factor encoder, `concat` conditioning, BC without the
    /// DIAYN term), else `burn` ([`TrainConfig::imitation_engine`]): the
    /// default since issue 24 (docs/results.md §12).
    #[default]
    Auto,
    /// burn modules, autodiff and optimizers: the reference (every result in
    /// docs/results.md before issue 24).
    Burn,
    /// Hand-written backward passes on plain buffers (`onedemo_nn::fused`),
    /// ~2.5× burn's steps per second (docs/benchmarks.md). The default
    /// networks only: the Gaussian-factor encoder with ReLU and π with
    /// `concat` conditioning, learning by BC without the DIAYN term.
    Fused,
}

/// How the context policy and E learn from B (paper Q3, Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImitationLearnerKind {
    /// Behavioural cloning, E and π(s, z) jointly (Alg. 1 lines 5–10).
    #[default]
    Bc,
    /// GAIL: π(s, z) by SAC on a z-conditioned discriminator's reward, E
    /// through the discriminator only (`crate::gail`, `[gail]`).
    Gail,
}

/// With several demonstrations per episode (paper Q5), how they combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MultiDemo {
    /// z = the mean of the demos' z_i (the paper's Fig. 8).
    #[default]
    Context,
    /// a = the mean of π(s, z_i).
    Action,
}

/// The evaluation protocol's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluationConfig {
    /// Evaluation seed = demo seed + this (distinct from every demo seed).
    pub seed_offset: u64,
    /// Demonstrations per episode (1: one-shot).
    pub demos: usize,
    /// How several demos combine.
    pub combine: MultiDemo,
    /// At each evaluation, a film strip of the explorer's latest
    /// trajectories in B (replayed from their reset seeds and actions) as
    /// `explorer/iteration_NNNNNN.png` (issue 30): what the buffer is filled
    /// with. Off by default (it renders 3 episodes per evaluation).
    pub video: bool,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        let core = EvalSettings::default();
        Self {
            seed_offset: core.seed_offset,
            demos: core.demos,
            combine: MultiDemo::Context,
            video: false,
        }
    }
}

impl EvaluationConfig {
    /// At least one demo per episode.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.demos == 0 {
            return Err(ConfigError::Invalid("eval.demos must be ≥ 1".into()));
        }
        Ok(())
    }

    /// Core's view of the protocol.
    pub fn settings(&self) -> EvalSettings {
        EvalSettings {
            seed_offset: self.seed_offset,
            demos: self.demos,
        }
    }
}

/// The baselines of docs/evaluation.md.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BaselineConfig {
    /// Full-batch gradient steps of each BC (1 demo) model on its demo.
    pub bc_steps: usize,
    /// BC's learning rate (as π's).
    pub bc_lr: f64,
    /// Env steps of each SAC of the RL baseline line (a manifest setting
    /// with `kind = "rl"`, paper Fig. 3: one SAC per task of the demos, on
    /// the true reward). Absent: One-Demo's own budget, iterations ×
    /// loop.trajectories_per_iteration × T, per task.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rl_steps: Option<usize>,
}

impl Default for BaselineConfig {
    fn default() -> Self {
        Self {
            bc_steps: 1_000,
            bc_lr: 1e-3,
            rl_steps: None,
        }
    }
}

impl BaselineConfig {
    /// BC's steps and rate, the RL line's budget in range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        in_range("baselines.bc_steps", self.bc_steps, 1 << 30)?;
        learning_rate("baselines.bc_lr", self.bc_lr)?;
        if self.rl_steps == Some(0) {
            return Err(ConfigError::Invalid(
                "baselines.rl_steps must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

/// `name = v` must be in 1..=max.
fn in_range(name: &str, v: usize, max: usize) -> Result<(), ConfigError> {
    if (1..=max).contains(&v) {
        Ok(())
    } else {
        Err(ConfigError::Invalid(format!(
            "{name} = {v} must be in 1..={max}"
        )))
    }
}

/// A learning rate must be positive and finite.
fn learning_rate(name: &str, lr: f64) -> Result<(), ConfigError> {
    if lr.is_finite() && lr > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::Invalid(format!(
            "{name} must be a positive finite number"
        )))
    }
}
