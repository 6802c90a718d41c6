//! The physics under the single-agent point tasks (point-chase,
//! point-multi-goal), on either backend with the same specs: a 1 kg point
//! mass pushed by 10·a N per axis in the walled arena [-1, 1]².

use crate::point_mass::arena_with_agent;
use crate::rapier::PlanarWorld;
use onedemo_core::env::{Backend, EnvError, EnvSpec};
use rapier3d::prelude::RigidBodyHandle;

/// The agent's physics: reset to a start, push, step, observe.
pub(crate) trait AgentPhysics: Send {
    /// Puts the agent at rest at `start`.
    fn reset(&mut self, start: [f32; 2]) -> Result<(), String>;
    /// The force (N) for the coming step.
    fn set_force(&mut self, force: [f32; 2]);
    /// One control period (0.01 s).
    fn step(&mut self) -> Result<(), String>;
    /// Agent position (m).
    fn position(&self) -> [f32; 2];
    /// Agent velocity (m/s).
    fn velocity(&self) -> [f32; 2];
}

/// A physics failure at `step` as the env's typed error.
pub(crate) fn physics_error(spec: &EnvSpec, step: usize) -> impl FnOnce(String) -> EnvError + '_ {
    move |what| EnvError::Diverged {
        env: spec.id.clone(),
        step,
        what,
    }
}

/// The physics for `backend`; `Err` names what is missing.
pub(crate) fn agent_physics(backend: Backend) -> Result<Box<dyn AgentPhysics>, String> {
    match backend {
        Backend::Rapier => Ok(Box::new(RapierAgent { world: None })),
        #[cfg(feature = "mujoco")]
        Backend::Mujoco => Ok(Box::new(crate::mujoco::point::MujocoAgent::new()?)),
        other => Err(format!("no point-mass physics on `{}`", other.name())),
    }
}

/// rapier: the world is rebuilt at every reset (ADR 0001).
struct RapierAgent {
    world: Option<(PlanarWorld, RigidBodyHandle)>,
}

impl AgentPhysics for RapierAgent {
    fn reset(&mut self, start: [f32; 2]) -> Result<(), String> {
        self.world = Some(arena_with_agent(start));
        Ok(())
    }

    fn set_force(&mut self, force: [f32; 2]) {
        if let Some((w, a)) = &mut self.world {
            w.set_force(*a, force);
        }
    }

    fn step(&mut self) -> Result<(), String> {
        match &mut self.world {
            Some((w, _)) => {
                w.step();
                Ok(())
            }
            None => Err("not reset".into()),
        }
    }

    fn position(&self) -> [f32; 2] {
        self.world
            .as_ref()
            .map_or([f32::NAN; 2], |(w, a)| w.position(*a))
    }

    fn velocity(&self) -> [f32; 2] {
        self.world
            .as_ref()
            .map_or([f32::NAN; 2], |(w, a)| w.velocity(*a))
    }
}
