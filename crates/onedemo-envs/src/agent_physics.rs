//! The physics under the point tasks on the backend asked for.

use crate::error::{BuildError, PhysicsError};
use crate::rapier::RapierAgent;
use crate::scene::{AgentPhysics, Scene};
use onedemo_core::env::{Backend, EnvError, EnvSpec};

/// A physics failure at `step` as the env's typed error.
pub(crate) fn physics_error(
    spec: &EnvSpec,
    step: usize,
) -> impl FnOnce(PhysicsError) -> EnvError + '_ {
    move |e| EnvError::Diverged {
        env: spec.id.clone(),
        step,
        what: e.to_string(),
    }
}

/// The physics of `scene` on `backend`.
pub(crate) fn agent_physics(
    backend: Backend,
    scene: Scene,
) -> Result<Box<dyn AgentPhysics>, BuildError> {
    match backend {
        Backend::Rapier => Ok(Box::new(RapierAgent::new(scene))),
        #[cfg(feature = "mujoco")]
        Backend::Mujoco => Ok(Box::new(crate::mujoco::point::PlanarSim::new(scene)?)),
        other => Err(BuildError::NoPhysics(other.name())),
    }
}
