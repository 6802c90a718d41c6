//! One training run of One-Demo: Algorithm 1 (`onedemo_core::algorithm`)
//! with SAC as ρ and the Gaussian encoder + π(s, z) as the imitator,
//! evaluated by the protocol of docs/evaluation.md against its baselines, with a
//! checkpoint that resumes exactly.

mod best;
mod checkpoint;
mod evaluation;
mod film;
mod records;

pub use checkpoint::demo_fingerprint;
use evaluation::empty_report;
pub use evaluation::score_scale;
pub use records::{EvalRecord, Evaluations, PooledBcReport, References};

use crate::config::TrainConfig;
use crate::explorers::RunExplorer;
use crate::imitator::RunImitator;
use crate::learner::RunLearner;
use onedemo_core::algorithm::{IterationReport, LoopStreams, PhaseTimes, iteration};
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::demo::Demonstration;
use onedemo_core::env::{Env, EnvSpec};
use onedemo_core::seed::{Rng, Seeds};
use onedemo_sac::Sac;
use std::path::Path;

pub use crate::error::RunError;

/// A run in memory.
pub struct Run {
    config: TrainConfig,
    env: Box<dyn Env>,
    spec: EnvSpec,
    demos: Vec<Demonstration>,
    /// ρ (`crate::explorers`).
    explorer: Box<dyn RunExplorer>,
    imitator: RunImitator,
    /// How E and π learn (`imitation.learner`; `crate::learner`).
    learner: Box<dyn RunLearner>,
    buffer: TrajectoryBuffer,
    streams: LoopStreams,
    diagnostics_rng: Rng,
    iteration: usize,
    wall_s: f64,
    references: References,
    records: Vec<EvalRecord>,
    phase_times: PhaseTimes,
    pending_losses: Vec<f64>,
    last_report: Option<(f64, f64)>,
    demo_fingerprint: String,
    /// The references' env and demos when the agents see a view
    /// (`observation = "without_task"`); `None`: `env` and `demos` are theirs.
    full: Option<crate::observation::FullObservation>,
    /// The latest evaluation's strip of B (`eval.video`), with its
    /// iteration: written with the outputs, never checkpointed.
    explorer_strip: Option<(usize, onedemo_core::render::Frame)>,
}

impl Run {
    /// A fresh run: networks initialised from the master seed, the demo set
    /// loaded and checked against the env, the references evaluated.
    pub fn new(config: TrainConfig) -> Result<Self, RunError> {
        config.validate()?;
        let env = onedemo_envs::make(&config.env, config.backend)?;
        let demos = load_demos(&config, env.spec())?;
        // The protocol's settings against the demo set, before any training
        // (evaluation seeds distinct from demo seeds; enough demos per task).
        onedemo_core::evaluation::eval_seeds(&demos, &config.eval.settings())?;
        onedemo_core::evaluation::demo_groups(&demos, config.eval.demos)?;
        let fingerprint = demo_fingerprint(&demos);
        let crate::observation::Seen { env, demos, full } =
            crate::observation::observed(&observed_as(&config), env, demos)?;
        let spec = env.spec().clone();
        let seeds = Seeds::new(config.seed);
        let explorer = crate::explorers::build(
            &config.explorer_settings_behind(full.as_ref().map(|f| &f.view)),
            &spec,
            &seeds,
        )?;
        let imitator = RunImitator::new(&config, &spec, &seeds)?;
        let learner = crate::learner::build(&config, &spec, &seeds);
        let mut run = Self {
            learner,
            buffer: TrajectoryBuffer::new(config.sac.buffer_capacity),
            streams: LoopStreams::new(&seeds.child("loop")),
            diagnostics_rng: seeds.rng("diagnostics"),
            references: References {
                random: empty_report("random"),
                expert: empty_report("expert"),
                bc: empty_report("bc-1-demo"),
                demos: 0.0,
                bc_pooled: None,
            },
            config,
            env,
            spec,
            demos,
            explorer,
            imitator,
            iteration: 0,
            wall_s: 0.0,
            records: vec![],
            phase_times: PhaseTimes::default(),
            pending_losses: vec![],
            last_report: None,
            demo_fingerprint: fingerprint,
            full,
            explorer_strip: None,
        };
        run.references = run.evaluate_references(&seeds)?;
        Ok(run)
    }

    /// The resolved configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// The env's spec.
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// Env steps of GAIL's rollouts of π(s, z) (`imitation.learner =
    /// "gail"`; 0 otherwise), beyond the explorer's [`Run::env_steps`].
    pub fn gail_env_steps(&self) -> u64 {
        self.learner.env_steps()
    }

    /// Outer iterations done.
    pub fn iterations_done(&self) -> usize {
        self.iteration
    }

    /// Environment steps collected.
    pub fn env_steps(&self) -> u64 {
        self.streams.env_steps()
    }

    /// Training wall time so far.
    pub fn wall_s(&self) -> f64 {
        self.wall_s
    }

    /// The baselines' scores.
    pub fn references(&self) -> &References {
        &self.references
    }

    /// Every evaluation so far.
    pub fn records(&self) -> &[EvalRecord] {
        &self.records
    }

    /// Sets the total number of iterations (to extend a resumed run); fewer
    /// than are done is an error (the run cannot be shortened).
    pub fn set_iterations(&mut self, iterations: usize) -> Result<(), RunError> {
        if iterations < self.iteration {
            return Err(crate::config::ConfigError::Invalid(format!(
                "iterations = {iterations}, but the run has done {} already; a run can only be extended",
                self.iteration
            ))
            .into());
        }
        self.config.iterations = iterations;
        Ok(())
    }

    /// Evaluates from now on with the demo set in `dir` (checked against the
    /// env) instead of the configured one, and recomputes the references
    /// (random, expert, BC (1 demo)) on it. Training never reads demos, so
    /// this changes only what is measured: e.g. a held-out set of other reset
    /// seeds.
    pub fn use_demos(&mut self, dir: &Path) -> Result<(), RunError> {
        self.config.demos = Some(dir.to_path_buf());
        let spec = self.full.as_ref().map_or(&self.spec, |f| f.env.spec());
        let demos = load_demos(&self.config, spec)?;
        self.demo_fingerprint = demo_fingerprint(&demos);
        match &mut self.full {
            Some(f) => {
                self.demos = crate::observation::view_demos(
                    &f.view,
                    &demos,
                    &self.config.demo_source().to_string(),
                )?;
                f.demos = demos;
            }
            None => self.demos = demos,
        }
        self.references = self.evaluate_references(&Seeds::new(self.config.seed))?;
        Ok(())
    }

    /// How several demos combine at evaluation (paper Q5).
    pub fn set_combine(&mut self, combine: crate::config::MultiDemo) {
        self.config.eval.combine = combine;
    }

    /// Attaches the lockstep diagnostic (issue 24, `onedemo_sac::shadow`) to
    /// the explorer's SAC: a second copy of its networks, on `shadow.engine`,
    /// fed the same batches and noise. Only before the first iteration; an
    /// explorer without SAC is an error.
    pub fn attach_sac_shadow(&mut self, shadow: onedemo_sac::ShadowConfig) -> Result<(), RunError> {
        let seeds = Seeds::new(self.config.seed).child("sac");
        let sac = self.explorer.sac_mut().ok_or_else(|| {
            onedemo_sac::ShadowError::Invalid("this run's explorer has no SAC".into())
        })?;
        sac.attach_shadow(shadow, &seeds)?;
        Ok(())
    }

    /// The shadow's divergence records since the last call (empty without one).
    pub fn take_sac_shadow_log(&mut self) -> Vec<onedemo_sac::Divergence> {
        self.explorer
            .sac_mut()
            .map(Sac::take_shadow_log)
            .unwrap_or_default()
    }

    /// Attaches the imitation lockstep diagnostic (issue 24,
    /// `onedemo_nn::fused::shadow`): a fused copy of E and π stepped on the
    /// burn learner's batches. Only before the first iteration, on the burn
    /// imitation engine.
    ///
    /// With `control_lr_policy`, the copy is instead a second burn learner
    /// built from the same seeds with π's learning rate set to it (a few ulps
    /// from `imitation.lr_policy`: the rounding control).
    pub fn attach_imitation_shadow(
        &mut self,
        control_lr_policy: Option<f64>,
    ) -> Result<(), RunError> {
        if self.iteration > 0 {
            return Err(RunError::Imitation(
                "the imitation shadow must be attached before the first iteration".into(),
            ));
        }
        let attached = match control_lr_policy {
            None => self.imitator.main.attach_fused_shadow(),
            Some(lr) => {
                let mut config = self.config.clone();
                config.imitation.lr_policy = lr;
                let seeds = Seeds::new(config.seed);
                let copy = RunImitator::build(&config, &self.spec, &seeds, seeds.rng("z-noise"));
                self.imitator.main.attach_burn_shadow(copy.main.learner)
            }
        };
        attached.map_err(|e| RunError::Imitation(e.to_string()))
    }

    /// The imitation shadow's records since the last call.
    pub fn take_imitation_shadow_log(
        &mut self,
    ) -> Vec<onedemo_nn::fused::shadow::ImitationDivergence> {
        self.imitator.main.take_shadow_log()
    }

    /// Whether the configured iterations are done.
    pub fn finished(&self) -> bool {
        self.iteration >= self.config.iterations
    }

    /// One outer iteration of Algorithm 1.
    pub fn iterate(&mut self) -> Result<IterationReport, RunError> {
        let start = std::time::Instant::now();
        let report = iteration(
            self.env.as_mut(),
            self.explorer.as_mut(),
            &mut self.imitator,
            &mut self.buffer,
            &mut self.streams,
            &self.config.algorithm,
            &self.config.sac.schedule(),
        )
        .map_err(|source| RunError::Loop {
            iteration: self.iteration,
            source,
        })?;
        let mut report = report;
        // A learner with a phase of its own (GAIL, crate::learner) runs it
        // after the iteration; its loss is the iteration's imitation loss.
        let t = std::time::Instant::now();
        let phase = self
            .learner
            .phase(
                self.env.as_mut(),
                &self.buffer,
                &mut self.imitator,
                self.config.encoder.reads(),
            )
            .map_err(|e| RunError::Loop {
                iteration: self.iteration,
                source: onedemo_core::algorithm::LoopError::Imitator(e),
            })?;
        if let Some(loss) = phase {
            report.imitation_loss = loss;
            report.times.imitate += t.elapsed().as_secs_f64();
        }
        self.iteration += 1;
        let mut checks = vec![
            ("imitation loss", report.imitation_loss),
            ("diversity reward (mean)", report.reward_mean),
            ("diversity reward (max)", report.reward_max),
        ];
        checks.extend(self.explorer.sac().and_then(Sac::non_finite));
        checks.extend(self.learner.non_finite());
        if let Some((quantity, value)) = checks.into_iter().find(|(_, v)| !v.is_finite()) {
            return Err(RunError::NonFinite {
                iteration: self.iteration,
                quantity,
                value,
            });
        }
        self.phase_times.add(&report.times);
        self.pending_losses.push(report.imitation_loss);
        self.last_report = Some((report.reward_mean, report.reward_max));
        self.wall_s += start.elapsed().as_secs_f64();
        Ok(report)
    }

    /// Whether the protocol runs after the current iteration.
    pub fn evaluation_due(&self) -> bool {
        self.iteration.is_multiple_of(self.config.eval_every) || self.finished()
    }

    /// Whether a checkpoint is due after the current iteration.
    pub fn checkpoint_due(&self) -> bool {
        self.iteration.is_multiple_of(self.config.checkpoint_every) || self.finished()
    }
}

/// The config's observation settings, for `crate::observation`.
fn observed_as(config: &TrainConfig) -> crate::observation::Observed<'_> {
    crate::observation::Observed {
        kind: config.observation,
        scaling: config.observation_scaling,
        hidden: &config.observation_hidden,
        env: &config.env,
        backend: config.backend,
        demo_source: config.demo_source().to_string(),
    }
}

/// The configured demo set, checked against the env (never empty).
pub fn load_demos(config: &TrainConfig, spec: &EnvSpec) -> Result<Vec<Demonstration>, RunError> {
    let source = config.demo_source();
    let demos = source.load(Some(spec))?;
    if demos.is_empty() {
        return Err(RunError::NoDemos(source.to_string()));
    }
    Ok(demos)
}
