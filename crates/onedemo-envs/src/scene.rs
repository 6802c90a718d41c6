//! The arena of the point tasks (point-chase, point-multi-goal, cylinder)
//! as physics sees it, on either backend: the physical constants, what is in
//! the arena ([`Scene`]), and what a backend must do with it
//! ([`AgentPhysics`]). A 1 kg point mass pushed by 10·a N per axis in the
//! walled arena [-1, 1]², and for Cylinder a 0.5 kg cylinder it can push.

use crate::error::PhysicsError;

/// Half the arena's side: the arena is [-1, 1]².
pub const ARENA_HALF: f32 = 1.0;
/// Control period and physics step (one rapier step per env step).
pub const DT: f32 = 0.01;
/// Agent mass in kg.
pub const AGENT_MASS: f32 = 1.0;
/// Force per unit action, in N (docs/environments.md: 10·a N per axis).
pub const FORCE_GAIN: f32 = 10.0;
/// Viscous damping over mass, 1/s (≤ 0.1 N·s/m on 1 kg).
pub const AGENT_DAMPING: f32 = 0.1;
/// Agent radius (for wall contact), m.
pub const AGENT_RADIUS: f32 = 0.02;
/// Declared bound on any velocity in the arena, m/s. From rest, 10 m/s² over
/// the 2 m arena gives at most √(2·10·2) ≈ 6.3 m/s before a wall stops it.
pub const VEL_BOUND: f32 = 10.0;

/// Cylinder radius, m (docs/environments.md).
pub const CYLINDER_RADIUS: f32 = 0.05;
/// Cylinder mass, kg.
pub const CYLINDER_MASS: f32 = 0.5;
/// The cylinder's floor friction as viscous damping over mass, 1/s: a
/// released cylinder at speed v glides v/5 m.
pub const CYLINDER_DAMPING: f32 = 5.0;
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
    fn reset(&mut self, starts: &[[f32; 2]]) -> Result<(), PhysicsError>;
    /// The force (N) on the agent for the coming step.
    fn set_force(&mut self, force: [f32; 2]);
    /// One control period (0.01 s).
    fn step(&mut self) -> Result<(), PhysicsError>;
    /// Position of body `k` (m).
    fn position(&self, k: usize) -> [f32; 2];
    /// Velocity of body `k` (m/s).
    fn velocity(&self, k: usize) -> [f32; 2];
}
