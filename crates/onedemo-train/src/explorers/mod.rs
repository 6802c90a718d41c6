//! ρ, Algorithm 1's explorer, as a component of a run: each explorer owns
//! its settings check, its construction from (settings, spec, seeds), its
//! checkpoint and its errors, in its own file; one line of `explorers!`
//! declares its file, its [`ExplorerKind`] and its [`REGISTRY`] entry. A
//! run holds a `Box<dyn RunExplorer>` and never asks which one it is.
//!
//! ## Adding an explorer
//! 1. One file here: a type implementing core's
//!    [`Explorer`](onedemo_core::algorithm::Explorer) (Algorithm 1's calls)
//!    and [`RunExplorer`] (checkpoint; SAC inside, if any), and an
//!    [`ExplorerEntry`] named `ENTRY` with its `validate`, `build` and `load`.
//! 2. One line in the `explorers!` list below: `mod file { Kind => ENTRY }`
//!    (the kind's config name is its snake case, `explorer = "kind"`).
//!
//! Its settings come through [`ExplorerSettings`], a borrowed view of the
//! run's config (the explorers' sections live in `onedemo_sac`), so this
//! module depends on no other file of the run.

/// Declares each explorer's file, its [`ExplorerKind`] variant and its
/// [`REGISTRY`] line from one line per explorer: a kind cannot lack its
/// entry, nor an entry its kind.
macro_rules! explorers {
    ($( mod $file:ident { $( $(#[$meta:meta])* $kind:ident => $entry:ident ),+ $(,)? } )+) => {
        $( mod $file; )+

        /// Who collects B's trajectories (`explorer`).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum ExplorerKind {
            $( $( $(#[$meta])* $kind, )+ )+
        }

        impl ExplorerKind {
            /// Every kind, in the registry's order.
            pub const ALL: &[ExplorerKind] = &[$( $( ExplorerKind::$kind, )+ )+];
        }

        /// Every explorer's entry points, in the order of `explorers!`.
        pub const REGISTRY: &[ExplorerEntry] = &[$( $( $file::$entry, )+ )+];
    };
}

explorers! {
    mod sac {
        /// SAC on the diversity reward (the paper).
        #[default]
        Sac => ENTRY
    }
    mod conditioned {
        /// SAC conditioned on a goal in the env's goal space, drawn from B's
        /// rarely reached endings and rewarded for reaching it, with hindsight
        /// relabelling (`onedemo_sac::conditioned`): learned coverage.
        GoalSac => GOAL_ENTRY,
        /// SAC conditioned on a latent c drawn per episode and rewarded by how
        /// well the encoder recovers c from the trajectory (DIAYN with E as the
        /// discriminator; `onedemo_sac::conditioned`).
        LatentSac => LATENT_ENTRY,
    }
    mod curious {
        /// SAC on a curiosity bonus (ICM, Pathak et al. 2017), optionally mixed
        /// with the diversity reward (`[icm]`; `onedemo_sac::curious`): the
        /// explorer of Fig. 3's One-Shot Imitation + ICM and Fig. 5's "ICM" and
        /// "diversity + ICM".
        IcmSac => ENTRY
    }
    mod metra {
        /// SAC conditioned on a unit skill z per episode, rewarded by the
        /// progress (φ(s') − φ(s))ᵀz in a representation φ whose consecutive
        /// states are at most 1 apart (METRA, Park et al. 2024; `[metra]`).
        Metra => ENTRY
    }
    mod random {
        /// Uniformly random actions, no learning: Fig. 5's "random" collection.
        Random => ENTRY
    }
    mod covering {
        /// Diagnostic, point and Sawyer tasks: a scripted covering explorer, no
        /// learning (`onedemo_envs::covering`): on the point tasks PD to a
        /// uniformly random target per episode; on Sawyer Reach steer to a
        /// random target in the workspace, on Sawyer Pick approach a random
        /// point near the block and close from a random step. Tests the
        /// encoder and π on a buffer that covers the space evenly.
        RandomTargets => ENTRY
    }
}

pub use metra::{MAX_PHI_WIDTH, MetraSac, MetraSettings, MetraStats};

/// What the scripted explorers share (not an explorer itself).
mod scripted;

use crate::competence::Competence;
use crate::observation::ObservationScaling;
use onedemo_core::algorithm::{Explorer, LoopConfig};
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::env::{Env, EnvError, EnvSpec};
use onedemo_core::seed::{Rng, Seeds};
use onedemo_sac::conditioned::{ConditionedState, GoalConfig, LatentConfig};
use onedemo_sac::curious::IcmSettings;
use onedemo_sac::{Sac, SacConfig};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A built or restored explorer, or why not.
pub type Built = Result<Box<dyn RunExplorer>, ExplorerError>;

/// An explorer's entry points.
pub struct ExplorerEntry {
    /// The config name it answers to.
    pub kind: ExplorerKind,
    /// Checks the settings it reads (the env's spec where the env is known).
    pub validate: fn(&ExplorerSettings<'_>, Option<&EnvSpec>) -> Result<(), ExplorerError>,
    /// A fresh explorer: networks and streams from the run's seeds.
    pub build: fn(&ExplorerSettings<'_>, &EnvSpec, &Seeds) -> Built,
    /// The explorer [`RunExplorer::save`] wrote into a checkpoint directory.
    pub load: fn(&ExplorerSettings<'_>, &EnvSpec, &Path, ExplorerState) -> Built,
}

/// ρ as a run holds it: Algorithm 1's [`Explorer`] plus what the run asks
/// of it beyond the loop.
pub trait RunExplorer: Explorer {
    /// The SAC agent inside (its α on the curve, its finiteness check, the
    /// lockstep shadow); `None` for the scripted explorers.
    fn sac(&self) -> Option<&Sac> {
        None
    }

    /// The same, mutably.
    fn sac_mut(&mut self) -> Option<&mut Sac> {
        None
    }

    /// Its axis skills ±e_i rolled out with the mean action, `episodes` each,
    /// scored by the env's metric (`crate::skills`): only the latent
    /// explorers whose skills are drawn per episode have any.
    fn skill_scores(
        &mut self,
        env: &mut dyn Env,
        episodes: usize,
    ) -> Result<Vec<crate::skills::SkillScore>, EnvError> {
        let _ = (env, episodes);
        Ok(vec![])
    }

    /// Writes its networks into the checkpoint directory `dir` and its
    /// scalar state into `state` (which the run writes into `state.json`).
    fn save(&self, dir: &Path, state: &mut ExplorerState) -> Result<(), CheckpointError>;

    /// Goal-reaching competence (issue 31 § 1): only the goal explorer has
    /// any. `episodes` evaluation episodes on `env` seeded by `seeds` and
    /// `iteration`; its own episodes with ids ≥ `since`.
    fn competence(
        &mut self,
        env: &mut dyn Env,
        seeds: &Seeds,
        iteration: usize,
        episodes: usize,
        since: u64,
    ) -> Result<Competence, EnvError> {
        let _ = (env, seeds, iteration, episodes, since);
        Ok(Competence::default())
    }
}

/// The explorers' scalar checkpoint state, under the keys `state.json` has
/// always used (old checkpoints load unchanged).
#[derive(Debug, Clone, Default)]
pub struct ExplorerState {
    /// A scripted explorer's draw stream (`random`, `random_targets`).
    pub scripted: Option<Rng>,
    /// A conditioned SAC explorer's goals or latents and its stream.
    pub conditioned: Option<ConditionedState>,
}

/// The settings an explorer reads: a borrowed view of the run's config.
#[derive(Debug, Clone, Copy)]
pub struct ExplorerSettings<'a> {
    /// Which explorer.
    pub kind: ExplorerKind,
    /// The env id.
    pub env: &'a str,
    /// Append t/T to the SAC explorer's input.
    pub time_fraction: bool,
    /// How the agents' observations are scaled.
    pub observation_scaling: ObservationScaling,
    /// The full observation's entries the agents do not see (`observation_hidden`).
    pub observation_hidden: &'a [usize],
    /// The view the agents see the env through, when it is not the env's own
    /// observation (`observation`, `observation_scaling`, `observation_hidden`;
    /// set by the run once the env is built, `None` from the config alone): a
    /// scripted explorer that steers in the env's units maps back through it.
    pub view: Option<&'a onedemo_envs::view::ObservationView>,
    /// Algorithm 1's schedule and diversity reward.
    pub algorithm: &'a LoopConfig,
    /// SAC's settings (Table 1).
    pub sac: &'a SacConfig,
    /// `[goal]`.
    pub goal: &'a GoalConfig,
    /// `[latent]`.
    pub latent: &'a LatentConfig,
    /// The encoder's latent size (the latent explorer's c).
    pub latent_dim: usize,
    /// `[icm]`.
    pub icm: &'a IcmSettings,
    /// `[metra]`.
    pub metra: &'a MetraSettings,
}

/// Why an explorer could not be set up or restored.
#[derive(Debug, thiserror::Error)]
pub enum ExplorerError {
    /// Its settings do not fit the run.
    #[error("config: {0}")]
    Invalid(String),
    /// Its SAC agent or a state file could not be written or read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The checkpoint does not hold this explorer.
    #[error("checkpoint {path}: {what}")]
    Mismatch {
        /// The checkpoint directory.
        path: String,
        /// What differs.
        what: String,
    },
}

/// The entry of `kind`.
pub fn entry(kind: ExplorerKind) -> &'static ExplorerEntry {
    REGISTRY
        .iter()
        .find(|e| e.kind == kind)
        // Every kind has its line: `registry_covers_every_kind` checks it.
        .unwrap_or(&REGISTRY[0])
}

/// Checks the configured explorer's settings.
pub fn validate(
    settings: &ExplorerSettings<'_>,
    spec: Option<&EnvSpec>,
) -> Result<(), ExplorerError> {
    (entry(settings.kind).validate)(settings, spec)
}

/// The configured explorer, fresh.
pub fn build(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    seeds: &Seeds,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    (entry(settings.kind).build)(settings, spec, seeds)
}

/// The configured explorer, restored from the checkpoint directory `dir`.
pub fn load(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    dir: &Path,
    state: ExplorerState,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    (entry(settings.kind).load)(settings, spec, dir, state)
}

/// A check that accepts every setting.
fn no_checks(_: &ExplorerSettings<'_>, _: Option<&EnvSpec>) -> Result<(), ExplorerError> {
    Ok(())
}

/// t/T is an input of the SAC explorers on the diversity reward only.
fn no_time_fraction(
    settings: &ExplorerSettings<'_>,
    _: Option<&EnvSpec>,
) -> Result<(), ExplorerError> {
    if settings.time_fraction {
        return Err(ExplorerError::Invalid(
            "time_fraction is for the SAC explorers on the diversity reward \
             (sac, goal_sac, latent_sac), not icm_sac or random"
                .into(),
        ));
    }
    Ok(())
}

/// The error of a checkpoint that lacks what this explorer saves.
fn missing(dir: &Path, what: &str) -> ExplorerError {
    ExplorerError::Mismatch {
        path: dir.display().to_string(),
        what: format!("holds no {what}: it was written by another explorer"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_covers_every_kind_once() {
        assert_eq!(ExplorerKind::ALL.len(), REGISTRY.len());
        for &kind in ExplorerKind::ALL {
            let n = REGISTRY.iter().filter(|e| e.kind == kind).count();
            assert_eq!(n, 1, "{kind:?} has {n} registry lines");
        }
    }
}
