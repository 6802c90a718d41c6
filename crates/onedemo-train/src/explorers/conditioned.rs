//! The conditioned SAC explorers: SAC whose input holds more than s
//! (`onedemo_sac::conditioned`) — the goal explorer (`explorer =
//! "goal_sac"`: a goal of the env's goal space per episode, hindsight
//! relabelling), the latent explorer (`explorer = "latent_sac"`: a latent c
//! per episode, rewarded by how well E recovers it, DIAYN), and the paper's
//! SAC with the time fraction t/T (`time_fraction = true`).

use super::{
    ExplorerEntry, ExplorerError, ExplorerKind, ExplorerSettings, ExplorerState, RunExplorer,
};
use crate::competence::Competence;
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::diversity::RewardNormalisation;
use onedemo_core::env::{Env, EnvError, EnvSpec};
use onedemo_core::reward::DiversityReward;
use onedemo_core::seed::Seeds;
use onedemo_sac::Sac;
use onedemo_sac::conditioned::{ConditionedInputs, ConditionedSac};
use std::path::Path;

pub(super) const GOAL_ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::GoalSac,
    validate: validate_goal,
    build,
    load: load_with,
};

pub(super) const LATENT_ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::LatentSac,
    validate: validate_latent,
    build,
    load: load_with,
};

/// The goal explorer needs a goal space (and, for relative goals, its
/// moving reference).
fn validate_goal(
    settings: &ExplorerSettings<'_>,
    spec: Option<&EnvSpec>,
) -> Result<(), ExplorerError> {
    let Some(spec) = spec else { return Ok(()) };
    if spec.goal_space.is_empty() {
        return Err(ExplorerError::Invalid(format!(
            "explorer = \"goal_sac\" needs a goal space, and env `{}` declares none",
            settings.env
        )));
    }
    if settings.goal.relative && spec.goal_reference.len() != spec.goal_space.len() {
        return Err(ExplorerError::Invalid(format!(
            "goal.relative = true needs a moving reference of the goal space, and env `{}` declares none",
            settings.env
        )));
    }
    Ok(())
}

/// The latent explorer's terminal reward is a log-density of its own: no
/// prefix rewards, and no normalisation that flips its sign.
fn validate_latent(
    settings: &ExplorerSettings<'_>,
    _: Option<&EnvSpec>,
) -> Result<(), ExplorerError> {
    let l = settings.algorithm;
    if matches!(l.reward, DiversityReward::PrefixKl { .. }) {
        return Err(ExplorerError::Invalid(
            "explorer = \"latent_sac\" has a terminal reward of its own; \
             loop.reward.kind = \"prefix_kl\" cannot be used with it"
                .into(),
        ));
    }
    if l.normalisation == RewardNormalisation::DivideByMean {
        return Err(ExplorerError::Invalid(
            "loop.normalisation = \"divide_by_mean\" would flip the sign of \
             latent_sac's rewards (log-densities, usually negative): use none, \
             standardise or rank"
                .into(),
        ));
    }
    Ok(())
}

/// What the SAC explorer's input holds beyond s (time fraction, goal, latent).
pub(super) fn inputs(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
) -> Result<ConditionedInputs, ExplorerError> {
    let goal = (settings.kind == ExplorerKind::GoalSac).then(|| settings.goal.clone());
    let mut inputs = ConditionedInputs::new(spec, settings.time_fraction, goal)
        .map_err(|e| ExplorerError::Invalid(e.0))?;
    if settings.kind == ExplorerKind::LatentSac {
        inputs = inputs
            .with_latent(settings.latent_dim, settings.latent.clone())
            .map_err(|e| ExplorerError::Invalid(e.0))?;
    }
    Ok(inputs)
}

fn build(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    seeds: &Seeds,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    Ok(build_with(inputs(settings, spec)?, settings, spec, seeds))
}

/// A conditioned SAC on `inputs`: SAC from stream `sac`, the goals' or
/// latents' draws from `conditioned-explorer`.
pub(super) fn build_with(
    inputs: ConditionedInputs,
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    seeds: &Seeds,
) -> Box<dyn RunExplorer> {
    let sac = Sac::new(
        inputs.input_dim(),
        spec.act_dim,
        settings.sac.clone(),
        &seeds.child("sac"),
    );
    Box::new(ConditionedSac::new(
        sac,
        inputs,
        seeds.rng("conditioned-explorer"),
    ))
}

pub(super) fn load_with(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    dir: &Path,
    state: ExplorerState,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    let saved = state
        .conditioned
        .ok_or_else(|| super::missing(dir, "conditioned explorer's state"))?;
    let sac = Sac::load(&dir.join("sac"))?;
    // The stream is overwritten by the saved one.
    let mut c = ConditionedSac::new(sac, inputs(settings, spec)?, Seeds::new(0).rng("unused"));
    c.restore(saved);
    Ok(Box::new(c))
}

impl RunExplorer for ConditionedSac {
    fn sac(&self) -> Option<&Sac> {
        Some(&self.sac)
    }

    fn sac_mut(&mut self) -> Option<&mut Sac> {
        Some(&mut self.sac)
    }

    fn save(&self, dir: &Path, state: &mut ExplorerState) -> Result<(), CheckpointError> {
        self.sac.save(&dir.join("sac"))?;
        state.conditioned = Some(self.state());
        Ok(())
    }

    fn competence(
        &mut self,
        env: &mut dyn Env,
        seeds: &Seeds,
        iteration: usize,
        episodes: usize,
        since: u64,
    ) -> Result<Competence, EnvError> {
        crate::competence::measure(self, env, seeds, iteration, episodes, since)
    }
}
