//! One-Demo's [`Run`] as a [`Training`]: a unit is an outer iteration of
//! Algorithm 1; the checkpoint holds the records, so the outputs
//! ([`crate::run_dir::write_outputs`]) are rebuilt from it.

use crate::config::TrainConfig;
use crate::error::RunError;
use crate::run::Run;
use crate::run_dir::{RunDir, to_json, write, write_outputs};
use crate::training::{Progress, Training};
use std::path::Path;

/// Writes everything a run directory holds of `run` — config.toml,
/// references.json, the checkpoint and the outputs — e.g. after
/// [`Run::rescore`] changed how it is measured.
pub fn write_state(dir: &RunDir, run: &Run) -> Result<(), RunError> {
    write(&dir.config(), run.config().to_toml().as_bytes())?;
    let refs = dir.root.join("references.json");
    write(&refs, &to_json(&refs, run.references(), true)?)?;
    run.save(&dir.checkpoint())?;
    write_outputs(dir, run)
}

/// One-Demo on disk: a unit is an outer iteration of Algorithm 1; the
/// checkpoint holds the records, so the outputs are rebuilt from it.
impl Training for Run {
    type Config = TrainConfig;

    fn check_fresh(config: &TrainConfig, dir: &RunDir) -> Result<(), RunError> {
        config.validate()?;
        // `.checkpoint.old` counts: it is the last good state of a save
        // that stopped between its renames.
        if onedemo_core::checkpoint::last_complete(&dir.checkpoint()).is_some() {
            return Err(RunError::Mismatch {
                path: dir.root.display().to_string(),
                what: "already holds a run; resume it or choose another directory".into(),
            });
        }
        crate::run_dir::check_fresh_run_dir(dir)
    }

    fn create(config: TrainConfig, dir: &RunDir) -> Result<Self, RunError> {
        // Again under the lock: another process may have started since.
        Self::check_fresh(&config, dir)?;
        // Built before anything is written: what only the construction checks
        // (the demo set, an explorer's own settings) fails with the directory
        // as it was.
        let run = Run::new(config)?;
        std::fs::create_dir_all(&dir.root).map_err(|source| RunError::Output {
            path: dir.root.clone(),
            source,
        })?;
        // A best/ here is that of a run that stopped before its first
        // checkpoint, which this one replaces: it must not pass for this run's.
        for stale in [
            dir.best(),
            dir.root.join(".best.old"),
            dir.root.join(".best.partial"),
        ] {
            if stale.exists() {
                std::fs::remove_dir_all(&stale).map_err(|source| RunError::Output {
                    path: stale.clone(),
                    source,
                })?;
            }
        }
        write(&dir.config(), run.config().to_toml().as_bytes())?;
        let refs = dir.root.join("references.json");
        write(&refs, &to_json(&refs, run.references(), true)?)?;
        Ok(run)
    }

    fn resume(dir: &RunDir, total: Option<u64>) -> Result<Self, RunError> {
        let mut run = Run::load(&dir.checkpoint())?;
        if let Some(n) = total {
            run.set_iterations(usize::try_from(n).unwrap_or(usize::MAX))?;
            write(&dir.config(), run.config().to_toml().as_bytes())?;
        }
        Ok(run)
    }

    fn progress(&self) -> Progress {
        Progress {
            done: self.iterations_done() as u64,
            total: self.config().iterations as u64,
            unit: "iterations",
            env_steps: self.env_steps(),
        }
    }

    fn finished(&self) -> bool {
        Run::finished(self)
    }

    fn step(&mut self) -> Result<(), RunError> {
        let report = self.iterate()?;
        let t = &report.times;
        tracing::info!(
            iteration = self.iterations_done(),
            env_steps = self.env_steps(),
            loss = report.imitation_loss,
            reward_mean = report.reward_mean,
            collect_s = t.collect,
            imitate_s = t.imitate,
            relabel_s = t.relabel,
            explore_s = t.explore,
            "iteration"
        );
        Ok(())
    }

    fn evaluation_due(&self) -> bool {
        Run::evaluation_due(self)
    }

    fn record_evaluation(&mut self) -> Result<(), RunError> {
        Run::record_evaluation(self).map(|_| ())
    }

    fn has_records(&self) -> bool {
        !self.records().is_empty()
    }

    fn checkpoint_due(&self) -> bool {
        Run::checkpoint_due(self)
    }

    fn save(&self, dir: &Path) -> Result<(), RunError> {
        Run::save(self, dir)
    }

    fn write_outputs(&self, dir: &RunDir) -> Result<(), RunError> {
        // After each record (and on resume, when the checkpoint was taken at
        // the best record and the copy may not have been).
        self.keep_best(dir)?;
        write_outputs(dir, self)
    }

    fn evaluation_line(&self) -> Option<String> {
        let e = self.records().last()?;
        Some(format!(
            "iteration {}/{} ({} env steps, {:.0} s): one-demo {:.4} (normalised {:.2}), no encoder {:.4}, imitation loss {:.4}, μ spread {:.3}",
            e.iteration,
            self.config().iterations,
            e.env_steps,
            e.wall_s,
            e.one_demo,
            e.one_demo_normalised,
            e.no_encoder,
            e.imitation_loss,
            e.diagnostics.mean_spread
        ))
    }
}
