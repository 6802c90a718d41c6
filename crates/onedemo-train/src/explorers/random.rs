//! Uniformly random actions, no learning (`explorer = "random"`): Fig. 5's
//! "random" collection.

use super::{
    ExplorerEntry, ExplorerError, ExplorerKind, ExplorerSettings, ExplorerState, RunExplorer,
};
use onedemo_core::algorithm::Explorer;
use onedemo_core::buffer::{BufferError, TrajectoryBuffer, TransitionBatch};
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::env::EnvSpec;
use onedemo_core::policy::{Policy, RandomPolicy};
use onedemo_core::seed::{Rng, Seeds};
use std::path::Path;

pub(super) const ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::Random,
    validate: super::curious::no_time_fraction,
    build,
    load,
};

/// The random explorer: its draws from stream `random-explorer`.
struct RandomExplorer(RandomPolicy);

fn build(
    _: &ExplorerSettings<'_>,
    _: &EnvSpec,
    seeds: &Seeds,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    Ok(Box::new(RandomExplorer(RandomPolicy::new(
        seeds.rng("random-explorer"),
    ))))
}

fn load(
    _: &ExplorerSettings<'_>,
    _: &EnvSpec,
    dir: &Path,
    state: ExplorerState,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    let rng: Rng = state
        .scripted
        .ok_or_else(|| super::missing(dir, "random explorer's stream"))?;
    Ok(Box::new(RandomExplorer(RandomPolicy::new(rng))))
}

impl Explorer for RandomExplorer {
    fn policy(&mut self) -> &mut dyn Policy {
        &mut self.0
    }

    fn update(&mut self, _: &TransitionBatch) {}

    /// It learns nothing: no batches are drawn.
    fn explore_step(
        &mut self,
        _: &TrajectoryBuffer,
        _: &mut Rng,
        _: usize,
    ) -> Result<(), BufferError> {
        Ok(())
    }
}

impl RunExplorer for RandomExplorer {
    fn save(&self, _: &Path, state: &mut ExplorerState) -> Result<(), CheckpointError> {
        state.scripted = Some(self.0.rng().clone());
        Ok(())
    }
}
