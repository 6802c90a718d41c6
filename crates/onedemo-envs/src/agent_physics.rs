//! The physics under the point tasks (point-chase, point-multi-goal,
//! cylinder), on either backend with the same specs: a 1 kg point mass
//! pushed by 10·a N per axis in the walled arena [-1, 1]², and for Cylinder
//! a 0.5 kg cylinder it can push.

use crate::cylinder::{CYLINDER_DAMPING, CYLINDER_MASS, CYLINDER_RADIUS};
use crate::point_mass::arena_with_agent;
use crate::rapier::{DiscShape, DiscSpec, PlanarWorld};
use onedemo_core::env::{Backend, EnvError, EnvSpec};
use rapier3d::prelude::RigidBodyHandle;

/// What is in the arena besides the agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scene {
    /// The agent alone (point-chase, point-multi-goal).
    Point,
    /// The agent (the pusher) and a cylinder (body 1).
    Cylinder,
}

impl Scene {
    /// Bodies in the scene, the agent first.
    pub(crate) fn bodies(self) -> usize {
        match self {
            Scene::Point => 1,
            Scene::Cylinder => 2,
        }
    }
}

/// The arena's physics: reset the bodies, push the agent (body 0), step,
/// observe any body.
pub(crate) trait AgentPhysics: Send {
    /// Puts body k at rest at `starts[k]` (one start per body of the scene).
    fn reset(&mut self, starts: &[[f32; 2]]) -> Result<(), String>;
    /// The force (N) on the agent for the coming step.
    fn set_force(&mut self, force: [f32; 2]);
    /// One control period (0.01 s).
    fn step(&mut self) -> Result<(), String>;
    /// Position of body `k` (m).
    fn position(&self, k: usize) -> [f32; 2];
    /// Velocity of body `k` (m/s).
    fn velocity(&self, k: usize) -> [f32; 2];
}

/// A physics failure at `step` as the env's typed error.
pub(crate) fn physics_error(spec: &EnvSpec, step: usize) -> impl FnOnce(String) -> EnvError + '_ {
    move |what| EnvError::Diverged {
        env: spec.id.clone(),
        step,
        what,
    }
}

/// The physics of `scene` on `backend`; `Err` names what is missing.
pub(crate) fn agent_physics(
    backend: Backend,
    scene: Scene,
) -> Result<Box<dyn AgentPhysics>, String> {
    match backend {
        Backend::Rapier => Ok(Box::new(RapierAgent { scene, world: None })),
        #[cfg(feature = "mujoco")]
        Backend::Mujoco => Ok(Box::new(crate::mujoco::point::PlanarSim::new(scene)?)),
        other => Err(format!("no point-mass physics on `{}`", other.name())),
    }
}

/// rapier: the world is rebuilt at every reset (ADR 0001).
struct RapierAgent {
    scene: Scene,
    world: Option<(PlanarWorld, Vec<RigidBodyHandle>)>,
}

impl AgentPhysics for RapierAgent {
    fn reset(&mut self, starts: &[[f32; 2]]) -> Result<(), String> {
        if starts.len() != self.scene.bodies() {
            return Err(format!(
                "{} starts for {} bodies",
                starts.len(),
                self.scene.bodies()
            ));
        }
        let (mut world, agent) = arena_with_agent(starts[0]);
        let mut bodies = vec![agent];
        if self.scene == Scene::Cylinder {
            bodies.push(world.add(DiscSpec {
                shape: DiscShape::Cylinder {
                    radius: CYLINDER_RADIUS,
                },
                position: starts[1],
                mass: CYLINDER_MASS,
                damping: CYLINDER_DAMPING,
            }));
        }
        self.world = Some((world, bodies));
        Ok(())
    }

    fn set_force(&mut self, force: [f32; 2]) {
        if let Some((w, b)) = &mut self.world {
            w.set_force(b[0], force);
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

    fn position(&self, k: usize) -> [f32; 2] {
        self.world
            .as_ref()
            .and_then(|(w, b)| b.get(k).map(|h| w.position(*h)))
            .unwrap_or([f32::NAN; 2])
    }

    fn velocity(&self, k: usize) -> [f32; 2] {
        self.world
            .as_ref()
            .and_then(|(w, b)| b.get(k).map(|h| w.velocity(*h)))
            .unwrap_or([f32::NAN; 2])
    }
}
