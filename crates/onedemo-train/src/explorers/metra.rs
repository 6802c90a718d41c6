//! The METRA explorer (`explorer = "metra"`, `[metra]`; issue 25): skills
//! that move the state as far as possible in a learned representation whose
//! consecutive states are at most one apart (Park et al., "METRA: Scalable
//! Unsupervised RL with Metric-Aware Abstraction", ICLR 2024).
//!
//! ## Formulas (docs/algorithm.md § metra)
//! * A skill z ∈ R^d, a unit vector (a normal draw, normalised), drawn once
//!   per episode; ρ acts on [s, z] (with `metra.position`, [s, x, z]).
//! * A representation φ: s → R^d (an MLP, `metra.hidden` × `metra.layers`),
//!   trained to maximise the skill's progress under the temporal-distance
//!   constraint ‖φ(s') − φ(s)‖² ≤ 1 for consecutive states (METRA Eq. 8):
//!   L_φ = −E[(φ(s') − φ(s))ᵀz + λ·min(ε, 1 − ‖φ(s') − φ(s)‖²)],
//!   λ = exp(ℓ) ≥ 0 the dual variable, ℓ minimising ℓ·E[min(ε, 1 − ‖Δφ‖²)]
//!   (Adam at `metra.dual_lr`, from λ = `metra.dual_init`, ε = `metra.epsilon`).
//!   Moving along z as far as φ allows, at one unit per step at most, is
//!   travelling far in *time*: the skills spread over what takes the
//!   longest to reach (on a robot, where it walks to), not over what is
//!   merely different (DIAYN's and the diversity reward's weakness).
//! * SAC's reward at replay (φ keeps learning, as ICM's bonus does):
//!   r = (φ(s') − φ(s))ᵀz + b, b = `metra.survival_bonus`. |Δφᵀz| ≤ 1 under
//!   the constraint, so with b ≥ 1 no step's reward is negative and a
//!   terminating env (Hopper falls) never pays for ending early; the
//!   telescoping sum Σ Δφᵀz = (φ(s_T) − φ(s_0))ᵀz is METRA's objective.
//! * `metra.position`: φ and ρ also see the forward position
//!   x_k = Σ_{j ≤ k} v_j·dt integrated from the env's declared forward
//!   velocity ([`EnvSpec::forward_velocity`], docs/results.md §15's
//!   locomotion diagnostics). Hopper's observation omits x, as Gymnasium's
//!   does; METRA's locomotion results feed φ the robot's coordinates, and
//!   without them a periodic gait returns to the same states and its
//!   progress (φ(s_T) − φ(s_0))ᵀz telescopes to ~0.
//! * `metra.phi_dims`: the observation entries φ reads (all by default; ρ
//!   always sees the whole observation). On Hopper the velocities jump at
//!   every impact, and those jumps, not the distance travelled, bind the
//!   constraint (docs/results.md §15.2); `[]` with `metra.position` is φ on
//!   x alone.
//!
//! Everything METRA adds is here: settings, networks, their checkpoint
//! (`metra.json`, `metra_phi.bpk`, `metra_phi_optim.bpk`, SAC's `sac/`),
//! errors and the skill rollouts a test measures.

use super::{
    ExplorerEntry, ExplorerError, ExplorerKind, ExplorerSettings, ExplorerState, RunExplorer,
};
use crate::observation::ObservationScaling;
use crate::skills::{SkillEpisode, SkillScore};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use onedemo_core::algorithm::Explorer;
use onedemo_core::buffer::{BufferError, TrajectoryBuffer, TrajectoryId, TransitionBatch};
use onedemo_core::checkpoint::{CheckpointError, read_json, write_json};
use onedemo_core::env::{Env, EnvError, EnvSpec};
use onedemo_core::policy::Policy;
use onedemo_core::seed::{Rng, Seeds, standard_normal};
use onedemo_core::task::Task;
use onedemo_core::trajectory::Trajectory;
use onedemo_nn::checkpoint::{load_module, load_optimizer, save_module, save_optimizer};
use onedemo_nn::convert::{tensor2, values};
use onedemo_nn::init::seeded;
use onedemo_nn::mlp::{Mlp, MlpConfig};
use onedemo_sac::Sac;
use onedemo_sac::conditioned::ImitationLabels;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

pub(super) const ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::Metra,
    validate,
    build,
    load,
};

/// φ's widest layer: its parameters, gradients and Adam moments stay far
/// below any machine's memory (4 096² × 4 floats ≈ 270 MB), so the memory
/// estimate of `config/memory.rs` need not know METRA's shapes.
pub const MAX_PHI_WIDTH: usize = 4096;

/// The METRA explorer's settings (`[metra]`; read with `explorer = "metra"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MetraSettings {
    /// d, the skill's and φ's size (METRA: 2 for the state-based robots).
    pub skill_dim: usize,
    /// φ's hidden width.
    pub hidden: usize,
    /// φ's hidden layers.
    pub layers: usize,
    /// φ's Adam learning rate (METRA: 1e-4).
    pub lr: f64,
    /// ε, the slack of the temporal-distance constraint (METRA: 1e-3).
    pub epsilon: f64,
    /// λ's initial value (METRA: 30).
    pub dual_init: f64,
    /// The Adam learning rate of ln λ (METRA: 1e-4).
    pub dual_lr: f64,
    /// b, added to every step's reward so that a terminating env never
    /// rewards ending early (≥ 1 keeps every reward ≥ 0).
    pub survival_bonus: f64,
    /// φ and ρ also see the forward position integrated from the env's
    /// declared forward velocity (Hopper: its observation omits x).
    pub position: bool,
    /// The observation entries φ reads (absent: all of them; `[]`: none, x
    /// alone with `metra.position`). ρ always sees the whole observation.
    pub phi_dims: Option<Vec<usize>>,
    /// What E and π learn from in B (`goal.labels`' values): `"taken"`, the
    /// actions ρ took (Alg. 1), or `"mean"`, ρ's current mean action at each
    /// of B's states for the skill its trajectory was collected with
    /// (DART's clean supervisor on noisy states, as docs/results.md §13.11
    /// for Reach).
    pub labels: ImitationLabels,
}

impl Default for MetraSettings {
    fn default() -> Self {
        Self {
            skill_dim: 2,
            hidden: 256,
            layers: 2,
            lr: 1e-4,
            epsilon: 1e-3,
            dual_init: 30.0,
            dual_lr: 1e-4,
            survival_bonus: 1.0,
            position: false,
            phi_dims: None,
            labels: ImitationLabels::Taken,
        }
    }
}

impl MetraSettings {
    /// One-line errors naming the key (checked whatever the explorer, as
    /// every section is).
    pub fn validate(&self) -> Result<(), ExplorerError> {
        let invalid = |what: String| Err(ExplorerError::Invalid(what));
        for (key, v, max) in [
            ("metra.skill_dim", self.skill_dim, 64),
            ("metra.hidden", self.hidden, MAX_PHI_WIDTH),
            ("metra.layers", self.layers, 8),
        ] {
            if !(1..=max).contains(&v) {
                return invalid(format!("{key} = {v} must be in 1..={max}"));
            }
        }
        for (key, v) in [
            ("metra.lr", self.lr),
            ("metra.epsilon", self.epsilon),
            ("metra.dual_init", self.dual_init),
            ("metra.dual_lr", self.dual_lr),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return invalid(format!("{key} = {v} must be > 0"));
            }
        }
        if self.epsilon >= 1.0 {
            return invalid(format!(
                "metra.epsilon = {} must be < 1 (the constraint is ‖Δφ‖² ≤ 1)",
                self.epsilon
            ));
        }
        if let Some(dims) = &self.phi_dims {
            if dims.is_empty() && !self.position {
                return invalid(
                    "metra.phi_dims = [] without metra.position = true leaves φ no input".into(),
                );
            }
            let mut sorted = dims.clone();
            sorted.sort_unstable();
            if sorted.windows(2).any(|w| w[0] == w[1]) {
                return invalid(format!("metra.phi_dims = {dims:?} repeats an entry"));
            }
        }
        if self.labels == ImitationLabels::EndingMean {
            return invalid(
                "metra.labels = \"ending_mean\" is the goal explorer's (a skill is not an \
                 ending): \"taken\" or \"mean\""
                    .into(),
            );
        }
        if !(self.survival_bonus.is_finite() && self.survival_bonus >= 0.0) {
            return invalid(format!(
                "metra.survival_bonus = {} must be ≥ 0",
                self.survival_bonus
            ));
        }
        Ok(())
    }
}

/// What the env must declare, and the options METRA cannot run with.
fn validate(settings: &ExplorerSettings<'_>, spec: Option<&EnvSpec>) -> Result<(), ExplorerError> {
    let m = settings.metra;
    m.validate()?;
    if settings.time_fraction {
        return Err(ExplorerError::Invalid(
            "time_fraction cannot be used with explorer = \"metra\": its reward is per step".into(),
        ));
    }
    if let (Some(dims), Some(spec)) = (&m.phi_dims, spec)
        && let Some(bad) = dims.iter().find(|d| **d >= spec.obs_dim)
    {
        return Err(ExplorerError::Invalid(format!(
            "metra.phi_dims holds entry {bad}, and env `{}` observes {} entries (0..{})",
            settings.env, spec.obs_dim, spec.obs_dim
        )));
    }
    if m.position {
        if settings.observation_scaling == ObservationScaling::Bounds {
            return Err(ExplorerError::Invalid(
                "metra.position = true integrates the env's velocity in its own units: \
                 it cannot run with observation_scaling = \"bounds\""
                    .into(),
            ));
        }
        if let Some(spec) = spec
            && spec.forward_velocity.is_none()
        {
            return Err(ExplorerError::Invalid(format!(
                "metra.position = true needs a forward velocity, and env `{}` declares none",
                settings.env
            )));
        }
    }
    Ok(())
}

/// φ's input (s's `metra.phi_dims` entries, and x with `metra.position`)
/// and ρ's ([s, (x), z]).
#[derive(Debug, Clone)]
struct Layout {
    obs_dim: usize,
    /// The entries of s φ reads.
    phi_dims: Vec<usize>,
    /// The declared forward-velocity entry and the control step.
    position: Option<(usize, f64)>,
    skill_dim: usize,
}

impl Layout {
    fn new(m: &MetraSettings, spec: &EnvSpec) -> Result<Self, ExplorerError> {
        let position = match (m.position, spec.forward_velocity) {
            (false, _) => None,
            (true, Some(v)) => Some((v, spec.dt)),
            (true, None) => {
                return Err(ExplorerError::Invalid(format!(
                    "metra.position = true needs a forward velocity, and env `{}` declares none",
                    spec.id
                )));
            }
        };
        let phi_dims = m
            .phi_dims
            .clone()
            .unwrap_or_else(|| (0..spec.obs_dim).collect());
        if let Some(bad) = phi_dims.iter().find(|d| **d >= spec.obs_dim) {
            return Err(ExplorerError::Invalid(format!(
                "metra.phi_dims holds entry {bad}, and env `{}` observes {} entries",
                spec.id, spec.obs_dim
            )));
        }
        Ok(Self {
            obs_dim: spec.obs_dim,
            phi_dims,
            position,
            skill_dim: m.skill_dim,
        })
    }

    /// φ's input size.
    fn phi_dim(&self) -> usize {
        self.phi_dims.len() + usize::from(self.position.is_some())
    }

    /// ρ's input size: [s, (x), z].
    fn input_dim(&self) -> usize {
        self.obs_dim + usize::from(self.position.is_some()) + self.skill_dim
    }

    /// Appends φ's input for `obs` at forward position `x`.
    fn phi_input(&self, obs: &[f32], x: f32, out: &mut Vec<f32>) {
        out.extend(self.phi_dims.iter().map(|&i| obs[i]));
        if self.position.is_some() {
            out.push(x);
        }
    }

    /// Appends ρ's input for `obs` at forward position `x` with skill `z`.
    fn rho_input(&self, obs: &[f32], x: f32, z: &[f32], out: &mut Vec<f32>) {
        out.extend_from_slice(obs);
        if self.position.is_some() {
            out.push(x);
        }
        out.extend_from_slice(z);
    }

    /// x_0..x_T of `t` (zeros without `metra.position`).
    fn positions(&self, t: &Trajectory) -> Vec<f32> {
        let mut out = Vec::with_capacity(t.len() + 1);
        out.push(0.0);
        match self.position {
            Some((v, dt)) => out.extend(
                crate::locomotion::integrate_velocity(t, v, dt)
                    .into_iter()
                    .map(|x| x as f32),
            ),
            None => out.resize(t.len() + 1, 0.0),
        }
        out
    }
}

/// The explorer's records, dual variable and stream (`metra.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct MetraState {
    /// The skill each trajectory of B was collected with.
    skills: BTreeMap<u64, Vec<f32>>,
    /// The skill of the episode being collected.
    pending: Option<Vec<f32>>,
    /// Steps of the current episode so far, and its forward position.
    t: usize,
    x: f64,
    /// ln λ and its Adam moments (m, v) and step count.
    log_lambda: f64,
    dual_moments: (f64, f64),
    dual_steps: u64,
    /// The last update's numbers (NaN before the first).
    last: MetraStats,
    /// Skill draws.
    rng: Rng,
}

/// One φ update's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetraStats {
    /// Mean (φ(s') − φ(s))ᵀz over the batch.
    pub progress: f32,
    /// Mean ‖φ(s') − φ(s)‖² over the batch (the constraint asks ≤ 1).
    pub distance: f32,
    /// λ after the step.
    pub lambda: f64,
}

/// SAC on [s, (x), z] rewarded by METRA's progress, and its φ.
pub struct MetraSac {
    /// The agent.
    pub sac: Sac,
    phi: Mlp,
    optim: ModuleOptimizer,
    settings: MetraSettings,
    layout: Layout,
    state: MetraState,
    device: Device,
    /// x_0..x_T per trajectory of B (derived from B, never checkpointed).
    positions: HashMap<u64, Vec<f32>>,
    scratch: Vec<f32>,
}

fn phi_config(m: &MetraSettings, layout: &Layout) -> MlpConfig {
    MlpConfig::new(layout.phi_dim(), m.skill_dim)
        .with_hidden(m.hidden)
        .with_layers(m.layers)
}

fn build(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    seeds: &Seeds,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    Ok(Box::new(MetraSac::new(settings.metra, spec, settings, seeds)?))
}

fn load(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    dir: &Path,
    _: ExplorerState,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    let path = dir.join("metra.json");
    if !path.exists() {
        return Err(super::missing(dir, "METRA state (metra.json)"));
    }
    let m = settings.metra;
    let layout = Layout::new(m, spec)?;
    let device = Device::flex().autodiff();
    let phi = load_module(
        phi_config(m, &layout).init(&device),
        &dir.join("metra_phi.bpk"),
    )?;
    let optim = load_optimizer(AdamConfig::new().init(), &dir.join("metra_phi_optim.bpk"))?;
    Ok(Box::new(MetraSac {
        sac: Sac::load(&dir.join("sac"))?,
        phi,
        optim,
        settings: m.clone(),
        layout,
        state: read_json(&path)?,
        device,
        positions: HashMap::new(),
        scratch: vec![],
    }))
}

impl MetraSac {
    /// A fresh explorer: SAC from stream `sac`, φ from `metra-phi`, the
    /// skills from `metra-skills`.
    pub fn new(
        m: &MetraSettings,
        spec: &EnvSpec,
        settings: &ExplorerSettings<'_>,
        seeds: &Seeds,
    ) -> Result<Self, ExplorerError> {
        m.validate()?;
        let layout = Layout::new(m, spec)?;
        let sac = Sac::new(
            layout.input_dim(),
            spec.act_dim,
            settings.sac.clone(),
            &seeds.child("sac"),
        );
        let device = Device::flex().autodiff();
        let phi = seeded(
            phi_config(m, &layout).init(&device),
            &mut seeds.rng("metra-phi"),
        );
        Ok(Self {
            sac,
            phi,
            optim: AdamConfig::new().init(),
            settings: m.clone(),
            layout,
            state: MetraState {
                skills: BTreeMap::new(),
                pending: None,
                t: 0,
                x: 0.0,
                log_lambda: m.dual_init.ln(),
                dual_moments: (0.0, 0.0),
                dual_steps: 0,
                last: MetraStats {
                    progress: f32::NAN,
                    distance: f32::NAN,
                    lambda: m.dual_init,
                },
                rng: seeds.rng("metra-skills"),
            },
            device,
            positions: HashMap::new(),
            scratch: vec![],
        })
    }

    /// The last φ update's numbers.
    pub fn last_stats(&self) -> MetraStats {
        self.state.last
    }

    /// The skill trajectory `id` of B was collected with.
    pub fn skill_of(&self, id: TrajectoryId) -> Option<&[f32]> {
        self.state.skills.get(&id.0).map(Vec::as_slice)
    }

    /// A unit vector: a standard normal draw, normalised.
    fn draw_skill(&mut self) -> Vec<f32> {
        let d = self.settings.skill_dim;
        loop {
            let z: Vec<f64> = (0..d)
                .map(|_| standard_normal(&mut self.state.rng))
                .collect();
            let norm = z.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm > 1e-12 {
                return z.iter().map(|v| (v / norm) as f32).collect();
            }
        }
    }

    /// An evaluation episode of skill `z` on `env` reset with `seed`, acting
    /// with the mean action (neither SAC's noise stream, B nor the records
    /// change): its final observation, rewards and forward position.
    pub fn skill_rollout(
        &mut self,
        env: &mut dyn Env,
        z: &[f32],
        seed: u64,
    ) -> Result<SkillEpisode, EnvError> {
        let mut obs = env.reset(seed, None)?;
        let mut x = 0.0f64;
        let mut input = Vec::new();
        let mut rewards = Vec::new();
        // The forward position reached (as `positions`), whether or not ρ sees it.
        let (velocity, dt) = (env.spec().forward_velocity, env.spec().dt);
        let mut forward = velocity.map(|_| 0.0f64);
        for t in 0..env.spec().horizon {
            if let (Some((v, dt)), true) = (self.layout.position, t > 0) {
                x += f64::from(obs[v]) * dt;
            }
            input.clear();
            self.layout.rho_input(&obs, x as f32, z, &mut input);
            let action = self.sac.act(&input, true);
            let out = env.step(&action)?;
            obs = out.obs;
            rewards.push(out.reward);
            if let (Some(f), Some(v)) = (forward.as_mut(), velocity) {
                *f += f64::from(obs[v]) * dt;
            }
            if out.terminated || out.truncated {
                break;
            }
        }
        Ok(SkillEpisode {
            final_obs: obs,
            rewards,
            forward,
        })
    }

    /// x_0..x_T of trajectory `id`, computed once.
    fn positions_of(&mut self, id: TrajectoryId, tr: &Trajectory) -> &[f32] {
        let layout = &self.layout;
        self.positions
            .entry(id.0)
            .or_insert_with(|| layout.positions(tr))
    }

    /// Forgets the records of trajectories B has evicted.
    fn prune(&mut self, buffer: &TrajectoryBuffer) {
        let Some((oldest, _)) = buffer.iter().next() else {
            return;
        };
        if self
            .state
            .skills
            .keys()
            .next()
            .is_some_and(|k| *k < oldest.0)
        {
            self.state.skills.retain(|id, _| *id >= oldest.0);
            self.positions.retain(|id, _| *id >= oldest.0);
        }
    }

    /// One Adam step on L_φ and one on ln λ for the transitions (s, s', z)
    /// (rows of φ's input and of the skills); returns each row's progress
    /// (φ(s') − φ(s))ᵀz before the step.
    fn phi_step(&mut self, states: &[f32], next: &[f32], skills: &[f32]) -> Vec<f32> {
        let n = skills.len() / self.settings.skill_dim;
        let (sd, d) = (self.layout.phi_dim(), &self.device);
        let delta = self.phi.forward(tensor2(next, n, sd, d))
            - self.phi.forward(tensor2(states, n, sd, d));
        let z = tensor2(skills, n, self.settings.skill_dim, d);
        let progress = (delta.clone() * z).sum_dim(1);
        let distance = delta.powf_scalar(2.0).sum_dim(1);
        let eps = self.settings.epsilon as f32;
        let slack = distance.clone().neg().add_scalar(1.0).clamp_max(eps);
        let lambda = self.state.log_lambda.exp();
        let loss = (progress.clone() + slack.clone().mul_scalar(lambda as f32))
            .mean()
            .neg();
        let per_row = values(progress.clone().detach());
        let slack_mean = f64::from(slack.detach().mean().into_scalar::<f32>());
        let stats = (
            progress.detach().mean().into_scalar::<f32>(),
            distance.detach().mean().into_scalar::<f32>(),
        );
        let grads = GradientsParams::from_grads(loss.backward(), &self.phi);
        self.phi = self
            .optim
            .step(self.settings.lr, self.phi.clone(), grads);
        self.dual_step(slack_mean);
        self.state.last = MetraStats {
            progress: stats.0,
            distance: stats.1,
            lambda: self.state.log_lambda.exp(),
        };
        per_row
    }

    /// Adam on ln λ for the loss ln λ · E[min(ε, 1 − ‖Δφ‖²)]: λ grows while
    /// the constraint is violated and shrinks while it holds with margin.
    fn dual_step(&mut self, gradient: f64) {
        const B1: f64 = 0.9;
        const B2: f64 = 0.999;
        let s = &mut self.state;
        s.dual_steps += 1;
        let (m, v) = &mut s.dual_moments;
        *m = B1 * *m + (1.0 - B1) * gradient;
        *v = B2 * *v + (1.0 - B2) * gradient * gradient;
        let t = s.dual_steps as i32;
        let m_hat = *m / (1.0 - B1.powi(t));
        let v_hat = *v / (1.0 - B2.powi(t));
        s.log_lambda -= self.settings.dual_lr * m_hat / (v_hat.sqrt() + 1e-8);
    }
}

impl Policy for MetraSac {
    fn reset(&mut self, _task: Task) {
        self.state.t = 0;
        self.state.x = 0.0;
        self.state.pending = Some(self.draw_skill());
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        if self.state.pending.is_none() {
            self.state.pending = Some(self.draw_skill());
        }
        if let (Some((v, dt)), true) = (self.layout.position, self.state.t > 0) {
            self.state.x += f64::from(obs[v]) * dt;
        }
        let mut input = std::mem::take(&mut self.scratch);
        input.clear();
        let z = self.state.pending.as_deref().unwrap_or_default();
        self.layout
            .rho_input(obs, self.state.x as f32, z, &mut input);
        action.copy_from_slice(&self.sac.act(&input, false));
        self.scratch = input;
        self.state.t += 1;
    }
}

impl Explorer for MetraSac {
    fn policy(&mut self) -> &mut dyn Policy {
        self
    }

    fn update(&mut self, batch: &TransitionBatch) {
        self.sac.update(batch);
    }

    fn collected(&mut self, id: TrajectoryId, _: &Trajectory) {
        self.state.t = 0;
        // The warm-up episodes never asked ρ: give them a skill anyway, so
        // every transition of B trains φ and SAC with one.
        let z = match self.state.pending.take() {
            Some(z) => z,
            None => self.draw_skill(),
        };
        self.state.skills.insert(id.0, z);
    }

    /// `metra.labels = "mean"`: B with each step's action replaced by ρ's
    /// mean action there for the trajectory's skill (ρ's input as it acted:
    /// s, x, z). No draws: the run's streams are untouched.
    fn imitation_buffer(
        &mut self,
        buffer: &TrajectoryBuffer,
    ) -> Result<Option<TrajectoryBuffer>, onedemo_core::algorithm::ComponentError> {
        if self.settings.labels != ImitationLabels::Mean {
            return Ok(None);
        }
        let mut labelled = buffer.clone();
        let mut input = Vec::new();
        for (id, tr) in buffer.iter() {
            let z = self.state.skills.get(&id.0).cloned().ok_or_else(|| {
                format!("metra.labels = \"mean\": no skill recorded for trajectory {}", id.0)
            })?;
            let xs = self.positions_of(id, tr).to_vec();
            let mut actions = Vec::with_capacity(tr.actions().len());
            for (k, x) in xs.iter().take(tr.len()).enumerate() {
                input.clear();
                self.layout.rho_input(tr.obs(k), *x, &z, &mut input);
                actions.extend_from_slice(&self.sac.act(&input, true));
            }
            labelled.set_actions(id, actions)?;
        }
        Ok(Some(labelled))
    }

    /// A batch of B's transitions: a φ step on it, then a SAC step on its
    /// METRA rewards (the diversity rewards B holds are not read).
    fn explore_step(
        &mut self,
        buffer: &TrajectoryBuffer,
        rng: &mut Rng,
        batch: usize,
    ) -> Result<(), BufferError> {
        self.prune(buffer);
        let locations = buffer.sample_locations(batch, rng)?;
        let n = locations.len();
        let (pd, d) = (self.layout.phi_dim(), self.settings.skill_dim);
        let input = self.layout.input_dim();
        let mut states = Vec::with_capacity(n * pd);
        let mut next = Vec::with_capacity(n * pd);
        let mut skills = Vec::with_capacity(n * d);
        let mut b = TransitionBatch {
            obs: Vec::with_capacity(n * input),
            actions: Vec::with_capacity(n * self.sac.act_dim()),
            rewards: Vec::with_capacity(n),
            next_obs: Vec::with_capacity(n * input),
            terminated: Vec::with_capacity(n),
        };
        for &(id, k) in &locations {
            let tr = buffer.get(id).ok_or(BufferError::UnknownId(id))?;
            let z = self
                .state
                .skills
                .get(&id.0)
                .cloned()
                .unwrap_or_else(|| vec![0.0; d]);
            let (x0, x1) = {
                let xs = self.positions_of(id, tr);
                (xs[k], xs[k + 1])
            };
            let layout = &self.layout;
            layout.phi_input(tr.obs(k), x0, &mut states);
            layout.phi_input(tr.obs(k + 1), x1, &mut next);
            skills.extend_from_slice(&z);
            layout.rho_input(tr.obs(k), x0, &z, &mut b.obs);
            layout.rho_input(tr.obs(k + 1), x1, &z, &mut b.next_obs);
            b.actions.extend_from_slice(tr.action(k));
            b.terminated
                .push(if tr.ends_terminally_at(k) { 1.0 } else { 0.0 });
        }
        let progress = self.phi_step(&states, &next, &skills);
        let bonus = self.settings.survival_bonus as f32;
        b.rewards = progress.iter().map(|p| p + bonus).collect();
        self.sac.update(&b);
        Ok(())
    }
}

impl RunExplorer for MetraSac {
    fn sac(&self) -> Option<&Sac> {
        Some(&self.sac)
    }

    fn sac_mut(&mut self) -> Option<&mut Sac> {
        Some(&mut self.sac)
    }

    fn skill_scores(
        &mut self,
        env: &mut dyn Env,
        episodes: usize,
    ) -> Result<Vec<SkillScore>, EnvError> {
        let skills = crate::skills::axis_skills(self.layout.skill_dim);
        let metric = env.spec().metric;
        crate::skills::measure(&skills, episodes, metric, &mut |z, seed| {
            self.skill_rollout(env, z, seed)
        })
    }

    fn save(&self, dir: &Path, _: &mut ExplorerState) -> Result<(), CheckpointError> {
        self.sac.save(&dir.join("sac"))?;
        save_module(&self.phi, &dir.join("metra_phi.bpk"))?;
        save_optimizer(&self.optim, &dir.join("metra_phi_optim.bpk"))?;
        write_json(&dir.join("metra.json"), &self.state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::TrainConfig;
    use onedemo_core::schedule::warmup_rollout;
    use onedemo_core::trajectory::TrajectoryParts;

    fn explorer(config: &TrainConfig, spec: &EnvSpec) -> MetraSac {
        MetraSac::new(
            &config.metra,
            spec,
            &config.explorer_settings(),
            &Seeds::new(config.seed),
        )
        .expect("explorer")
    }

    /// Mean pairwise distance between the endings of four skills.
    fn spread(endings: &[Vec<f32>]) -> f64 {
        let mut total = 0.0;
        let mut pairs = 0;
        for i in 0..endings.len() {
            for j in i + 1..endings.len() {
                let d: f32 = endings[i]
                    .iter()
                    .zip(&endings[j])
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum();
                total += f64::from(d.sqrt());
                pairs += 1;
            }
        }
        total / f64::from(pairs)
    }

    /// Issue 25 § 2: after a short METRA training on point-multi-goal, four
    /// skills (the unit directions ±x, ±y) end in clearly different places;
    /// the same four rollouts with the skill input zeroed all end in one
    /// place, so a skill ignored by ρ fails this test.
    #[test]
    fn the_skills_end_in_different_places_and_not_with_the_skill_zeroed() {
        let config = TrainConfig::default()
            .with_overrides(&[
                "explorer=\"metra\"".into(),
                "seed=1".into(),
                "sac.random_steps=1000".into(),
            ])
            .expect("config");
        let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
        let spec = env.spec().clone();
        let mut metra = explorer(&config, &spec);
        let mut fresh = explorer(&config, &spec);
        let mut buffer = TrajectoryBuffer::new(100_000);
        let schedule = config.sac.schedule();
        let seeds = Seeds::new(7);
        let mut random = onedemo_core::policy::RandomPolicy::new(seeds.rng("random"));
        let mut replay = seeds.rng("replay");
        let mut steps = 0u64;
        for episode in 0..60u64 {
            let ep = warmup_rollout(
                &mut *env,
                &mut metra,
                &mut random,
                &schedule,
                steps,
                episode,
                None,
            )
            .expect("episode");
            let len = ep.trajectory.len();
            let id = buffer.push(ep.trajectory).expect("push");
            let t = buffer.get(id).expect("t").clone();
            metra.collected(id, &t);
            schedule
                .train(len, |batch| metra.explore_step(&buffer, &mut replay, batch))
                .expect("updates");
            steps += len as u64;
        }
        let stats = metra.last_stats();
        assert!(stats.progress.is_finite() && stats.lambda.is_finite(), "{stats:?}");
        let skills = [[1.0f32, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
        let endings = |m: &mut MetraSac, env: &mut dyn Env, zero: bool| -> Vec<Vec<f32>> {
            skills
                .iter()
                .map(|z| {
                    let z = if zero { [0.0, 0.0] } else { *z };
                    let end = m.skill_rollout(env, &z, 1_000).expect("rollout");
                    end.final_obs[..2].to_vec()
                })
                .collect()
        };
        let with = spread(&endings(&mut metra, &mut *env, false));
        let without = spread(&endings(&mut metra, &mut *env, true));
        let untrained = spread(&endings(&mut fresh, &mut *env, false));
        // The arena is [-1, 1]²: trained skills end 1.6-1.8 apart on seeds
        // 1-4, an untrained ρ's 0.16 (its random weights tell the skills
        // apart a little, not by learning).
        assert!(
            with > 1.0,
            "skills end {with:.3} apart on average: {stats:?}"
        );
        assert!(untrained < 0.5, "untrained skills end {untrained:.3} apart");
        assert!(without < 1e-6, "zeroed skills end {without} apart");
        // The skills' scores (`onedemo eval`'s ρ section): the axis skills in
        // order, each the env's metric of its own mean-action episodes.
        let scores = metra.skill_scores(&mut *env, 2).expect("skill scores");
        let axes: Vec<_> = scores.iter().map(|s| s.skill.clone()).collect();
        assert_eq!(axes, skills.map(|z| z.to_vec()));
        for s in &scores {
            let mut want = 0.0;
            for k in 0..2 {
                let seed = crate::skills::SKILL_SEED_BASE + k;
                let e = metra.skill_rollout(&mut *env, &s.skill, seed).expect("rollout");
                want += spec.metric.score(&e.rewards).expect("score") / 2.0;
            }
            assert_eq!(s.score, want);
            assert!(s.length >= 1.0 && s.length <= spec.horizon as f64, "{s:?}");
        }
        assert!(
            scores.windows(2).any(|w| w[0].score != w[1].score),
            "every skill scores the same: {scores:?}"
        );
    }

    #[test]
    fn bad_settings_are_one_line_errors_naming_the_key() {
        let bad = |f: &dyn Fn(&mut MetraSettings)| {
            let mut s = MetraSettings::default();
            f(&mut s);
            s.validate().expect_err("bad settings").to_string()
        };
        assert!(bad(&|s| s.skill_dim = 0).contains("metra.skill_dim"));
        assert!(bad(&|s| s.hidden = MAX_PHI_WIDTH + 1).contains("metra.hidden"));
        assert!(bad(&|s| s.lr = f64::NAN).contains("metra.lr"));
        assert!(bad(&|s| s.epsilon = 1.0).contains("metra.epsilon"));
        assert!(bad(&|s| s.dual_init = 0.0).contains("metra.dual_init"));
        assert!(bad(&|s| s.survival_bonus = -1.0).contains("metra.survival_bonus"));
        assert!(bad(&|s| s.phi_dims = Some(vec![])).contains("metra.phi_dims"));
        assert!(bad(&|s| s.phi_dims = Some(vec![1, 1])).contains("metra.phi_dims"));
        assert!(bad(&|s| s.labels = ImitationLabels::EndingMean).contains("metra.labels"));
        assert!(MetraSettings::default().validate().is_ok());
    }

    #[test]
    fn mean_labels_are_rhos_mean_actions_for_each_trajectorys_skill() {
        let config = |labels: &str| {
            TrainConfig::default()
                .with_overrides(&[
                    "explorer=\"metra\"".into(),
                    "seed=2".into(),
                    "sac.random_steps=0".into(),
                    format!("metra.labels=\"{labels}\""),
                ])
                .expect("config")
        };
        let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
        let spec = env.spec().clone();
        let mut metra = explorer(&config("mean"), &spec);
        let mut buffer = TrajectoryBuffer::new(10_000);
        let schedule = config("mean").sac.schedule();
        let seeds = Seeds::new(3);
        let mut random = onedemo_core::policy::RandomPolicy::new(seeds.rng("random"));
        for episode in 0..3u64 {
            let ep = warmup_rollout(&mut *env, &mut metra, &mut random, &schedule, 0, episode, None)
                .expect("episode");
            let id = buffer.push(ep.trajectory).expect("push");
            let t = buffer.get(id).expect("t").clone();
            metra.collected(id, &t);
        }
        let labelled = metra
            .imitation_buffer(&buffer)
            .expect("labels")
            .expect("a labelled copy");
        let mut input = Vec::new();
        for ((id, tr), (lid, lt)) in buffer.iter().zip(labelled.iter()) {
            assert_eq!((id, tr.len(), tr.observations()), (lid, lt.len(), lt.observations()));
            let z = metra.skill_of(id).expect("skill").to_vec();
            let (mut want, mut other) = (Vec::new(), Vec::new());
            for k in 0..tr.len() {
                for (z, out) in [(z.clone(), &mut want), (z.iter().map(|v| -v).collect(), &mut other)] {
                    input.clear();
                    metra.layout.rho_input(tr.obs(k), 0.0, &z, &mut input);
                    out.extend_from_slice(&metra.sac.act(&input, true));
                }
            }
            assert_eq!(lt.actions(), &want[..], "ρ's mean actions for the skill");
            assert_ne!(lt.actions(), tr.actions(), "not the sampled actions");
            assert_ne!(lt.actions(), &other[..], "the trajectory's own skill, not another");
        }
        // "taken": B itself.
        let mut taken = explorer(&config("taken"), &spec);
        assert!(taken.imitation_buffer(&buffer).expect("labels").is_none());
        // A trajectory without a recorded skill is an error, not a guess.
        let mut stranger = explorer(&config("mean"), &spec);
        let err = stranger.imitation_buffer(&buffer).expect_err("no skills");
        assert!(err.to_string().contains("no skill recorded"), "{err}");
    }

    #[test]
    fn positions_integrate_the_declared_velocity() {
        let mut spec = onedemo_envs::entry("point-multi-goal").expect("env").spec;
        spec.forward_velocity = Some(0);
        let m = MetraSettings {
            position: true,
            ..MetraSettings::default()
        };
        let layout = Layout::new(&m, &spec).expect("layout");
        let obs: Vec<f32> = (0..3)
            .flat_map(|k| {
                let mut o = vec![0.0; spec.obs_dim];
                o[0] = k as f32;
                o
            })
            .collect();
        let tr = Trajectory::new(TrajectoryParts {
            obs_dim: spec.obs_dim,
            act_dim: spec.act_dim,
            observations: obs,
            actions: vec![0.0; 2 * spec.act_dim],
            rewards: vec![0.0; 2],
            terminated: false,
            truncated: true,
            task: Task::Empty,
        })
        .expect("trajectory");
        let dt = spec.dt as f32;
        assert_eq!(layout.positions(&tr), vec![0.0, dt, 3.0 * dt]);
        assert_eq!(layout.phi_dim(), spec.obs_dim + 1);
        // φ on x alone: `phi_dims = []`.
        let alone = MetraSettings {
            phi_dims: Some(vec![]),
            ..m.clone()
        };
        let layout = Layout::new(&alone, &spec).expect("layout");
        let mut input = vec![];
        layout.phi_input(tr.obs(2), 0.5, &mut input);
        assert_eq!(input, vec![0.5]);
        assert_eq!(layout.input_dim(), spec.obs_dim + 1 + 2);
        spec.forward_velocity = None;
        let e = Layout::new(&m, &spec).expect_err("no velocity").to_string();
        assert!(e.contains("metra.position"), "{e}");
    }
}
