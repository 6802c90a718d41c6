//! The protocol of docs/evaluation.md on a run: the references (random,
//! expert, BC), One-Demo and the baselines trained on B, the diagnostics and
//! the goal explorer's competence, recorded as points of the curve.

use super::{EvalRecord, Evaluations, PooledBcReport, References, Run};
use crate::agents::{
    BcAgent, BcSettings, ExpertAgent, HindsightAgent, NoEncoderAgent, OneDemoAgent, PooledBcAgent,
    RandomAgent,
};
use crate::coverage::Endings;
use crate::diagnostics::{Diagnostics, diagnose};
use crate::error::RunError;
use crate::locomotion::Locomotion;
use burn::prelude::*;
use onedemo_core::demo::Demonstration;
use onedemo_core::env::Env;
use onedemo_core::evaluation::{EvalReport, evaluate};
use onedemo_core::policy::RandomPolicy;
use onedemo_core::seed::Seeds;
use onedemo_sac::Sac;

impl Run {
    pub(super) fn evaluate_references(&mut self, seeds: &Seeds) -> Result<References, RunError> {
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

    /// The spec of the env itself (what demonstration files hold), which
    /// differs from [`Run::spec`] when the agents see a view of it
    /// (`observation = "without_task"` or scaled observations).
    pub fn env_spec(&self) -> &onedemo_core::env::EnvSpec {
        self.full.as_ref().map_or(&self.spec, |f| f.env.spec())
    }

    /// The view the agents see the env through, if any.
    pub fn observation_view(&self) -> Option<&onedemo_envs::view::ObservationView> {
        self.full.as_ref().map(|f| &f.view)
    }

    /// One-Demo's evaluation agent on the current networks (n demos per
    /// episode as configured).
    pub fn one_demo_agent(&self) -> OneDemoAgent {
        OneDemoAgent {
            encoder: self.imitator.main.learner.encoder.valid(),
            policy: self.learner.context_net(&self.imitator),
            combine: self.config.eval.combine,
            reads: self.config.encoder.reads(),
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
            policy: self.imitator.baselines.no_encoder.policy.valid(),
            obs_dim: self.spec.obs_dim,
        };
        let no_encoder = evaluate(self.env.as_mut(), &self.demos, &mut baseline, &settings)?;
        let hindsight = match &self.imitator.baselines.hindsight {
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

    /// Episodes collected by the previous record (0 before the first): what
    /// "since the last record" counts from.
    fn episodes_at_last_record(&self) -> u64 {
        self.records.last().map_or(0, |r| r.episodes)
    }

    /// The goal explorer's competence now (issue 31 § 1): its own episodes
    /// since the previous record, and `goal.competence_episodes` evaluation
    /// episodes toward goals uniform in the box (seeded by the master seed
    /// and the iteration, so they change nothing the run does next).
    pub fn competence_now(&mut self) -> Result<crate::competence::Competence, RunError> {
        let since = self.episodes_at_last_record();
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

    /// What ρ's axis skills score under the env's metric, `episodes` each
    /// with the mean action (empty for an explorer without skills; reset
    /// with seeds of their own, so they change nothing the run does next).
    pub fn skill_scores_now(
        &mut self,
        episodes: usize,
    ) -> Result<Vec<crate::skills::SkillScore>, RunError> {
        self.explorer
            .skill_scores(self.env.as_mut(), episodes)
            .map_err(|e| RunError::Diagnostics(format!("skill episodes: {e}")))
    }

    /// Where B's trajectories and the demos end in the env's goal space
    /// (`None` when it declares none).
    pub fn endings(&self) -> Option<Endings> {
        let demos: Vec<_> = self.demos.iter().map(|d| &d.trajectory).collect();
        Endings::collect(&self.spec, &self.buffer, &demos)
    }

    /// B's forward positions against the demos' (`None` on an env that
    /// declares no forward velocity).
    pub fn positions_chart(&self) -> Option<crate::plot::Chart> {
        let demos: Vec<_> = self.demos.iter().map(|d| &d.trajectory).collect();
        let title = format!(
            "{}: forward position of B's trajectories (iteration {})",
            self.config.env, self.iteration
        );
        crate::locomotion::positions_chart(&self.spec, &self.buffer, &demos, &title)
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
        let since = self.episodes_at_last_record();
        let locomotion = Locomotion::measure(&self.spec, &self.buffer, since);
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
            locomotion,
            phase_times: self.phase_times,
        });
        if self.config.eval.video {
            self.explorer_strip = self.film_explorer()?.map(|f| (self.iteration, f));
        }
        Ok(self.records.last().expect("just pushed"))
    }
}

/// The two ends of the normalised score (docs/evaluation.md): uniform random
/// actions (stream `eval-random` of the run's seeds) and the env's expert
/// told the demo's task, on the protocol's episodes. One-Demo's runs and the
/// RL baseline ([`crate::rl_baseline`]) share it, so their scores are
/// normalised alike.
pub fn score_scale(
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

pub(super) fn empty_report(agent: &str) -> EvalReport {
    EvalReport {
        agent: agent.into(),
        episodes: vec![],
        mean: f64::NAN,
    }
}
