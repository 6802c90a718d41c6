//! Point Chase: a point mass chases a moving target.

use crate::agent_physics::{agent_physics, physics_error};
use crate::picture::{self, Trail};
use crate::point_mass::{
    ARENA_HALF, DT, Dim, check_finite, dist, distance_outcome, force, pd_action, point_spec,
    uniform_point,
};
use crate::scene::{AgentPhysics, Scene};
use onedemo_core::env::{Backend, Env, EnvError, EnvSpec, EpisodeClock, StepOutcome};
use onedemo_core::policy::Policy;
use onedemo_core::render::{Frame, RenderError, RenderSpec};
use onedemo_core::seed::{Rng, standard_normal, uniform};
use onedemo_core::task::Task;
use rand::SeedableRng;

/// Target speed, m/s.
pub const TARGET_SPEED: f32 = 0.4;
/// Standard deviation of the target's random turn per step, rad.
pub const TARGET_TURN_STD: f64 = 0.1;
/// The target reflects off walls at this distance from the centre.
pub const TARGET_LIMIT: f32 = ARENA_HALF - 0.05;

/// **Point Chase** (`point-chase`, version 1, rapier backend).
///
/// A 1 kg point mass chases a target that really moves (the authors'
/// target never did): 0.4 m/s from a random start and heading, reflecting
/// off the walls, turning by N(0, 0.1²) rad each step. The target is a
/// kinematic point: it does not collide with the agent, so the agent can
/// reach it.
///
/// | obs | meaning | | action | meaning |
/// |---|---|---|---|---|
/// | 0, 1 | agent x, y (m) | | 0 | force x = 10·a N |
/// | 2, 3 | agent vx, vy (m/s) | | 1 | force y = 10·a N |
/// | 4, 5 | target x, y (m) | | | |
///
/// * Reset: agent uniform in [-0.5, 0.5]² at rest; target uniform in
///   [-0.8, 0.8]², heading uniform. Task: empty.
/// * Reward: −‖agent − target‖ (part `distance`). Metric: final-step reward.
/// * Episode end: truncated at T = 200; never terminates.
/// * Expert: [`ChaseExpert`], PD pursuit of the target's predicted position.
pub struct PointChase {
    spec: EnvSpec,
    clock: EpisodeClock,
    physics: Box<dyn AgentPhysics>,
    state: Option<State>,
    /// The agent's and the target's recent paths, for pictures only.
    trail: Trail,
}

struct State {
    target: [f32; 2],
    heading: f64,
    rng: Rng,
}

impl State {
    /// Moves the target one period: random turn, straight motion, reflection.
    fn advance_target(&mut self) {
        self.heading += TARGET_TURN_STD * standard_normal(&mut self.rng);
        let (s, c) = self.heading.sin_cos();
        let mut v = [c as f32 * TARGET_SPEED, s as f32 * TARGET_SPEED];
        for k in 0..2 {
            self.target[k] += v[k] * DT;
            if self.target[k].abs() > TARGET_LIMIT {
                self.target[k] = self.target[k].signum() * (2.0 * TARGET_LIMIT) - self.target[k];
                v[k] = -v[k];
            }
        }
        self.heading = f64::from(v[1]).atan2(f64::from(v[0]));
    }

    fn observe(&self, physics: &dyn AgentPhysics) -> Vec<f32> {
        let p = physics.position(0);
        let v = physics.velocity(0);
        vec![p[0], p[1], v[0], v[1], self.target[0], self.target[1]]
    }
}

impl PointChase {
    /// The env's spec.
    pub fn spec_for() -> EnvSpec {
        use Dim::{Pos, Vel};
        let mut spec = point_spec("point-chase", &[Pos, Pos, Vel, Vel, Pos, Pos], 200, 1);
        // The target moves: with `goal.relative` a goal is the agent's
        // offset from it (agent − target), so reaching one is pursuit.
        spec.goal_reference = vec![4, 5];
        spec
    }

    /// A new env (rapier).
    pub fn new() -> Self {
        // The rapier physics cannot fail to build.
        Self::with_backend(Backend::Rapier).unwrap_or_else(|e| unreachable!("{e}"))
    }

    /// The env on `backend` (rapier, or MuJoCo with the `mujoco` feature).
    pub fn with_backend(backend: Backend) -> Result<Self, crate::error::BuildError> {
        let mut spec = Self::spec_for();
        spec.backend = backend;
        Ok(Self {
            spec,
            clock: EpisodeClock::default(),
            physics: agent_physics(backend, Scene::Point)?,
            state: None,
            trail: Trail::default(),
        })
    }
}

impl Default for PointChase {
    fn default() -> Self {
        Self::new()
    }
}

impl Env for PointChase {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
        self.spec.require_empty_task(task)?;
        let mut rng = Rng::seed_from_u64(seed);
        let start = uniform_point(&mut rng, 0.5);
        let target = uniform_point(&mut rng, 0.8);
        let heading = uniform(&mut rng, -std::f64::consts::PI, std::f64::consts::PI);
        self.physics
            .reset(&[start])
            .map_err(physics_error(&self.spec, 0))?;
        let state = State {
            target,
            heading,
            rng,
        };
        let obs = state.observe(self.physics.as_ref());
        self.trail.restart(&[start, target]);
        self.state = Some(state);
        self.clock.start();
        Ok(obs)
    }

    fn task(&self) -> Task {
        Task::Empty
    }

    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let action = self.clock.begin_step(&self.spec, action)?;
        let s = self.state.as_mut().ok_or_else(|| self.spec.not_reset())?;
        self.physics.set_force(force(&action));
        self.physics
            .step()
            .map_err(physics_error(&self.spec, self.clock.steps()))?;
        s.advance_target();
        let obs = s.observe(self.physics.as_ref());
        check_finite(&self.spec, self.clock.steps(), &obs)?;
        let distance = dist([obs[0], obs[1]], s.target);
        let truncated = self.clock.tick(&self.spec, false);
        self.trail.push(&[[obs[0], obs[1]], s.target]);
        Ok(distance_outcome(obs, distance, truncated))
    }

    /// The arena from above: the agent and the target it chases, each with
    /// its trail.
    fn render(&self, spec: &RenderSpec) -> Result<Frame, RenderError> {
        picture::check_planar(&self.spec.id, spec)?;
        let s = self.state.as_ref().ok_or_else(|| RenderError::NotReset {
            env: self.spec.id.clone(),
        })?;
        let agent = self.physics.position(0);
        Ok(picture::point_scene(
            spec,
            &[],
            &self.trail,
            &[
                (agent, picture::AGENT_DRAWN_RADIUS, picture::colour::AGENT),
                (
                    s.target,
                    picture::AGENT_DRAWN_RADIUS,
                    picture::colour::TARGET,
                ),
            ],
        ))
    }
}

/// The scripted expert: estimates the target's velocity from consecutive
/// observations and PD-tracks its position predicted 0.05 s ahead, matching
/// its velocity (ω = 10 rad/s).
#[derive(Debug, Clone, Default)]
pub struct ChaseExpert {
    last_target: Option<[f32; 2]>,
}

impl Policy for ChaseExpert {
    fn reset(&mut self, _task: Task) {
        self.last_target = None;
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let target = [obs[4], obs[5]];
        let tv = self.last_target.map_or([0.0, 0.0], |l| {
            [(target[0] - l[0]) / DT, (target[1] - l[1]) / DT]
        });
        self.last_target = Some(target);
        let lead = 0.05;
        let predicted = [target[0] + tv[0] * lead, target[1] + tv[1] * lead];
        let a = pd_action([obs[0], obs[1]], [obs[2], obs[3]], predicted, tv, 10.0);
        action.copy_from_slice(&a);
    }
}
