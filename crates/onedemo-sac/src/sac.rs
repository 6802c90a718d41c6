//! The SAC agent: acting, one update (on the engine the config picks), and
//! checkpoints.

use crate::burn_engine::BurnSac;
use crate::checkpoint::CheckpointError;
use crate::config::{Engine, SacConfig, Temperature};
use crate::fused::FusedSac;
use crate::fused::adam::Moments;
use crate::shadow::{Divergence, ShadowConfig, ShadowError};
pub use crate::stats::{SacParameters, UpdateStats};
use onedemo_core::buffer::TransitionBatch;
use onedemo_core::seed::{Rng, Seeds, standard_normal};

/// The fused engine's optimizer file in a checkpoint.
const FUSED_OPTIMIZERS: &str = "fused_adam.json";

/// The scalar part of a SAC checkpoint.
#[derive(serde::Serialize, serde::Deserialize)]
struct SacState {
    config: SacConfig,
    obs_dim: usize,
    act_dim: usize,
    rng: Rng,
    updates: u64,
}

/// The fused engine's optimizer state (`fused_adam.json`): Adam moments per
/// parameter tensor in burn's order, and each optimizer's step count.
#[derive(serde::Serialize, serde::Deserialize)]
struct FusedOptimizers {
    steps: crate::fused::OptimizerSteps,
    actor: Vec<Moments>,
    critic: Vec<Moments>,
    log_alpha: Moments,
}

/// The networks and their optimizers, on the engine the config chose.
enum Networks {
    Burn(Box<BurnSac>),
    Fused(Box<FusedSac>),
}

/// Soft Actor-Critic with twin critics, target critics and automatic
/// temperature (Haarnoja et al. 2018b), on either engine
/// ([`SacConfig::engine`]); the same function and checkpoint files on both.
pub struct Sac {
    networks: Networks,
    config: SacConfig,
    target_entropy: f64,
    obs_dim: usize,
    act_dim: usize,
    /// Exploration and update noise come from this host generator (not burn's
    /// device RNG), so a run's randomness is one checkpointable stream, the
    /// same on both engines.
    rng: Rng,
    updates: u64,
    /// The last update's statistics (not checkpointed: a numerics check).
    last_update: Option<UpdateStats>,
    /// The lockstep diagnostic's second copy (`crate::shadow`; never
    /// checkpointed, never acts).
    shadow: Option<Box<Shadow>>,
}

/// A shadow's networks, settings and record.
struct Shadow {
    networks: Networks,
    config: SacConfig,
    every: u64,
    log: Vec<Divergence>,
    /// max |a_primary − a_shadow| over the actions since the last record.
    action_diff: f32,
}

impl Sac {
    /// A fresh agent; network initialisation and noise draw from named
    /// streams of `seeds` (the same weights on both engines).
    pub fn new(obs_dim: usize, act_dim: usize, config: SacConfig, seeds: &Seeds) -> Self {
        let mut init = seeds.rng("sac-init");
        let (initial, target_entropy) = match config.temperature {
            Temperature::Auto {
                initial,
                target_entropy,
            } => (initial, target_entropy.unwrap_or(-(act_dim as f64))),
            Temperature::Fixed { alpha } => (alpha, -(act_dim as f64)),
        };
        let burn = BurnSac::new(obs_dim, act_dim, &config, initial, &mut init);
        let networks = match config.engine {
            Engine::Burn => Networks::Burn(Box::new(burn)),
            Engine::Fused => Networks::Fused(Box::new(
                burn.to_fused()
                    .expect("the fused engine holds every SAC architecture"),
            )),
        };
        Self {
            networks,
            config,
            target_entropy,
            obs_dim,
            act_dim,
            rng: seeds.rng("sac-noise"),
            updates: 0,
            last_update: None,
            shadow: None,
        }
    }

    /// Attaches the lockstep diagnostic's shadow (`crate::shadow`): networks
    /// built from the same seed as this agent's (so identical to them), on
    /// `shadow.engine` with `shadow.tau`, updated after every update of this
    /// agent with the same batch and noise. `seeds` must be the ones this
    /// agent was built from. Only before the first update.
    pub fn attach_shadow(
        &mut self,
        shadow: ShadowConfig,
        seeds: &Seeds,
    ) -> Result<(), ShadowError> {
        if self.updates > 0 {
            return Err(ShadowError::AfterUpdates(self.updates));
        }
        if shadow.every == 0 {
            return Err(ShadowError::Invalid("every must be at least 1".into()));
        }
        let config = shadow.sac_config(&self.config);
        config.validate().map_err(|e| ShadowError::Invalid(e.0))?;
        let twin = Sac::new(self.obs_dim, self.act_dim, config.clone(), seeds);
        if twin.parameters() != self.parameters() {
            return Err(ShadowError::Invalid(
                "the seeds given are not this agent's: the networks differ".into(),
            ));
        }
        self.shadow = Some(Box::new(Shadow {
            networks: twin.networks,
            config,
            every: shadow.every,
            log: Vec::new(),
            action_diff: 0.0,
        }));
        Ok(())
    }

    /// The shadow's divergence records since the last call (empty without a
    /// shadow).
    pub fn take_shadow_log(&mut self) -> Vec<Divergence> {
        self.shadow
            .as_mut()
            .map(|s| std::mem::take(&mut s.log))
            .unwrap_or_default()
    }

    /// The settings.
    pub fn config(&self) -> &SacConfig {
        &self.config
    }

    /// Input size of actor and critics.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Number of updates so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// α now.
    pub fn alpha(&self) -> f64 {
        match &self.networks {
            Networks::Burn(b) => b.alpha(),
            Networks::Fused(f) => f.alpha(),
        }
    }

    /// The engine holding the networks.
    pub fn engine(&self) -> Engine {
        self.config.engine
    }

    fn noise(&mut self, rows: usize) -> Vec<f32> {
        (0..rows * self.act_dim)
            .map(|_| standard_normal(&mut self.rng) as f32)
            .collect()
    }

    /// The action for one observation: a sample of π(·|s) for exploration,
    /// or tanh(μ) for evaluation.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        let noise = (!deterministic).then(|| self.noise(1));
        let action = self.networks.act(obs, noise.as_deref());
        if let Some(shadow) = &mut self.shadow {
            // The shadow acts on the same observation and noise only to
            // measure the acting path; its action is never used.
            let theirs = shadow.networks.act(obs, noise.as_deref());
            for (a, b) in action.iter().zip(&theirs) {
                shadow.action_diff = shadow.action_diff.max((a - b).abs());
            }
        }
        action
    }

    /// One SAC update on a replay batch, in Stable-Baselines3's order:
    /// temperature, critics, actor, then the Polyak step of the targets.
    pub fn update(&mut self, batch: &TransitionBatch) -> UpdateStats {
        let n = batch.rewards.len();
        // ε for ã ~ π(·|s), then for a' ~ π(·|s'): one order on both engines.
        let eps_pi = self.noise(n);
        let eps_next = self.noise(n);
        self.update_with_noise(batch, &eps_pi, &eps_next)
    }

    /// [`Sac::update`] with the caller's standard-normal draws for ã ~ π(·|s)
    /// (`eps_pi`) and a' ~ π(·|s') (`eps_next`), rows × act each, instead of
    /// the agent's own stream (which is left untouched): for tests and
    /// reproductions that control every random number.
    ///
    /// Panics if a size does not match the batch (a programmer error).
    pub fn update_with_noise(
        &mut self,
        batch: &TransitionBatch,
        eps_pi: &[f32],
        eps_next: &[f32],
    ) -> UpdateStats {
        let n = batch.rewards.len() * self.act_dim;
        assert!(
            eps_pi.len() == n && eps_next.len() == n,
            "noise of {} and {} values for {} rows of {} actions",
            eps_pi.len(),
            eps_next.len(),
            batch.rewards.len(),
            self.act_dim
        );
        let (config, h) = (&self.config, self.target_entropy);
        let stats = self.networks.update(batch, eps_pi, eps_next, config, h);
        self.updates += 1;
        self.last_update = Some(stats);
        if let Some(shadow) = &mut self.shadow {
            let theirs = shadow
                .networks
                .update(batch, eps_pi, eps_next, &shadow.config, h);
            if self.updates.is_multiple_of(shadow.every) {
                let record = Divergence {
                    action_diff: std::mem::take(&mut shadow.action_diff),
                    ..Divergence::between(
                        self.updates,
                        &self.networks.parameters(),
                        &shadow.networks.parameters(),
                        &stats,
                        &theirs,
                    )
                };
                shadow.log.push(record);
            }
        }
        stats
    }

    /// The last update's statistics (`None` before the first update or
    /// after a load).
    pub fn last_update(&self) -> Option<UpdateStats> {
        self.last_update
    }

    /// The first of its numbers that is not finite (α, the last update's
    /// losses), as (name, value): a run stops on it before writing anything.
    pub fn non_finite(&self) -> Option<(&'static str, f64)> {
        let mut checks = vec![("SAC α", self.alpha())];
        if let Some(u) = self.last_update {
            checks.extend([
                ("SAC critic loss", f64::from(u.critic_loss)),
                ("SAC actor loss", f64::from(u.actor_loss)),
                ("SAC temperature loss", f64::from(u.alpha_loss)),
            ]);
        }
        checks.into_iter().find(|(_, v)| !v.is_finite())
    }

    /// The deterministic policy tanh(μ(s)) as plain numbers (see
    /// [`onedemo_core::mlp_policy::MlpPolicy`]); `source` records its origin.
    pub fn export_policy(&self, source: String) -> onedemo_core::mlp_policy::MlpPolicy {
        match &self.networks {
            Networks::Burn(b) => b.export_policy(source),
            Networks::Fused(f) => {
                let mut layers: Vec<_> = f.actor.trunk.layers.iter().map(dense_layer).collect();
                layers.push(dense_layer(&f.actor.mean));
                onedemo_core::mlp_policy::MlpPolicy { source, layers }
            }
        }
    }

    /// Every network's parameters (the same layout on both engines).
    pub fn parameters(&self) -> SacParameters {
        self.networks.parameters()
    }

    /// Writes the checkpoint into `dir`, each file atomically: the networks
    /// as burnpack modules (`actor.bpk`, `critic.bpk`, `target.bpk`,
    /// `log_alpha.bpk`, the same files from both engines), the optimizers'
    /// state (burn: `*_optim.bpk`; fused: `fused_adam.json`) and the scalar
    /// state (`sac.json`).
    pub fn save(&self, dir: &std::path::Path) -> Result<(), CheckpointError> {
        use onedemo_nn::checkpoint::{save_module, save_optimizer};
        std::fs::create_dir_all(dir).map_err(|e| crate::checkpoint::io_err(dir, e))?;
        let converted;
        let burn = match &self.networks {
            Networks::Burn(b) => b.as_ref(),
            Networks::Fused(f) => {
                converted =
                    self.blank_burn()
                        .with_networks_of(f)
                        .map_err(|e| CheckpointError::Json {
                            path: dir.to_path_buf(),
                            what: e.to_string(),
                        })?;
                let state = FusedOptimizers {
                    steps: f.steps,
                    actor: f.actor.moments(),
                    critic: f.critics.iter().flat_map(|q| q.moments()).collect(),
                    log_alpha: f.log_alpha_moments.clone(),
                };
                crate::checkpoint::write_json(&dir.join(FUSED_OPTIMIZERS), &state)?;
                &converted
            }
        };
        save_module(&burn.actor, &dir.join("actor.bpk"))?;
        save_module(&burn.critic, &dir.join("critic.bpk"))?;
        save_module(&burn.target, &dir.join("target.bpk"))?;
        save_module(&burn.log_alpha, &dir.join("log_alpha.bpk"))?;
        if let Networks::Burn(b) = &self.networks {
            save_optimizer(&b.actor_optim, &dir.join("actor_optim.bpk"))?;
            save_optimizer(&b.critic_optim, &dir.join("critic_optim.bpk"))?;
            save_optimizer(&b.alpha_optim, &dir.join("alpha_optim.bpk"))?;
        }
        let state = SacState {
            config: self.config.clone(),
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            rng: self.rng.clone(),
            updates: self.updates,
        };
        crate::checkpoint::write_json(&dir.join("sac.json"), &state)
    }

    /// Burn networks of this agent's sizes (placeholders to load into).
    fn blank_burn(&self) -> BurnSac {
        BurnSac::new(
            self.obs_dim,
            self.act_dim,
            &self.config,
            1.0,
            &mut Seeds::new(0).rng("sac-init"),
        )
    }

    /// Restores an agent written by [`Sac::save`]; it continues exactly as
    /// the saved one would have, on the engine its config names.
    pub fn load(dir: &std::path::Path) -> Result<Self, CheckpointError> {
        use onedemo_nn::checkpoint::{load_module, load_optimizer};
        let path = dir.join("sac.json");
        let raw: serde_json::Value = crate::checkpoint::read_json(&path)?;
        // A checkpoint from before engines existed names none: it is burn's
        // (its optimizer files are), whatever today's default is.
        let legacy = raw.pointer("/config/engine").is_none();
        let mut state: SacState =
            serde_json::from_value(raw).map_err(|e| CheckpointError::Json {
                path: path.clone(),
                what: e.to_string(),
            })?;
        if legacy {
            state.config.engine = Engine::Burn;
        }
        // Sizes from the file are checked before anything is allocated.
        let dims_ok = |d: usize| (1..=crate::config::MAX_WIDTH).contains(&d);
        let invalid = match state.config.validate() {
            Err(what) => Some(what.0),
            Ok(()) if !(dims_ok(state.obs_dim) && dims_ok(state.act_dim)) => Some(format!(
                "obs_dim {} / act_dim {} out of range",
                state.obs_dim, state.act_dim
            )),
            Ok(()) => None,
        };
        if let Some(what) = invalid {
            return Err(CheckpointError::Json { path, what });
        }
        let config = SacConfig {
            engine: Engine::Burn,
            ..state.config.clone()
        };
        let mut sac = Sac::new(state.obs_dim, state.act_dim, config, &Seeds::new(0));
        let Networks::Burn(mut b) = sac.networks else {
            unreachable!("built on the burn engine")
        };
        b.actor = load_module(b.actor, &dir.join("actor.bpk"))?;
        b.critic = load_module(b.critic, &dir.join("critic.bpk"))?;
        b.target = load_module(b.target, &dir.join("target.bpk"))?;
        b.log_alpha = load_module(b.log_alpha, &dir.join("log_alpha.bpk"))?;
        sac.networks = match state.config.engine {
            Engine::Burn => {
                b.actor_optim = load_optimizer(b.actor_optim, &dir.join("actor_optim.bpk"))?;
                b.critic_optim = load_optimizer(b.critic_optim, &dir.join("critic_optim.bpk"))?;
                b.alpha_optim = load_optimizer(b.alpha_optim, &dir.join("alpha_optim.bpk"))?;
                Networks::Burn(b)
            }
            Engine::Fused => {
                let path = dir.join(FUSED_OPTIMIZERS);
                let bad = |what: String| CheckpointError::Json {
                    path: path.clone(),
                    what,
                };
                let optim: FusedOptimizers = crate::checkpoint::read_json(&path)?;
                let layout = |e: onedemo_nn::layout::LayoutError| bad(e.to_string());
                let mut f = b.to_fused().map_err(layout)?;
                f.steps = optim.steps;
                f.actor.set_moments(optim.actor).map_err(layout)?;
                let per_critic = optim.critic.len() / 2;
                let mut critic = optim.critic;
                let second = critic.split_off(per_critic);
                f.critics[0].set_moments(critic).map_err(layout)?;
                f.critics[1].set_moments(second).map_err(layout)?;
                if optim.log_alpha.m.len() != 1 || optim.log_alpha.v.len() != 1 {
                    return Err(bad("log α needs one moment each".into()));
                }
                f.log_alpha_moments = optim.log_alpha;
                Networks::Fused(Box::new(f))
            }
        };
        sac.config = state.config;
        sac.rng = state.rng;
        sac.updates = state.updates;
        Ok(sac)
    }

    /// Q1(s, a) for rows of observations and actions (diagnostics, tests).
    pub fn q_values(&self, obs: &[f32], actions: &[f32]) -> Vec<f32> {
        match &self.networks {
            Networks::Burn(b) => b.q_values(obs, actions),
            Networks::Fused(f) => {
                let [q1, _] = f.q_values(obs, actions);
                q1
            }
        }
    }
}

impl Networks {
    fn act(&mut self, obs: &[f32], noise: Option<&[f32]>) -> Vec<f32> {
        match self {
            Networks::Burn(b) => b.act(obs, noise),
            Networks::Fused(f) => match noise {
                None => f.actor.deterministic(obs, 1),
                Some(n) => f.actor.sample(obs, 1, n).action,
            },
        }
    }

    fn update(
        &mut self,
        batch: &TransitionBatch,
        eps_pi: &[f32],
        eps_next: &[f32],
        config: &SacConfig,
        target_entropy: f64,
    ) -> UpdateStats {
        match self {
            Networks::Burn(b) => b.update(batch, eps_pi, eps_next, config, target_entropy),
            Networks::Fused(f) => f.update(batch, eps_pi, eps_next, config, target_entropy),
        }
    }

    fn parameters(&self) -> SacParameters {
        match self {
            Networks::Burn(b) => b.parameters(),
            Networks::Fused(f) => {
                let twin = |t: &[crate::fused::stack::Stack; 2]| {
                    let mut v = t[0].parameter_values();
                    v.extend(t[1].parameter_values());
                    v
                };
                SacParameters {
                    actor: f.actor.parameter_values(),
                    critic: twin(&f.critics),
                    target: twin(&f.targets),
                    log_alpha: f.log_alpha,
                }
            }
        }
    }
}

/// A fused layer as core's plain [`DenseLayer`](onedemo_core::mlp_policy::DenseLayer).
fn dense_layer(l: &crate::fused::dense::Dense) -> onedemo_core::mlp_policy::DenseLayer {
    onedemo_core::mlp_policy::DenseLayer {
        input: l.input,
        output: l.output,
        weights: l.w.clone(),
        bias: l.b.clone(),
    }
}
