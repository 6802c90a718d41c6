//! Cylinder: push a cylinder onto a goal (beyond the paper: the task it
//! could not solve).

use crate::agent_physics::{agent_physics, physics_error};
use crate::picture::{self, Trail};
use crate::point_mass::{
    Dim, check_finite, dist, distance_outcome, force, pd_action, point_spec, uniform_point,
};
use crate::scene::{AgentPhysics, Scene};
use onedemo_core::env::{Backend, Env, EnvError, EnvSpec, EpisodeClock, StepOutcome};
use onedemo_core::policy::Policy;
use onedemo_core::render::{Frame, RenderError, RenderSpec};
use onedemo_core::seed::Rng;
use onedemo_core::task::Task;
use rand::SeedableRng;

pub use crate::scene::{CYLINDER_DAMPING, CYLINDER_MASS, CYLINDER_RADIUS};
/// The pusher's radius, m.
pub const PUSHER_RADIUS: f32 = crate::point_mass::AGENT_RADIUS;

/// **Cylinder** (`cylinder`, version 1, rapier and MuJoCo backends).
///
/// The point mass of the other point tasks (here the pusher) must push a
/// cylinder (radius 0.05 m, 0.5 kg, floor friction modelled as damping
/// 5 s⁻¹) onto a goal. Contacts are frictionless and inelastic.
///
/// | obs | meaning | | action | meaning |
/// |---|---|---|---|---|
/// | 0, 1 | pusher x, y (m) | | 0 | force x = 10·a N |
/// | 2, 3 | pusher vx, vy (m/s) | | 1 | force y = 10·a N |
/// | 4, 5 | cylinder x, y (m) | | | |
/// | 6, 7 | cylinder vx, vy (m/s) | | | |
/// | 8, 9 | goal x, y (m) | | | |
/// | 10, 11 | cylinder − goal (m) | | | |
///
/// * Reset: cylinder uniform in [-0.4, 0.4]²; goal uniform in [-0.6, 0.6]²
///   at least 0.3 m from the cylinder; pusher uniform in [-0.6, 0.6]² at
///   least 0.15 m from the cylinder. Task: empty (the goal is observed).
/// * Reward: −‖cylinder − goal‖ (part `distance`; the authors' code measured
///   pusher-to-cylinder by mistake). Metric: final-step reward.
/// * Episode end: truncated at T = 300; never terminates.
/// * Expert: [`CylinderExpert`].
/// * Backends: rapier (default) and MuJoCo (`crates/onedemo-envs/assets/mjcf/cylinder/cylinder.xml`).
pub struct Cylinder {
    spec: EnvSpec,
    clock: EpisodeClock,
    physics: Box<dyn AgentPhysics>,
    /// The goal, once reset.
    goal: Option<[f32; 2]>,
    /// The pusher's and the cylinder's recent paths, for pictures only.
    trail: Trail,
}

impl Cylinder {
    fn observe(&self, g: [f32; 2]) -> Vec<f32> {
        let (p, v) = (self.physics.position(0), self.physics.velocity(0));
        let (c, w) = (self.physics.position(1), self.physics.velocity(1));
        vec![
            p[0],
            p[1],
            v[0],
            v[1],
            c[0],
            c[1],
            w[0],
            w[1],
            g[0],
            g[1],
            c[0] - g[0],
            c[1] - g[1],
        ]
    }
}

fn draw_away(rng: &mut Rng, half: f64, from: [f32; 2], min_dist: f32) -> [f32; 2] {
    loop {
        let p = uniform_point(rng, half);
        if dist(p, from) >= min_dist {
            return p;
        }
    }
}

impl Cylinder {
    /// The env's spec.
    pub fn spec_for() -> EnvSpec {
        use Dim::{Diff, Pos, Vel};
        let mut spec = point_spec(
            "cylinder",
            &[Pos, Pos, Vel, Vel, Pos, Pos, Vel, Vel, Pos, Pos, Diff, Diff],
            300,
            1,
        );
        // Where the pushed cylinder ends up (obs 4, 5), not the pusher.
        spec.goal_space = vec![4, 5];
        spec
    }

    /// A new env on rapier.
    pub fn new() -> Self {
        // The rapier physics cannot fail to build.
        Self::with_backend(Backend::Rapier).unwrap_or_else(|e| unreachable!("{e}"))
    }

    /// A new env on `backend`; `Err` says why it is unavailable.
    pub fn with_backend(backend: Backend) -> Result<Self, crate::error::BuildError> {
        let mut spec = Self::spec_for();
        spec.backend = backend;
        Ok(Self {
            spec,
            clock: EpisodeClock::default(),
            physics: agent_physics(backend, Scene::Cylinder)?,
            goal: None,
            trail: Trail::default(),
        })
    }
}

impl Default for Cylinder {
    fn default() -> Self {
        Self::new()
    }
}

impl Env for Cylinder {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
        self.spec.require_empty_task(task)?;
        let mut rng = Rng::seed_from_u64(seed);
        let c = uniform_point(&mut rng, 0.4);
        let goal = draw_away(&mut rng, 0.6, c, 0.3);
        let p = draw_away(&mut rng, 0.6, c, 0.15);
        self.physics
            .reset(&[p, c])
            .map_err(physics_error(&self.spec, 0))?;
        self.goal = Some(goal);
        self.trail.restart(&[p, c]);
        self.clock.start();
        Ok(self.observe(goal))
    }

    fn task(&self) -> Task {
        Task::Empty
    }

    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let action = self.clock.begin_step(&self.spec, action)?;
        let goal = self.goal.ok_or_else(|| self.spec.not_reset())?;
        self.physics.set_force(force(&action));
        self.physics
            .step()
            .map_err(physics_error(&self.spec, self.clock.steps()))?;
        let obs = self.observe(goal);
        check_finite(&self.spec, self.clock.steps(), &obs)?;
        let distance = dist([obs[4], obs[5]], goal);
        let truncated = self.clock.tick(&self.spec, false);
        self.trail.push(&[[obs[0], obs[1]], [obs[4], obs[5]]]);
        Ok(distance_outcome(obs, distance, truncated))
    }

    /// The arena from above: the goal, the cylinder (drawn at its true
    /// radius) and the pusher, each with its trail.
    fn render(&self, spec: &RenderSpec) -> Result<Frame, RenderError> {
        picture::check_planar(&self.spec.id, spec)?;
        let goal = self.goal.ok_or_else(|| RenderError::NotReset {
            env: self.spec.id.clone(),
        })?;
        Ok(picture::point_scene(
            spec,
            &[(goal, true)],
            &self.trail,
            &[
                (
                    self.physics.position(0),
                    picture::AGENT_DRAWN_RADIUS,
                    picture::colour::AGENT,
                ),
                (
                    self.physics.position(1),
                    crate::scene::CYLINDER_RADIUS,
                    picture::colour::OBJECT,
                ),
            ],
        ))
    }
}

/// The scripted expert: go around the cylinder to a point behind it on the
/// goal line, then push along that line with a speed proportional to the
/// remaining distance, re-aiming every step; re-stage when the contact slips.
#[derive(Debug, Clone, Default)]
pub struct CylinderExpert {
    pushing: bool,
}

impl Policy for CylinderExpert {
    fn reset(&mut self, _task: Task) {
        self.pushing = false;
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let (p, v, c, g) = (
            [obs[0], obs[1]],
            [obs[2], obs[3]],
            [obs[4], obs[5]],
            [obs[8], obs[9]],
        );
        let contact = CYLINDER_RADIUS + PUSHER_RADIUS;
        let d = dist(c, g);
        if d < 0.005 {
            // At the goal: brake and stay clear.
            action.copy_from_slice(&pd_action(p, v, p, [0.0, 0.0], 10.0));
            return;
        }
        let u = [(g[0] - c[0]) / d, (g[1] - c[1]) / d];
        let rel = [p[0] - c[0], p[1] - c[1]];
        let along = rel[0] * u[0] + rel[1] * u[1];
        let perp = [rel[0] - along * u[0], rel[1] - along * u[1]];
        let perp_len = (perp[0].powi(2) + perp[1].powi(2)).sqrt();
        let aligned = along < -0.7 * contact && perp_len < if self.pushing { 0.045 } else { 0.015 };
        self.pushing = aligned;
        let a = if aligned {
            let speed = (3.0 * d + 0.05).min(1.0);
            // Aim slightly into the cylinder to keep contact while pushing.
            let reach = contact - 0.01;
            let target = [c[0] - u[0] * reach, c[1] - u[1] * reach];
            pd_action(p, v, target, [u[0] * speed, u[1] * speed], 10.0)
        } else {
            let stage = [
                c[0] - u[0] * (contact + 0.06),
                c[1] - u[1] * (contact + 0.06),
            ];
            // Pass the cylinder on the pusher's side if the way is blocked.
            let blocked = along > -(contact + 0.03);
            let target = if blocked {
                let side = if perp_len > 1e-6 {
                    [perp[0] / perp_len, perp[1] / perp_len]
                } else {
                    [-u[1], u[0]]
                };
                // From in front, first come alongside; from beside, drop back
                // to the staging depth, then slide onto the line.
                let r = contact + 0.06;
                let back = if along > 0.03 { 0.0 } else { contact + 0.06 };
                [
                    c[0] + side[0] * r - u[0] * back,
                    c[1] + side[1] * r - u[1] * back,
                ]
            } else {
                stage
            };
            pd_action(p, v, target, [0.0, 0.0], 12.0)
        };
        action.copy_from_slice(&a);
    }
}
