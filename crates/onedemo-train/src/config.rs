//! One serde tree for a whole run. Every default is the paper's Table 1 or
//! the decisions table of `docs/algorithm.md`; `configs/<env>.toml` holds
//! each task's departures from them. Unknown keys are errors (a typo must not
//! silently run the defaults).

use onedemo_core::algorithm::LoopConfig;
use onedemo_core::demo::{DemoError, Demonstration, load_demo_dir};
use onedemo_core::env::{Backend, EnvSpec};
use onedemo_core::evaluation::EvalSettings;
use onedemo_sac::SacConfig;
use onedemo_sac::conditioned::{GoalConfig, LatentConfig};
use onedemo_sac::curious::IcmSettings;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A whole run: env, seed, schedule and every component's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Env id (`onedemo envs`).
    pub env: String,
    /// The simulator (`rapier`, `mujoco`, …); absent: the env's default
    /// (rapier for the point tasks, MuJoCo for the paper's MuJoCo tasks).
    pub backend: Option<Backend>,
    /// The master seed: every random stream of the run derives from it.
    pub seed: u64,
    /// Outer iterations of Algorithm 1.
    pub iterations: usize,
    /// Evaluate (docs/evaluation.md) every this many iterations (and after the last).
    pub eval_every: usize,
    /// Write a checkpoint every this many iterations (and after the last).
    pub checkpoint_every: usize,
    /// The demo set (a directory); default: the env's set built into the
    /// binary (`assets/demos/<env>` of the repository).
    pub demos: Option<PathBuf>,
    /// Who collects the trajectories of B.
    pub explorer: ExplorerKind,
    /// What the agents trained on B (ρ, E, π and the baselines on B)
    /// observe; the references always see the whole observation.
    pub observation: ObservationKind,
    /// How those agents' observations are scaled.
    pub observation_scaling: ObservationScaling,
    /// Append the time fraction t/T to the explorer's input (π and E never
    /// see it): makes a whole-trajectory reward Markov (docs/algorithm.md).
    pub time_fraction: bool,
    /// The goal-conditioned explorer's settings (`explorer = "goal_sac"`).
    pub goal: GoalConfig,
    /// The latent-conditioned explorer's settings (`explorer = "latent_sac"`).
    pub latent: LatentConfig,
    /// The curious explorer's settings (`explorer = "icm_sac"`).
    pub icm: IcmSettings,
    /// Algorithm 1's schedule and the diversity reward (core's `LoopConfig`).
    #[serde(rename = "loop")]
    pub algorithm: LoopConfig,
    /// The explorer ρ (Table 1).
    pub sac: SacConfig,
    /// The encoder E (Eqs. 3–5).
    pub encoder: EncoderConfig,
    /// The context policy π(s, z).
    pub policy: PolicyConfig,
    /// The imitation learner (BC or GAIL) and its step's learning rates.
    pub imitation: ImitationSettings,
    /// GAIL's settings (`imitation.learner = "gail"`, paper Fig. 6).
    pub gail: crate::gail::GailSettings,
    /// The evaluation protocol.
    pub eval: EvaluationConfig,
    /// The baselines evaluated with One-Demo.
    pub baselines: BaselineConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            env: "point-multi-goal".into(),
            backend: None,
            seed: 0,
            iterations: 40,
            eval_every: 5,
            checkpoint_every: 5,
            demos: None,
            explorer: ExplorerKind::Sac,
            observation: ObservationKind::Full,
            observation_scaling: ObservationScaling::Raw,
            time_fraction: false,
            goal: GoalConfig::default(),
            latent: LatentConfig::default(),
            icm: IcmSettings::default(),
            algorithm: LoopConfig::default(),
            sac: SacConfig::default(),
            encoder: EncoderConfig::default(),
            policy: PolicyConfig::default(),
            imitation: ImitationSettings::default(),
            gail: crate::gail::GailSettings::default(),
            eval: EvaluationConfig::default(),
            baselines: BaselineConfig::default(),
        }
    }
}

pub use crate::explorers::ExplorerKind;
pub use crate::observation::{ObservationKind, ObservationScaling};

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
}

impl Default for EncoderConfig {
    fn default() -> Self {
        Self {
            kind: EncoderKind::Gaussian,
            latent: 16,
            hidden: 32,
            layers: 3,
            prior: false,
            vae_beta: 0.01,
            last_k: None,
        }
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
        Self {
            hidden: 32,
            layers: 3,
            conditioning: ConditioningMode::Concat,
        }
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
        Self {
            lr_policy: 1e-3,
            lr_encoder: 1e-3,
            sample_z: true,
            learner: ImitationLearnerKind::Bc,
            engine: ImitationEngine::Auto,
        }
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
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        let core = EvalSettings::default();
        Self {
            seed_offset: core.seed_offset,
            demos: core.demos,
            combine: MultiDemo::Context,
        }
    }
}

impl EvaluationConfig {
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

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("config {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Malformed TOML, an unknown key or a value of the wrong type.
    #[error("config {origin}: {message}")]
    Parse {
        /// The file, or `--set`.
        origin: String,
        /// The parser's message (it names the key).
        message: String,
    },
    /// A `--set` argument is not `key.path=value`.
    #[error("override `{0}`: expected key.path=value (e.g. sac.gamma=0.99)")]
    Override(String),
    /// A value out of its range.
    #[error("config: {0}")]
    Invalid(String),
}

impl From<crate::explorers::ExplorerError> for ConfigError {
    fn from(e: crate::explorers::ExplorerError) -> Self {
        match e {
            crate::explorers::ExplorerError::Invalid(what) => ConfigError::Invalid(what),
            other => ConfigError::Invalid(other.to_string()),
        }
    }
}

impl TrainConfig {
    /// The setting a non-Gaussian encoder kind cannot be combined with, if any.
    fn encoder_clash(&self) -> Option<&'static str> {
        use onedemo_core::reward::DiversityReward;
        let e = &self.encoder;
        let prefix = matches!(self.algorithm.reward, DiversityReward::PrefixKl { .. });
        match e.kind {
            EncoderKind::Gaussian => None,
            EncoderKind::Vae if e.prior => {
                Some("encoder.prior (its KL term to N(0, I) is the prior)")
            }
            EncoderKind::Vae if prefix => Some("loop.reward = prefix_kl (it encodes no prefixes)"),
            EncoderKind::Vae => None,
            // The point encoders (last_obs, gru).
            _ if e.last_k.is_some() => Some(
                "encoder.last_k (a point encoder: only the Gaussian encoder's factors can be cut to the last k)",
            ),
            _ if e.prior => Some("encoder.prior (it has no factors to multiply)"),
            _ if prefix => Some("loop.reward = prefix_kl (it encodes no prefixes)"),
            _ if !matches!(
                self.algorithm.reward,
                DiversityReward::Euclidean
                    | DiversityReward::Knn {
                        distance: onedemo_core::knn::KnnDistance::Euclidean,
                        ..
                    }
            ) =>
            {
                Some(
                    "a KL reward (a point's KL is ‖Δh‖²/σ²): use loop.reward = \
                     { kind = \"euclidean\" } or kNN with distance = \"euclidean\"",
                )
            }
            _ if self.explorer == ExplorerKind::LatentSac => {
                Some("explorer = \"latent_sac\" (its reward is a Gaussian posterior's likelihood)")
            }
            _ => None,
        }
    }

    /// Parses TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text).map_err(|e| ConfigError::Parse {
            origin: origin.into(),
            message: e.message().to_string()
                + &span_hint(text, e.span())
                + moved_key_hint(e.message()),
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Reads and validates a TOML file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The resolved configuration as TOML (what a run directory records).
    pub fn to_toml(&self) -> String {
        // Every field is a plain value or table: serialisation cannot fail.
        toml::to_string(self).unwrap_or_else(|e| format!("# unserialisable config: {e}\n"))
    }

    /// Applies `key.path=value` overrides (TOML values; bare words are
    /// strings), then validates. Unknown keys are rejected.
    pub fn with_overrides(&self, overrides: &[String]) -> Result<Self, ConfigError> {
        if overrides.is_empty() {
            return Ok(self.clone());
        }
        let mut text = self.to_toml();
        let mut tree: toml::Table = toml::from_str(&text).map_err(|e| ConfigError::Parse {
            origin: "resolved config".into(),
            message: e.to_string(),
        })?;
        for item in overrides {
            let (key, raw) = item
                .split_once('=')
                .ok_or_else(|| ConfigError::Override(item.clone()))?;
            let path: Vec<&str> = key.trim().split('.').collect();
            if path.iter().any(|p| p.is_empty()) {
                return Err(ConfigError::Override(item.clone()));
            }
            let value = parse_value(raw.trim());
            let mut table = &mut tree;
            for part in &path[..path.len() - 1] {
                let entry = table
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                table = entry.as_table_mut().ok_or_else(|| ConfigError::Parse {
                    origin: format!("--set {item}"),
                    message: format!("`{part}` is not a table"),
                })?;
            }
            table.insert(path[path.len() - 1].to_string(), value);
        }
        text = toml::to_string(&tree).map_err(|e| ConfigError::Parse {
            origin: "--set".into(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, "--set")
    }

    /// What the explorer reads of this config (`crate::explorers`).
    pub fn explorer_settings(&self) -> crate::explorers::ExplorerSettings<'_> {
        crate::explorers::ExplorerSettings {
            kind: self.explorer,
            env: &self.env,
            time_fraction: self.time_fraction,
            observation_scaling: self.observation_scaling,
            algorithm: &self.algorithm,
            sac: &self.sac,
            goal: &self.goal,
            latent: &self.latent,
            latent_dim: self.encoder.latent,
            icm: &self.icm,
        }
    }

    /// The engine the BC step runs on: `imitation.engine`, with `auto`
    /// resolved (`fused` where it implements the configured networks).
    pub fn imitation_engine(&self) -> ImitationEngine {
        match self.imitation.engine {
            ImitationEngine::Auto if self.fused_imitation_needs().is_none() => {
                ImitationEngine::Fused
            }
            ImitationEngine::Auto => ImitationEngine::Burn,
            engine => engine,
        }
    }

    /// The setting the fused imitation engine needs and this config lacks
    /// (`None`: it implements these networks).
    fn fused_imitation_needs(&self) -> Option<&'static str> {
        if self.encoder.kind != EncoderKind::Gaussian {
            Some("encoder.kind = \"gaussian\"")
        } else if self.policy.conditioning != ConditioningMode::Concat {
            Some("policy.conditioning = \"concat\"")
        } else if self.imitation.learner != ImitationLearnerKind::Bc {
            Some("imitation.learner = \"bc\"")
        } else if self.explorer == ExplorerKind::LatentSac && self.latent.recovery_weight > 0.0 {
            Some("latent.recovery_weight = 0")
        } else {
            None
        }
    }

    /// Checks ranges serde cannot.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |what: &str| Err(ConfigError::Invalid(what.to_string()));
        let l = &self.algorithm;
        if self.iterations == 0 {
            return bad("iterations must be ≥ 1");
        }
        if self.eval_every == 0 || self.checkpoint_every == 0 {
            return bad("eval_every and checkpoint_every must be ≥ 1");
        }
        if l.trajectories_per_iteration == 0 || l.imitation_batch == 0 {
            return bad("loop.trajectories_per_iteration and imitation_batch must be ≥ 1");
        }
        self.sac.validate().map_err(ConfigError::Invalid)?;
        self.goal.validate().map_err(ConfigError::Invalid)?;
        self.latent.validate().map_err(ConfigError::Invalid)?;
        self.icm.validate().map_err(ConfigError::Invalid)?;
        // The explorer's own checks (crate::explorers: each explorer's file).
        let entry = onedemo_envs::entry(&self.env).ok();
        crate::explorers::validate(&self.explorer_settings(), entry.as_ref().map(|e| &e.spec))
            .map_err(ConfigError::from)?;
        if self.imitation.learner == ImitationLearnerKind::Gail {
            self.gail.validate().map_err(ConfigError::Invalid)?;
            if self.latent.recovery_weight > 0.0 {
                return bad(
                    "latent.recovery_weight > 0 trains E by the BC step's DIAYN term; \
                     with imitation.learner = \"gail\" E learns only through the discriminator",
                );
            }
        }
        if self.imitation.engine == ImitationEngine::Fused
            && let Some(need) = self.fused_imitation_needs()
        {
            return Err(ConfigError::Invalid(format!(
                "imitation.engine = \"fused\" implements the default networks only: it needs {need}"
            )));
        }
        if !(l.reward_scale.is_finite() && l.reward_scale > 0.0) {
            return bad("loop.reward_scale must be a positive finite number");
        }
        for (name, v, max) in [
            ("iterations", self.iterations, usize::MAX),
            (
                "loop.trajectories_per_iteration",
                l.trajectories_per_iteration,
                1 << 20,
            ),
            ("loop.imitation_steps", l.imitation_steps, 1 << 20),
            ("loop.imitation_batch", l.imitation_batch, 1 << 20),
            ("encoder.latent", self.encoder.latent, 1 << 12),
            (
                "encoder.hidden",
                self.encoder.hidden,
                onedemo_sac::config::MAX_WIDTH,
            ),
            (
                "encoder.layers",
                self.encoder.layers,
                onedemo_sac::config::MAX_LAYERS,
            ),
            (
                "policy.hidden",
                self.policy.hidden,
                onedemo_sac::config::MAX_WIDTH,
            ),
            (
                "policy.layers",
                self.policy.layers,
                onedemo_sac::config::MAX_LAYERS,
            ),
            ("baselines.bc_steps", self.baselines.bc_steps, 1 << 30),
        ] {
            if !(1..=max).contains(&v) {
                return bad(&format!("{name} = {v} must be in 1..={max}"));
            }
        }
        for (name, lr) in [
            ("imitation.lr_policy", self.imitation.lr_policy),
            ("imitation.lr_encoder", self.imitation.lr_encoder),
            ("baselines.bc_lr", self.baselines.bc_lr),
        ] {
            if !(lr.is_finite() && lr > 0.0) {
                return bad(&format!("{name} must be a positive finite number"));
            }
        }
        if self.eval.demos == 0 {
            return bad("eval.demos must be ≥ 1");
        }
        if self.baselines.rl_steps == Some(0) {
            return bad("baselines.rl_steps must be at least 1");
        }
        if !(self.encoder.vae_beta.is_finite() && self.encoder.vae_beta >= 0.0) {
            return bad(&format!(
                "encoder.vae_beta = {} must be ≥ 0",
                self.encoder.vae_beta
            ));
        }
        if let Some(what) = self.encoder_clash() {
            let kind = match self.encoder.kind {
                EncoderKind::Gaussian => "gaussian",
                EncoderKind::LastObs => "last_obs",
                EncoderKind::Gru => "gru",
                EncoderKind::Vae => "vae",
            };
            return bad(&format!(
                "encoder.kind = \"{kind}\" cannot be used with {what}"
            ));
        }
        match self.encoder.last_k {
            Some(0) => return bad("encoder.last_k = 0: encode at least 1 step (or leave it out)"),
            Some(_)
                if matches!(
                    self.algorithm.reward,
                    onedemo_core::reward::DiversityReward::PrefixKl { .. }
                ) =>
            {
                return bad(
                    "encoder.last_k with loop.reward = prefix_kl: the prefix rewards encode \
                     every prefix from the first step",
                );
            }
            _ => {}
        }
        if let Ok(entry) = onedemo_envs::entry(&self.env) {
            let spec = &entry.spec;
            let trajectories = self.sac.buffer_capacity / spec.horizon.max(1);
            l.validate(trajectories)
                .map_err(|e| ConfigError::Invalid(e.to_string()))?;
        }
        Ok(())
    }

    /// The demo set this run evaluates on: `demos`, else the set recorded
    /// on the run's backend, built into the binary (crate::builtin) —
    /// `assets/demos/<env>` for the env's default backend,
    /// `assets/demos/<backend>/<env>` for another.
    pub fn demo_source(&self) -> DemoSource {
        if let Some(d) = &self.demos {
            return DemoSource::Dir(d.clone());
        }
        let default = onedemo_envs::entry(&self.env)
            .ok()
            .and_then(|e| e.backends.first().copied());
        match self.backend {
            Some(b) if Some(b) != default => {
                DemoSource::Builtin(format!("{}/{}", b.name(), self.env))
            }
            _ => DemoSource::Builtin(self.env.clone()),
        }
    }
}

/// The dotted keys whose values differ between two configs (e.g.
/// `["env", "sac.gamma"]`), from their TOML trees.
pub fn config_differences(a: &TrainConfig, b: &TrainConfig) -> Vec<String> {
    fn flatten(
        prefix: &str,
        v: &toml::Value,
        out: &mut std::collections::BTreeMap<String, String>,
    ) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    flatten(&key, v, out);
                }
            }
            other => {
                out.insert(prefix.to_string(), other.to_string());
            }
        }
    }
    let tree = |c: &TrainConfig| {
        let mut out = std::collections::BTreeMap::new();
        if let Ok(t) = toml::from_str::<toml::Table>(&c.to_toml()) {
            flatten("", &toml::Value::Table(t), &mut out);
        }
        out
    };
    let (ta, tb) = (tree(a), tree(b));
    let mut keys: Vec<String> = ta
        .keys()
        .chain(tb.keys())
        .filter(|k| ta.get(*k) != tb.get(*k))
        .cloned()
        .collect();
    keys.dedup();
    keys
}

/// Where a run's evaluation demonstrations come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DemoSource {
    /// A directory of `demo_*.json` (the config's `demos`, or `--demo-dir`).
    Dir(PathBuf),
    /// A set built into the binary: `<env>` or `<backend>/<env>` under the
    /// repository's `assets/demos/`.
    Builtin(String),
}

impl DemoSource {
    /// Loads and validates every demo of the set against `spec`.
    pub fn load(&self, spec: Option<&EnvSpec>) -> Result<Vec<Demonstration>, DemoError> {
        match self {
            DemoSource::Dir(dir) => load_demo_dir(dir, spec),
            DemoSource::Builtin(set) => crate::builtin::demos(set, spec),
        }
    }
}

impl std::fmt::Display for DemoSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DemoSource::Dir(d) => write!(f, "{}", d.display()),
            DemoSource::Builtin(set) => write!(f, "{}/assets/demos/{set}", crate::builtin::PREFIX),
        }
    }
}

/// The env's default config, `configs/<env>.toml` as built into the binary
/// (`None` when the env has none: the paper's defaults apply).
pub fn default_config(env: &str) -> Result<Option<TrainConfig>, ConfigError> {
    crate::builtin::config(&format!("{env}.toml"))
        .map(|text| {
            TrainConfig::from_toml(
                text,
                &format!("{}/configs/{env}.toml", crate::builtin::PREFIX),
            )
        })
        .transpose()
}

/// `assets/demos/<env>` of this repository's source tree (for tests and
/// scripts; a run reads [`TrainConfig::demo_source`]).
pub fn default_demo_dir(env: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/demos")
        .join(env)
}

/// A TOML value, or the text as a string when it is not one (`env=point-chase`).
fn parse_value(raw: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()))
}

/// The loop's copies of SAC's schedule were removed (each value is declared
/// once, in `[sac]`): say where an old config's key went.
fn moved_key_hint(message: &str) -> &'static str {
    let moved = ["`sac_batch`", "`random_steps`", "`updates_per_step`"];
    if message.contains("unknown field") && moved.iter().any(|k| message.contains(k)) {
        " (the SAC schedule is set once, in [sac]: batch_size, random_steps, updates_per_step)"
    } else {
        ""
    }
}

/// " (line L)" for a parse error's byte span.
fn span_hint(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    span.map(|s| {
        let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
        format!(" (line {line})")
    })
    .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use onedemo_core::schedule::OffPolicySchedule;

    #[test]
    fn the_auto_imitation_engine_is_fused_where_it_implements_the_networks() {
        let auto = TrainConfig::default()
            .with_overrides(&["imitation.engine=\"auto\"".into()])
            .expect("auto parses");
        assert_eq!(auto.imitation_engine(), ImitationEngine::Fused);
        for other in [
            &["encoder.kind=\"gru\"", "loop.reward={kind=\"euclidean\"}"][..],
            &["policy.conditioning=\"cbn\""],
            &["imitation.learner=\"gail\""],
        ] {
            let sets: Vec<String> = other.iter().map(|s| s.to_string()).collect();
            let c = auto.with_overrides(&sets).expect("override parses");
            c.validate()
                .expect("auto falls back to burn, never an error");
            assert_eq!(c.imitation_engine(), ImitationEngine::Burn, "{other:?}");
            let err = c
                .with_overrides(&["imitation.engine=\"fused\"".into()])
                .expect_err("fused refuses these networks")
                .to_string();
            assert!(err.contains("imitation.engine"), "{err}");
        }
        let burn = auto
            .with_overrides(&["imitation.engine=\"burn\"".into()])
            .expect("parses");
        assert_eq!(burn.imitation_engine(), ImitationEngine::Burn);
    }

    #[test]
    fn defaults_are_the_papers() {
        let c = TrainConfig::default();
        assert_eq!(c.sac.gamma, 0.995);
        assert_eq!(c.sac.buffer_capacity, 50_000);
        assert_eq!(c.sac.random_steps, 200);
        assert_eq!((c.sac.layers, c.sac.hidden, c.sac.batch_size), (3, 64, 64));
        assert_eq!(
            (c.encoder.latent, c.encoder.hidden, c.encoder.layers),
            (16, 32, 3)
        );
        assert_eq!((c.policy.hidden, c.policy.layers), (32, 3));
        assert_eq!(c.algorithm.imitation_batch, 20);
        assert_eq!(c.sac.schedule(), OffPolicySchedule::default());
        assert_eq!(
            (c.imitation.lr_policy, c.imitation.lr_encoder),
            (1e-3, 1e-3)
        );
        c.validate().expect("defaults are valid");
    }

    #[test]
    fn toml_round_trips_and_unknown_keys_are_rejected() {
        let c = TrainConfig::default();
        assert_eq!(TrainConfig::from_toml(&c.to_toml(), "t").expect("parse"), c);
        let e = TrainConfig::from_toml("[sac]\ngamma = 0.9\nlearning_rate = 1.0\n", "t.toml")
            .expect_err("unknown key");
        let msg = e.to_string();
        assert!(
            msg.contains("learning_rate") && msg.contains("t.toml"),
            "{msg}"
        );
        let e = TrainConfig::from_toml("iterations = \"many\"\n", "t").expect_err("type");
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = TrainConfig::from_toml("[loop]\nreward_scale = -1.0\n", "t").expect_err("range");
        assert!(matches!(e, ConfigError::Invalid(_)));
    }

    #[test]
    fn overrides_set_nested_keys_and_reject_unknown_ones() {
        let c = TrainConfig::default()
            .with_overrides(&[
                "sac.gamma=0.99".into(),
                "env=point-chase".into(),
                "loop.comparison=\"new_trajectories\"".into(),
            ])
            .expect("overrides");
        assert_eq!(c.sac.gamma, 0.99);
        assert_eq!(c.env, "point-chase");
        assert_eq!(
            c.algorithm.comparison,
            onedemo_core::algorithm::ComparisonSet::NewTrajectories
        );
        assert!(
            TrainConfig::default()
                .with_overrides(&["sac.gama=0.9".into()])
                .is_err()
        );
        assert!(matches!(
            TrainConfig::default().with_overrides(&["gamma".into()]),
            Err(ConfigError::Override(_))
        ));
    }

    #[test]
    fn the_committed_configs_parse() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let mut n = 0;
        // The task defaults and the paper's presets (configs/paper/).
        let files = std::fs::read_dir(&root)
            .expect("configs/")
            .chain(std::fs::read_dir(root.join("paper")).expect("configs/paper/"));
        for entry in files {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                continue;
            }
            let c = TrainConfig::load(&path).expect("config parses");
            if path.parent().is_some_and(|p| p.ends_with("paper")) {
                // A paper preset is the paper's method: SAC on Eq. 6 at the end.
                assert_eq!(c.explorer, ExplorerKind::Sac, "{}", path.display());
                assert!(!c.time_fraction, "{}", path.display());
                let l = &c.algorithm;
                assert_eq!(l.reward, onedemo_core::reward::DiversityReward::KlSum);
                assert_eq!(
                    (l.reward_steps, l.imitation_steps),
                    (1, 10),
                    "{}",
                    path.display()
                );
            }
            match onedemo_envs::entry(&c.env) {
                Ok(_) => {}
                // A MuJoCo task in a build without the `mujoco` feature.
                Err(onedemo_envs::MakeError::UnavailableBackend { .. }) => {}
                Err(e) => panic!("{}: {e}", path.display()),
            }
            let demos = c.demo_source().load(None);
            assert!(demos.is_ok_and(|d| !d.is_empty()), "{}", path.display());
            n += 1;
        }
        assert!(n >= 12);
    }

    /// `configs/sac/*.toml` are `onedemo rl --sac` files: SAC settings only.
    #[test]
    fn the_committed_sac_configs_parse() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/sac");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).expect("configs/sac/") {
            let path = entry.expect("entry").path();
            let text = std::fs::read_to_string(&path).expect("read");
            let c: SacConfig =
                toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            c.validate()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            // Each file sets something (it may pin a value that is also today's
            // default, as rl-baseline.toml pins the fused engine).
            let table: toml::Table = toml::from_str(&text).expect("a table");
            assert!(!table.is_empty(), "{} sets nothing", path.display());
            n += 1;
        }
        assert!(n >= 1);
    }

    #[test]
    fn the_backend_picks_the_env_and_its_demo_set() {
        let c = TrainConfig::default();
        assert_eq!(c.backend, None);
        assert_eq!(
            c.demo_source(),
            DemoSource::Builtin("point-multi-goal".into())
        );
        let mj = c
            .with_overrides(&["backend=\"mujoco\"".into()])
            .expect("override");
        assert_eq!(mj.backend, Some(Backend::Mujoco));
        assert_eq!(
            mj.demo_source(),
            DemoSource::Builtin("mujoco/point-multi-goal".into())
        );
        assert_eq!(mj.demo_source().load(None).map(|d| d.len()).ok(), Some(10));
        let rapier = c
            .with_overrides(&["backend=\"rapier\"".into()])
            .expect("override");
        assert_eq!(rapier.demo_source(), c.demo_source());
        assert!(
            c.with_overrides(&["backend=\"bullet\"".into()]).is_err(),
            "an unknown backend is an error"
        );
    }
}
