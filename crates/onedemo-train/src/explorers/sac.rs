//! The paper's explorer (`explorer = "sac"`): SAC on s alone, trained on
//! the relabelled diversity reward (Alg. 1 line 12). With `time_fraction`
//! its input gains t/T, which makes it a conditioned SAC
//! ([`super::conditioned`]).

use super::{
    ExplorerEntry, ExplorerError, ExplorerKind, ExplorerSettings, ExplorerState, RunExplorer,
};
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::env::EnvSpec;
use onedemo_core::seed::Seeds;
use onedemo_sac::Sac;
use std::path::Path;

pub(super) const ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::Sac,
    validate: super::no_checks,
    build,
    load,
};

fn build(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    seeds: &Seeds,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    let inputs = super::conditioned::inputs(settings, spec)?;
    if !inputs.is_plain() {
        return Ok(super::conditioned::build_with(
            inputs, settings, spec, seeds,
        ));
    }
    Ok(Box::new(Sac::new(
        spec.obs_dim,
        spec.act_dim,
        settings.sac.clone(),
        &seeds.child("sac"),
    )))
}

fn load(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    dir: &Path,
    state: ExplorerState,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    if state.conditioned.is_some() {
        return super::conditioned::load_with(settings, spec, dir, state);
    }
    Ok(Box::new(Sac::load(&dir.join("sac"))?))
}

impl RunExplorer for Sac {
    fn sac(&self) -> Option<&Sac> {
        Some(self)
    }

    fn sac_mut(&mut self) -> Option<&mut Sac> {
        Some(self)
    }

    fn save(&self, dir: &Path, _: &mut ExplorerState) -> Result<(), CheckpointError> {
        Sac::save(self, &dir.join("sac"))
    }
}
