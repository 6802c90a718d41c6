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
}
