//! The task: what a demonstration alone reveals (docs/environments.md, "Task").

/// What the demonstration specifies that the observation does not.
///
/// Evaluation resets the env to a fresh initial state *with the demo's task*.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Task {
    /// Nothing is hidden (point-chase, cylinder, pendulum…).
    #[default]
    Empty,
    /// Which of the env's goals is meant (point-multi-goal: 0..4).
    Goal {
        /// The goal's index.
        index: usize,
    },
    /// A continuous task the env draws at reset from its own seed
    /// (sawyer-reach's goal position): `seed` names the draw, so a demo's
    /// task is reproduced exactly (no rounding) from another initial state.
    /// Without it the env draws the task from the reset seed, as if told
    /// `Drawn { seed }` with that seed.
    Drawn {
        /// The seed the task is drawn from.
        seed: u64,
    },
}

impl Task {
    /// The task a policy that reads the observation must be specialised
    /// to: a drawn task is shown in the observation (sawyer-reach's goal
    /// entries), so every drawn task shares one policy ([`Task::Empty`]);
    /// a goal index is hidden and keeps its own.
    pub fn policy_key(self) -> Task {
        match self {
            Task::Drawn { .. } => Task::Empty,
            t => t,
        }
    }
}
