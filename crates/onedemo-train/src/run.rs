//! One training run of One-Demo: Algorithm 1 (`onedemo_core::algorithm`)
//! with SAC as ρ and the Gaussian encoder + π(s, z) as the imitator,
//! evaluated by the protocol of docs/evaluation.md against its baselines, with a
//! checkpoint that resumes exactly.

use crate::agents::{
    BcAgent, BcSettings, ContextNet, ExpertAgent, HindsightAgent, NoEncoderAgent, OneDemoAgent,
    PooledBcAgent, RandomAgent,
};
use crate::config::{ImitationEngine, ImitationLearnerKind, TrainConfig};
use crate::coverage::Endings;
use crate::diagnostics::{Diagnostics, diagnose};
use crate::explorers::{ExplorerState, RunExplorer};
use crate::gail::GailLearner;
use crate::imitator::RunImitator;
use burn::prelude::*;
use onedemo_core::algorithm::{IterationReport, LoopStreams, PhaseTimes, iteration};
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::demo::Demonstration;
use onedemo_core::env::{Env, EnvSpec};
use onedemo_core::evaluation::{EvalReport, evaluate, normalised_score};
use onedemo_core::policy::RandomPolicy;
use onedemo_core::seed::{Rng, Seeds};
use onedemo_sac::Sac;
use onedemo_sac::checkpoint::{CheckpointError, read_json, write_dir_atomically, write_json};
use onedemo_sac::conditioned::ConditionedState;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use crate::error::RunError;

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

/// The scalar state of a checkpoint.
#[derive(Serialize, Deserialize)]
struct RunState {
    config: TrainConfig,
    iteration: usize,
    wall_s: f64,
    streams: LoopStreams,
    z_noise: Rng,
    diagnostics_rng: Rng,
    references: References,
    records: Vec<EvalRecord>,
    phase_times: PhaseTimes,
    pending_losses: Vec<f64>,
    last_report: Option<(f64, f64)>,
    #[serde(default)]
    scripted_explorer: Option<Rng>,
    #[serde(default)]
    conditioned_explorer: Option<ConditionedState>,
    /// The evaluation demo set's fingerprint at the start ([`demo_fingerprint`]);
    /// absent in checkpoints from before it was recorded.
    #[serde(default)]
    demo_fingerprint: Option<String>,
}

/// A fingerprint of a demo set: CRC-32 over every demo's JSON, in order. A
/// resumed run refuses a set whose fingerprint changed (resume must equal
/// an uninterrupted run).
pub fn demo_fingerprint(demos: &[Demonstration]) -> String {
    let mut h = crc32fast::Hasher::new();
    for d in demos {
        h.update(d.to_json().unwrap_or_default().as_bytes());
    }
    format!("{} demos, crc32 {:08x}", demos.len(), h.finalize())
}

/// A run in memory.
pub struct Run {
    config: TrainConfig,
    env: Box<dyn Env>,
    spec: EnvSpec,
    demos: Vec<Demonstration>,
    /// ρ (`crate::explorers`).
    explorer: Box<dyn RunExplorer>,
    imitator: RunImitator,
    /// GAIL's π(s, z) and discriminator (`imitation.learner = "gail"`).
    gail: Option<GailLearner>,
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
        let explorer = crate::explorers::build(&config.explorer_settings(), &spec, &seeds)?;
        let imitator = RunImitator::new(&config, &spec, &seeds)?;
        let gail = (config.imitation.learner == ImitationLearnerKind::Gail).then(|| {
            GailLearner::new(
                spec.obs_dim,
                spec.act_dim,
                config.encoder.latent,
                config.gail.clone(),
                config.sac.clone(),
                &seeds.child("gail"),
            )
        });
        let mut run = Self {
            gail,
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
        };
        run.references = run.evaluate_references(&seeds)?;
        Ok(run)
    }

    fn evaluate_references(&mut self, seeds: &Seeds) -> Result<References, RunError> {
        let settings = self.config.eval.settings();
        let one = onedemo_core::evaluation::EvalSettings {
            demos: 1,
            ..settings.clone()
        };
        let (env, demos) = match &mut self.full {
            Some(f) => (f.env.as_mut(), &f.demos),
            None => (self.env.as_mut(), &self.demos),
        };
        let (random, expert) = score_scale(env, demos, &self.config.env, &one, seeds)?;
        let bc_settings = BcSettings {
            hidden: self.config.policy.hidden,
            layers: self.config.policy.layers,
            steps: self.config.baselines.bc_steps,
            lr: self.config.baselines.bc_lr,
        };
        let mut bc = BcAgent::train(demos, &bc_settings, &seeds.child("bc-1-demo"));
        let bc = evaluate(env, demos, &mut bc, &one)?;
        let bc_pooled = match settings.demos {
            0 | 1 => None,
            n => {
                let mut pooled = PooledBcAgent::new(bc_settings, seeds.child("bc-n-demos"));
                Some(PooledBcReport {
                    demos: n,
                    report: evaluate(env, demos, &mut pooled, &settings)?,
                })
            }
        };
        let demos = demos.iter().map(|d| d.meta.score).sum::<f64>() / demos.len() as f64;
        Ok(References {
            random,
            expert,
            bc,
            demos,
            bc_pooled,
        })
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
        self.gail.as_ref().map_or(0, GailLearner::env_steps)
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

    /// Evaluates from now on with `demos` demonstrations per episode,
    /// combined as `combine` (paper Q5 and §6), and re-scores the final
    /// evaluation point with them: One-Demo, no encoder and hindsight are
    /// evaluated again on the current networks, the references recomputed
    /// (BC (n demos) among them); the loss, reward and diagnostics of the
    /// point, and every earlier point of the curve, stay as recorded. With
    /// no evaluation at the current iteration, one is recorded. Training is
    /// untouched: the same networks are only measured another way.
    pub fn rescore(
        &mut self,
        demos: usize,
        combine: crate::config::MultiDemo,
    ) -> Result<(), RunError> {
        self.config.eval.demos = demos;
        self.config.eval.combine = combine;
        self.config.validate()?;
        self.references = self.evaluate_references(&Seeds::new(self.config.seed))?;
        if self.records.last().map(|r| r.iteration) != Some(self.iteration) {
            self.record_evaluation()?;
            return Ok(());
        }
        let e = self.evaluate_now(demos)?;
        let refs = &self.references;
        let last = self.records.last_mut().expect("checked above");
        last.one_demo = e.one_demo.mean;
        last.one_demo_normalised = refs.normalise(e.one_demo.mean);
        last.no_encoder = e.no_encoder.mean;
        last.no_encoder_normalised = refs.normalise(e.no_encoder.mean);
        last.hindsight = e.hindsight.mean;
        last.hindsight_normalised = refs.normalise(e.hindsight.mean);
        last.per_demo = e.one_demo.episodes.iter().map(|x| x.score).collect();
        Ok(())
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
        if let Some(g) = &mut self.gail {
            // GAIL in place of the BC step (crate::gail): its phase is the
            // iteration's imitation, its discriminator loss the loss.
            let t = std::time::Instant::now();
            let phase = g
                .phase(
                    self.env.as_mut(),
                    &self.buffer,
                    &mut self.imitator.main.learner,
                    self.config.encoder.last_k,
                )
                .map_err(|e| RunError::Loop {
                    iteration: self.iteration,
                    source: onedemo_core::algorithm::LoopError::Imitator(e),
                })?;
            report.imitation_loss = phase.discriminator_loss;
            report.times.imitate += t.elapsed().as_secs_f64();
        }
        self.iteration += 1;
        let mut checks = vec![
            ("imitation loss", report.imitation_loss),
            ("diversity reward (mean)", report.reward_mean),
            ("diversity reward (max)", report.reward_max),
        ];
        checks.extend(self.explorer.sac().and_then(Sac::non_finite));
        checks.extend(self.gail.as_ref().and_then(|g| g.sac.non_finite()));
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

    /// One-Demo's evaluation agent on the current networks (n demos per
    /// episode as configured).
    pub fn one_demo_agent(&self) -> OneDemoAgent {
        OneDemoAgent {
            encoder: self.imitator.main.learner.encoder.valid(),
            policy: match &self.gail {
                Some(g) => ContextNet::Gail(g.actor()),
                None => ContextNet::Bc(Box::new(self.imitator.main.learner.policy.valid())),
            },
            combine: self.config.eval.combine,
            last_k: self.config.encoder.last_k,
        }
    }

    /// Evaluates One-Demo and the baselines trained on B (no encoder,
    /// hindsight) now (docs/evaluation.md), with `demos` demonstrations per
    /// episode.
    pub fn evaluate_now(&mut self, demos: usize) -> Result<Evaluations, RunError> {
        let settings = onedemo_core::evaluation::EvalSettings {
            demos,
            ..self.config.eval.settings()
        };
        let mut agent = self.one_demo_agent();
        let one_demo = evaluate(self.env.as_mut(), &self.demos, &mut agent, &settings)?;
        let mut baseline = NoEncoderAgent {
            policy: self.imitator.no_encoder.policy.valid(),
            obs_dim: self.spec.obs_dim,
        };
        let no_encoder = evaluate(self.env.as_mut(), &self.demos, &mut baseline, &settings)?;
        let hindsight = match &self.imitator.hindsight {
            Some(h) => {
                let mut agent = HindsightAgent {
                    policy: h.policy.valid(),
                    combine: self.config.eval.combine,
                };
                evaluate(self.env.as_mut(), &self.demos, &mut agent, &settings)?
            }
            None => empty_report("hindsight"),
        };
        Ok(Evaluations {
            one_demo,
            no_encoder,
            hindsight,
        })
    }

    /// The diagnostics of the current buffer, encoder and policies.
    pub fn diagnostics_now(&mut self) -> Result<Diagnostics, RunError> {
        let demos: Vec<_> = self.demos.iter().map(|d| &d.trajectory).collect();
        let found = diagnose(
            &self.imitator,
            &self.buffer,
            &demos,
            &mut self.diagnostics_rng,
        )
        .map_err(|e| RunError::Diagnostics(e.to_string()))?;
        let mut d = found.diagnostics;
        if let Some(e) = self.endings() {
            let c = e.coverage();
            d.demo_nearest_end = c.demo_nearest_end;
            d.buffer_nearest_end = c.buffer_nearest_end;
            d.demos_covered = c.demos_covered;
            d.demo_z_neighbour_end = e.neighbour_distance(&found.demo_neighbours);
        }
        Ok(d)
    }

    /// The goal explorer's competence now (issue 31 § 1): its own episodes
    /// since the previous record, and `goal.competence_episodes` evaluation
    /// episodes toward goals uniform in the box (seeded by the master seed
    /// and the iteration, so they change nothing the run does next).
    pub fn competence_now(&mut self) -> Result<crate::competence::Competence, RunError> {
        let since = self.records.last().map_or(0, |r| r.episodes);
        self.explorer
            .competence(
                self.env.as_mut(),
                &Seeds::new(self.config.seed).child("goal-competence"),
                self.iteration,
                self.config.goal.competence_episodes,
                since,
            )
            .map_err(|e| RunError::Diagnostics(format!("goal competence episodes: {e}")))
    }

    /// Where B's trajectories and the demos end in the env's goal space
    /// (`None` when it declares none).
    pub fn endings(&self) -> Option<Endings> {
        let demos: Vec<_> = self.demos.iter().map(|d| &d.trajectory).collect();
        Endings::collect(&self.spec, &self.buffer, &demos)
    }

    /// Runs the protocol and records a point of the learning curve.
    pub fn record_evaluation(&mut self) -> Result<&EvalRecord, RunError> {
        let Evaluations {
            one_demo: one,
            no_encoder: none,
            hindsight,
        } = self.evaluate_now(self.config.eval.demos)?;
        let diagnostics = self.diagnostics_now()?;
        let competence = self.competence_now()?;
        let losses = std::mem::take(&mut self.pending_losses);
        let (reward_mean, reward_max) = self.last_report.unwrap_or((0.0, 0.0));
        self.records.push(EvalRecord {
            iteration: self.iteration,
            env_steps: self.env_steps(),
            wall_s: self.wall_s,
            one_demo: one.mean,
            one_demo_normalised: self.references.normalise(one.mean),
            no_encoder: none.mean,
            no_encoder_normalised: self.references.normalise(none.mean),
            hindsight: hindsight.mean,
            hindsight_normalised: self.references.normalise(hindsight.mean),
            per_demo: one.episodes.iter().map(|e| e.score).collect(),
            imitation_loss: losses.iter().sum::<f64>() / losses.len().max(1) as f64,
            reward_mean,
            reward_max,
            alpha: self.explorer.sac().map_or(f64::NAN, Sac::alpha),
            diagnostics,
            episodes: self.streams.episodes(),
            competence,
            phase_times: self.phase_times,
        });
        Ok(self.records.last().expect("just pushed"))
    }

    /// Writes the whole state into `dir` (replacing a previous checkpoint
    /// only once the new one is complete).
    pub fn save(&self, dir: &Path) -> Result<(), RunError> {
        write_dir_atomically(dir, |tmp| {
            let mut explorer = ExplorerState::default();
            self.explorer.save(tmp, &mut explorer)?;
            self.imitator.save(tmp)?;
            if let Some(g) = &self.gail {
                g.save(&tmp.join("gail"))?;
            }
            write_json(&tmp.join("buffer.json"), &self.buffer.snapshot())?;
            write_json(
                &tmp.join("state.json"),
                &RunState {
                    config: self.config.clone(),
                    iteration: self.iteration,
                    wall_s: self.wall_s,
                    streams: self.streams.clone(),
                    z_noise: self.imitator.main.learner.rng().clone(),
                    diagnostics_rng: self.diagnostics_rng.clone(),
                    references: self.references.clone(),
                    records: self.records.clone(),
                    phase_times: self.phase_times,
                    pending_losses: self.pending_losses.clone(),
                    last_report: self.last_report,
                    scripted_explorer: explorer.scripted,
                    conditioned_explorer: explorer.conditioned,
                    demo_fingerprint: Some(self.demo_fingerprint.clone()),
                },
            )
        })?;
        Ok(())
    }

    /// Restores a run saved by [`Run::save`]; it continues exactly as the
    /// saved one would have. A checkpoint interrupted between its two
    /// renames is found under its `.old` name; every file is checked against
    /// the checkpoint's manifest (a corrupt file is a typed error naming it).
    pub fn load(dir: &Path) -> Result<Self, RunError> {
        let dir = &onedemo_sac::checkpoint::open_checkpoint(dir)?;
        let path = dir.join("state.json");
        let raw: serde_json::Value = read_json(&path)?;
        // A checkpoint written before a key existed ran on burn, whatever
        // today's default engine is (issue 24 made the fused engines default).
        let legacy_sac = raw.pointer("/config/sac/engine").is_none();
        let legacy_imitation = raw.pointer("/config/imitation/engine").is_none();
        let mut state: RunState =
            serde_json::from_value(raw).map_err(|e| CheckpointError::Json {
                path: path.clone(),
                what: e.to_string(),
            })?;
        if legacy_sac {
            state.config.sac.engine = onedemo_sac::Engine::Burn;
        }
        if legacy_imitation {
            state.config.imitation.engine = ImitationEngine::Burn;
        }
        let config = state.config;
        let env = onedemo_envs::make(&config.env, config.backend)?;
        let demos = load_demos(&config, env.spec())?;
        let fingerprint = demo_fingerprint(&demos);
        if let Some(saved) = state.demo_fingerprint.filter(|f| *f != fingerprint) {
            return Err(RunError::Mismatch {
                path: config.demo_source().to_string(),
                what: format!(
                    "the demo set changed since the run started ({saved} then, {fingerprint} now): \
                     restore it, or start a new run"
                ),
            });
        }
        let crate::observation::Seen { env, demos, full } =
            crate::observation::observed(&observed_as(&config), env, demos)?;
        let spec = env.spec().clone();
        let explorer = crate::explorers::load(
            &config.explorer_settings(),
            &spec,
            dir,
            ExplorerState {
                scripted: state.scripted_explorer,
                conditioned: state.conditioned_explorer,
            },
        )?;
        let imitator = RunImitator::load(&config, &spec, dir, state.z_noise)?;
        let gail = match config.imitation.learner {
            ImitationLearnerKind::Gail => Some(GailLearner::load(
                &dir.join("gail"),
                spec.obs_dim,
                spec.act_dim,
                config.encoder.latent,
                config.gail.clone(),
            )?),
            ImitationLearnerKind::Bc => None,
        };
        let buffer =
            TrajectoryBuffer::restore(read_json(&dir.join("buffer.json"))?).map_err(|e| {
                RunError::Mismatch {
                    path: dir.join("buffer.json").display().to_string(),
                    what: e.to_string(),
                }
            })?;
        Ok(Self {
            config,
            env,
            spec,
            demos,
            explorer,
            imitator,
            gail,
            buffer,
            streams: state.streams,
            diagnostics_rng: state.diagnostics_rng,
            iteration: state.iteration,
            wall_s: state.wall_s,
            references: state.references,
            records: state.records,
            phase_times: state.phase_times,
            pending_losses: state.pending_losses,
            last_report: state.last_report,
            demo_fingerprint: fingerprint,
            full,
        })
    }
}

/// The config's observation settings, for `crate::observation`.
fn observed_as(config: &TrainConfig) -> crate::observation::Observed<'_> {
    crate::observation::Observed {
        kind: config.observation,
        scaling: config.observation_scaling,
        env: &config.env,
        backend: config.backend,
        demo_source: config.demo_source().to_string(),
    }
}

/// The two ends of the normalised score (docs/evaluation.md): uniform random
/// actions (stream `eval-random` of the run's seeds) and the env's expert
/// told the demo's task, on the protocol's episodes. One-Demo's runs and the
/// RL baseline ([`crate::rl_baseline`]) share it, so their scores are
/// normalised alike.
pub(crate) fn score_scale(
    env: &mut dyn Env,
    demos: &[Demonstration],
    env_id: &str,
    settings: &onedemo_core::evaluation::EvalSettings,
    seeds: &Seeds,
) -> Result<(EvalReport, EvalReport), RunError> {
    let mut random = RandomAgent {
        policy: RandomPolicy::new(seeds.rng("eval-random")),
    };
    let random = evaluate(env, demos, &mut random, settings)?;
    let mut expert = ExpertAgent { env: env_id.into() };
    let expert = evaluate(env, demos, &mut expert, settings)?;
    Ok((random, expert))
}

/// The configured demo set, checked against the env (never empty).
pub(crate) fn load_demos(
    config: &TrainConfig,
    spec: &EnvSpec,
) -> Result<Vec<Demonstration>, RunError> {
    let source = config.demo_source();
    let demos = source.load(Some(spec))?;
    if demos.is_empty() {
        return Err(RunError::NoDemos(source.to_string()));
    }
    Ok(demos)
}

fn empty_report(agent: &str) -> EvalReport {
    EvalReport {
        agent: agent.into(),
        episodes: vec![],
        mean: f64::NAN,
    }
}
