//! Scripted covering explorers (`explorer = "random_targets"`): diagnostics
//! that fill B evenly with "go somewhere and stop" behaviour, told no task,
//! learning nothing. They answer "learner or explorer?" (issue 11 on the
//! point tasks, issue 31 § 3 on the arm): train E and π on a B that covers
//! the space, and see whether One-Demo then works.

use onedemo_core::policy::Policy;
use onedemo_core::seed::Rng;

/// A covering explorer: a policy whose only state across episodes is its
/// draw stream (checkpointed; per-episode draws happen at `reset`).
pub trait CoveringExplorer: Policy + Send {
    /// The draw stream, to checkpoint.
    fn rng(&self) -> &Rng;
}

impl CoveringExplorer for crate::point_mass::RandomTargetExplorer {
    fn rng(&self) -> &Rng {
        &self.rng
    }
}

#[cfg(feature = "mujoco")]
impl CoveringExplorer for crate::sawyer_expert::SawyerCoverExplorer {
    fn rng(&self) -> &Rng {
        &self.rng
    }
}

/// The covering explorer of env `id` drawing from `rng`, or `None` when the
/// env has none (or its backend is not built).
pub fn covering_explorer(id: &str, rng: Rng) -> Option<Box<dyn CoveringExplorer>> {
    match id {
        "point-multi-goal" | "point-chase" => {
            Some(Box::new(crate::point_mass::RandomTargetExplorer::new(rng)))
        }
        #[cfg(feature = "mujoco")]
        "sawyer-reach" => Some(Box::new(crate::sawyer_expert::SawyerCoverExplorer::new(
            crate::sawyer::SawyerTask::Reach,
            rng,
        ))),
        #[cfg(feature = "mujoco")]
        "sawyer-pick" => Some(Box::new(crate::sawyer_expert::SawyerCoverExplorer::new(
            crate::sawyer::SawyerTask::Pick,
            rng,
        ))),
        _ => None,
    }
}
