//! Typed errors of building a task and of its physics.

/// Why a task (or its expert) could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// MuJoCo rejected the model, or it lacks a name the task needs.
    #[cfg(feature = "mujoco")]
    #[error(transparent)]
    Mujoco(#[from] crate::mujoco::MjError),
    /// The model compiled but does not have the structure the task needs.
    #[error("{model}: {what}")]
    Model {
        /// The model's name or file.
        model: String,
        /// What is missing or wrong.
        what: String,
    },
    /// The committed expert policy could not be read.
    #[error("expert policy {path}: {what}")]
    Expert {
        /// Its file.
        path: String,
        /// What failed.
        what: String,
    },
    /// No physics for the point tasks on this backend.
    #[error("no point-mass physics on `{0}`")]
    NoPhysics(&'static str),
}

/// Why the point tasks' physics failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    /// A reset gave a start per body other than the scene's count.
    #[error("{found} starts for {expected} bodies")]
    Starts {
        /// Starts given.
        found: usize,
        /// Bodies in the scene.
        expected: usize,
    },
    /// Stepped before the first reset.
    #[error("not reset")]
    NotReset,
    /// MuJoCo failed (warning, divergence).
    #[cfg(feature = "mujoco")]
    #[error(transparent)]
    Mujoco(#[from] crate::mujoco::MjError),
}
