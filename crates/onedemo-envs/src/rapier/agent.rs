//! The point tasks' arena on rapier3d.

use super::world::{DiscShape, DiscSpec, PlanarWorld};
use crate::error::PhysicsError;
use crate::scene::{
    AGENT_DAMPING, AGENT_MASS, AGENT_RADIUS, ARENA_HALF, AgentPhysics, CYLINDER_DAMPING,
    CYLINDER_MASS, CYLINDER_RADIUS, DT, Scene,
};
use rapier3d::prelude::RigidBodyHandle;

/// The arena with the agent added at `start`.
fn arena_with_agent(start: [f32; 2]) -> (PlanarWorld, RigidBodyHandle) {
    let mut world = PlanarWorld::new(DT, ARENA_HALF);
    let agent = world.add(DiscSpec {
        shape: DiscShape::Ball {
            radius: AGENT_RADIUS,
        },
        position: start,
        mass: AGENT_MASS,
        damping: AGENT_DAMPING,
    });
    (world, agent)
}

/// rapier: the world is rebuilt at every reset (ADR 0001).
pub(crate) struct RapierAgent {
    scene: Scene,
    world: Option<(PlanarWorld, Vec<RigidBodyHandle>)>,
}

impl RapierAgent {
    /// The arena of `scene`, built at the first reset.
    pub(crate) fn new(scene: Scene) -> Self {
        Self { scene, world: None }
    }
}

impl AgentPhysics for RapierAgent {
    fn reset(&mut self, starts: &[[f32; 2]]) -> Result<(), PhysicsError> {
        if starts.len() != self.scene.bodies() {
            return Err(PhysicsError::Starts {
                found: starts.len(),
                expected: self.scene.bodies(),
            });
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

    fn step(&mut self) -> Result<(), PhysicsError> {
        match &mut self.world {
            Some((w, _)) => {
                w.step();
                Ok(())
            }
            None => Err(PhysicsError::NotReset),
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
