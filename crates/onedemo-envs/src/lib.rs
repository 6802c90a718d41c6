//! # onedemo-envs
//!
//! The tasks of One-Demo, each in its own file with its spec, observation and
//! action tables, reward parts and scripted expert:
//!
//! | id | backend | obs | act | T | metric |
//! |---|---|---|---|---|---|
//! | `point-chase` | rapier, mujoco | 6 | 2 | 200 | final reward |
//! | `point-multi-goal` | rapier, mujoco | 12 | 2 | 200 | final reward |
//! | `cylinder` | rapier, mujoco | 12 | 2 | 300 | final reward |
//! | `pendulum` | analytic | 3 | 1 | 200 | return |
//! | `reacher` | mujoco | 11 | 2 | 50 | final reward |
//! | `hopper` | mujoco | 11 | 3 | 1000 | return |
//! | `sawyer-reach` | mujoco | 24 | 4 | 100 | final reward |
//! | `sawyer-pick` | mujoco | 24 | 4 | 150 | final reward |
//!
//! The point tasks run on rapier3d with its `enhanced-determinism` feature,
//! and rebuild their physics world at every reset, so a seed fixes an
//! episode bit for bit. The MuJoCo backend (the paper's Hopper, Reacher and
//! Sawyer tasks, and the point tasks again) comes with the `mujoco` feature:
//! `mujoco::Sim` is the safe wrapper, the MJCF models are the project's own
//! (`crates/onedemo-envs/assets/mjcf/`), and Hopper's expert is a committed SAC policy
//! ([`onedemo_core::mlp_policy::MlpPolicy`]).
//!
//! ```
//! use onedemo_core::prelude::*;
//!
//! let mut env = onedemo_envs::make("point-multi-goal", None)?;
//! let mut expert = onedemo_envs::expert("point-multi-goal")?;
//! // Reset with seed 3 and the task "goal 2"; the expert is told the task.
//! let episode = rollout(env.as_mut(), &mut expert, 3, Some(Task::Goal { index: 2 }))?;
//! let score = episode.trajectory.score(env.spec().metric);
//! assert!(score > -0.05, "the expert ends within 5 cm of goal 2: {score}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod agent_physics;
pub mod covering;
pub mod cylinder;
pub mod error;
#[cfg(feature = "mujoco")]
pub mod hopper;
#[cfg(feature = "mujoco")]
pub mod mujoco;
pub mod pendulum;
mod picture;
pub mod point_chase;
pub mod point_mass;
pub mod point_multi_goal;
mod rapier;
#[cfg(feature = "mujoco")]
pub mod reacher;
pub mod registry;
#[cfg(feature = "mujoco")]
pub mod sawyer;
#[cfg(feature = "mujoco")]
pub mod sawyer_expert;
mod scene;
pub mod view;

pub use error::{BuildError, PhysicsError};
pub use registry::{
    EnvEntry, MakeError, PlaneTarget, demo_meta, entry, expert, list, make, mujoco_version,
    plane_axes, plane_position, plane_targets,
};
