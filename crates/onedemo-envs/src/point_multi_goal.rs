//! Point Multi-Goal: go to the goal the demonstration went to.

use crate::agent_physics::{agent_physics, physics_error};
use crate::picture::{self, Trail};
use crate::point_mass::{
    Dim, check_finite, dist, distance_outcome, force, pd_action, point_spec, uniform_point,
};
use crate::scene::{AgentPhysics, Scene};
use onedemo_core::env::{Backend, Env, EnvError, EnvSpec, EpisodeClock, StepOutcome};
use onedemo_core::policy::Policy;
use onedemo_core::render::{Frame, RenderError, RenderSpec};
use onedemo_core::seed::{Rng, uniform};
use onedemo_core::task::Task;
use rand::{Rng as _, SeedableRng};

/// Number of goals.
pub const NUM_GOALS: usize = 4;
/// Nominal goal positions, in task-index order.
pub const NOMINAL_GOALS: [[f32; 2]; NUM_GOALS] =
    [[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]];
/// Per-axis jitter of the nominal goals at every reset, U(±0.05).
pub const GOAL_JITTER: f32 = 0.05;

/// Where the four goals are placed at each reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GoalLayout {
    /// (±0.5, ±0.5) jittered by U(±0.05) per axis: the paper's low-variance setting.
    #[default]
    Nominal,
    /// Anywhere in [-0.8, 0.8]², pairwise at least 0.4 apart: the high-variance
    /// variant (paper Q6).
    Random,
}

/// **Point Multi-Goal** (`point-multi-goal`, version 1, rapier or MuJoCo backend).
///
/// A 1 kg point mass in the arena [-1, 1]² and four goals; the task is the
/// index k of the goal to reach, and it is **not** in the observation: only
/// the demonstration tells which goal is meant.
///
/// | obs | meaning | | action | meaning |
/// |---|---|---|---|---|
/// | 0, 1 | agent x, y (m) | | 0 | force x = 10·a N |
/// | 2, 3 | agent vx, vy (m/s) | | 1 | force y = 10·a N |
/// | 4..12 | goal 0..3 x, y (m) | | | |
///
/// * Reset: agent uniform in [-0.3, 0.3]², at rest; goals per [`GoalLayout`];
///   k uniform in 0..4 unless imposed.
/// * Reward: −‖agent − goal_k‖ (part `distance`). Metric: final-step reward.
/// * Episode end: truncated at T = 200 (2 s at dt = 0.01); never terminates.
/// * Expert: [`MultiGoalExpert`], PD control to goal k.
pub struct PointMultiGoal {
    spec: EnvSpec,
    layout: GoalLayout,
    clock: EpisodeClock,
    task: Task,
    physics: Box<dyn AgentPhysics>,
    state: Option<State>,
    /// The agent's recent path, for pictures only.
    trail: Trail,
}

struct State {
    goals: [[f32; 2]; NUM_GOALS],
    goal: usize,
}

impl PointMultiGoal {
    /// The env's spec.
    pub fn spec_for() -> EnvSpec {
        let mut layout = vec![Dim::Pos, Dim::Pos, Dim::Vel, Dim::Vel];
        layout.extend([Dim::Pos; 2 * NUM_GOALS]);
        point_spec("point-multi-goal", &layout, 200, NUM_GOALS)
    }

    /// A new env with the given goal layout (rapier).
    pub fn new(layout: GoalLayout) -> Self {
        // The rapier physics cannot fail to build.
        Self::with_backend(layout, Backend::Rapier).unwrap_or_else(|e| unreachable!("{e}"))
    }

    /// The env on `backend` (rapier, or MuJoCo with the `mujoco` feature).
    pub fn with_backend(
        layout: GoalLayout,
        backend: Backend,
    ) -> Result<Self, crate::error::BuildError> {
        let mut spec = Self::spec_for();
        spec.backend = backend;
        Ok(Self {
            spec,
            layout,
            clock: EpisodeClock::default(),
            task: Task::Empty,
            physics: agent_physics(backend, Scene::Point)?,
            state: None,
            trail: Trail::default(),
        })
    }

    fn draw_goals(&self, rng: &mut Rng) -> [[f32; 2]; NUM_GOALS] {
        match self.layout {
            GoalLayout::Nominal => NOMINAL_GOALS.map(|g| {
                let j = f64::from(GOAL_JITTER);
                [
                    g[0] + uniform(rng, -j, j) as f32,
                    g[1] + uniform(rng, -j, j) as f32,
                ]
            }),
            GoalLayout::Random => loop {
                let goals: [[f32; 2]; NUM_GOALS] = std::array::from_fn(|_| uniform_point(rng, 0.8));
                let apart = (0..NUM_GOALS)
                    .all(|i| (i + 1..NUM_GOALS).all(|j| dist(goals[i], goals[j]) >= 0.4));
                if apart {
                    break goals;
                }
            },
        }
    }

    fn observe(physics: &dyn AgentPhysics, s: &State) -> Vec<f32> {
        let p = physics.position(0);
        let v = physics.velocity(0);
        let mut obs = vec![p[0], p[1], v[0], v[1]];
        obs.extend(s.goals.iter().flatten());
        obs
    }
}

impl Default for PointMultiGoal {
    fn default() -> Self {
        Self::new(GoalLayout::Nominal)
    }
}

impl Env for PointMultiGoal {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
        let goal = match task {
            None => None,
            Some(Task::Goal { index }) if index < NUM_GOALS => Some(index),
            Some(task) => {
                return Err(EnvError::BadTask {
                    env: self.spec.id.clone(),
                    task,
                });
            }
        };
        let mut rng = Rng::seed_from_u64(seed);
        let goals = self.draw_goals(&mut rng);
        let drawn = rng.random_range(0..NUM_GOALS);
        let goal = goal.unwrap_or(drawn);
        let start = uniform_point(&mut rng, 0.3);
        self.physics
            .reset(&[start])
            .map_err(physics_error(&self.spec, 0))?;
        let state = State { goals, goal };
        let obs = Self::observe(self.physics.as_ref(), &state);
        self.state = Some(state);
        self.trail.restart(&[start]);
        self.task = Task::Goal { index: goal };
        self.clock.start();
        Ok(obs)
    }

    fn task(&self) -> Task {
        self.task
    }

    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let action = self.clock.begin_step(&self.spec, action)?;
        let s = self.state.as_ref().ok_or_else(|| self.spec.not_reset())?;
        self.physics.set_force(force(&action));
        self.physics
            .step()
            .map_err(physics_error(&self.spec, self.clock.steps()))?;
        let obs = Self::observe(self.physics.as_ref(), s);
        check_finite(&self.spec, self.clock.steps(), &obs)?;
        let distance = dist([obs[0], obs[1]], s.goals[s.goal]);
        let truncated = self.clock.tick(&self.spec, false);
        self.trail.push(&[[obs[0], obs[1]]]);
        Ok(distance_outcome(obs, distance, truncated))
    }

    /// The arena from above: the four goals (the posed one ringed), the
    /// agent and its trail.
    fn render(&self, spec: &RenderSpec) -> Result<Frame, RenderError> {
        picture::check_planar(&self.spec.id, spec)?;
        let s = self.state.as_ref().ok_or_else(|| RenderError::NotReset {
            env: self.spec.id.clone(),
        })?;
        let goals: Vec<_> = (0..NUM_GOALS).map(|k| (s.goals[k], k == s.goal)).collect();
        let agent = self.physics.position(0);
        Ok(picture::point_scene(
            spec,
            &goals,
            &self.trail,
            &[(agent, picture::AGENT_DRAWN_RADIUS, picture::colour::AGENT)],
        ))
    }
}

/// The scripted expert: PD control (ω = 8 rad/s, critically damped) to goal k.
#[derive(Debug, Clone, Default)]
pub struct MultiGoalExpert {
    goal: usize,
}

impl Policy for MultiGoalExpert {
    fn reset(&mut self, task: Task) {
        if let Task::Goal { index } = task {
            self.goal = index.min(NUM_GOALS - 1);
        }
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let g = [obs[4 + 2 * self.goal], obs[5 + 2 * self.goal]];
        let a = pd_action([obs[0], obs[1]], [obs[2], obs[3]], g, [0.0, 0.0], 8.0);
        action.copy_from_slice(&a);
    }
}
