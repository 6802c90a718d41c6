//! Uniformly random actions, no learning (`explorer = "random"`): Fig. 5's
//! "random" collection.

use super::scripted::{DrawStream, Scripted};
use super::{
    ExplorerEntry, ExplorerError, ExplorerKind, ExplorerSettings, ExplorerState, RunExplorer,
};
use onedemo_core::env::EnvSpec;
use onedemo_core::policy::RandomPolicy;
use onedemo_core::seed::{Rng, Seeds};
use std::path::Path;

pub(super) const ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::Random,
    validate: super::no_time_fraction,
    build,
    load,
};

impl DrawStream for RandomPolicy {
    fn stream(&self) -> &Rng {
        self.rng()
    }
}

fn build(
    _: &ExplorerSettings<'_>,
    _: &EnvSpec,
    seeds: &Seeds,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    // Its draws from stream `random-explorer`.
    Ok(Box::new(Scripted(RandomPolicy::new(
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
    Ok(Box::new(Scripted(RandomPolicy::new(rng))))
}
