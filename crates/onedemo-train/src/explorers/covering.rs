//! The scripted covering explorers (`explorer = "random_targets"`, a
//! diagnostic, issue 31 § 3; `onedemo_envs::covering`): steer to a random
//! target per episode, no learning — a buffer that covers the space evenly.
//! It steers in the env's units, behind a scaled view too.

use super::scripted::{DrawStream, Scripted};
use super::{
    ExplorerEntry, ExplorerError, ExplorerKind, ExplorerSettings, ExplorerState, RunExplorer,
};
use crate::observation::ObservationScaling;
use onedemo_core::env::EnvSpec;
use onedemo_core::policy::Policy;
use onedemo_core::seed::{Rng, Seeds};
use onedemo_core::task::Task;
use onedemo_envs::covering::{CoveringExplorer, covering_explorer};
use onedemo_envs::view::ObservationView;
use std::path::Path;

pub(super) const ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::RandomTargets,
    validate,
    build,
    load,
};

/// Its targets are in the env's own entries; a scaled view is mapped back to
/// the env's units (`InEnvUnits`), a view with entries hidden cannot be.
fn validate(settings: &ExplorerSettings<'_>, _: Option<&EnvSpec>) -> Result<(), ExplorerError> {
    if !settings.observation_hidden.is_empty() {
        return Err(ExplorerError::Invalid(
            "explorer = \"random_targets\" reads the env's own observation entries: it cannot run with observation_hidden"
                .into(),
        ));
    }
    Ok(())
}

/// A covering explorer behind a scaled view (`observation_scaling =
/// "bounds"`): it steers by the env's coordinates in metres, so each
/// observation is mapped back to them before it acts. The kept entries it
/// reads (hand, block) come before the task entries `without_task` drops,
/// so their places are the same in the view.
struct InEnvUnits {
    inner: Box<dyn CoveringExplorer>,
    view: ObservationView,
}

impl Policy for InEnvUnits {
    fn reset(&mut self, task: Task) {
        self.inner.reset(task);
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        self.inner.act(&self.view.in_env_units(obs), action);
    }
}

impl DrawStream for InEnvUnits {
    fn stream(&self) -> &Rng {
        self.inner.rng()
    }
}

/// `explorer` as the run's explorer: behind [`InEnvUnits`] when the agents'
/// view is scaled.
fn scripted(
    settings: &ExplorerSettings<'_>,
    explorer: Box<dyn CoveringExplorer>,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    if settings.observation_scaling == ObservationScaling::Raw {
        return Ok(Box::new(Scripted(explorer)));
    }
    let view = settings.view.ok_or_else(|| {
        ExplorerError::Invalid(
            "explorer = \"random_targets\" with observation_scaling = \"bounds\" needs the run's observation view"
                .into(),
        )
    })?;
    Ok(Box::new(Scripted(InEnvUnits {
        inner: explorer,
        view: view.clone(),
    })))
}

impl DrawStream for Box<dyn CoveringExplorer> {
    fn stream(&self) -> &Rng {
        self.rng()
    }
}

fn build(
    settings: &ExplorerSettings<'_>,
    _: &EnvSpec,
    seeds: &Seeds,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    let explorer = covering_explorer(settings.env, seeds.rng("random-target-explorer"))
        .ok_or_else(|| {
            ExplorerError::Invalid(format!(
                "explorer = \"random_targets\" is for the point-mass and Sawyer tasks, not `{}`",
                settings.env
            ))
        })?;
    scripted(settings, explorer)
}

fn load(
    settings: &ExplorerSettings<'_>,
    _: &EnvSpec,
    dir: &Path,
    state: ExplorerState,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    let rng = state
        .scripted
        .ok_or_else(|| super::missing(dir, "covering explorer's stream"))?;
    let explorer = covering_explorer(settings.env, rng).ok_or_else(|| ExplorerError::Mismatch {
        path: dir.display().to_string(),
        what: format!(
            "env `{}` has no covering explorer in this build",
            settings.env
        ),
    })?;
    scripted(settings, explorer)
}
