//! The scripted covering explorers (`explorer = "random_targets"`, a
//! diagnostic, issue 31 § 3; `onedemo_envs::covering`): steer to a random
//! target per episode, no learning — a buffer that covers the space evenly.

use super::scripted::{DrawStream, Scripted};
use super::{
    ExplorerEntry, ExplorerError, ExplorerKind, ExplorerSettings, ExplorerState, RunExplorer,
};
use crate::observation::ObservationScaling;
use onedemo_core::env::EnvSpec;
use onedemo_core::seed::{Rng, Seeds};
use onedemo_envs::covering::{CoveringExplorer, covering_explorer};
use std::path::Path;

pub(super) const ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::RandomTargets,
    validate,
    build,
    load,
};

/// Its targets are in the env's own units and entries.
fn validate(settings: &ExplorerSettings<'_>, _: Option<&EnvSpec>) -> Result<(), ExplorerError> {
    if settings.observation_scaling == ObservationScaling::Bounds {
        return Err(ExplorerError::Invalid(
            "explorer = \"random_targets\" reads the env's own units: it cannot run with observation_scaling = \"bounds\""
                .into(),
        ));
    }
    if !settings.observation_hidden.is_empty() {
        return Err(ExplorerError::Invalid(
            "explorer = \"random_targets\" reads the env's own observation entries: it cannot run with observation_hidden"
                .into(),
        ));
    }
    Ok(())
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
    Ok(Box::new(Scripted(explorer)))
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
    Ok(Box::new(Scripted(explorer)))
}
