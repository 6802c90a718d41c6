//! Pendulum: Gymnasium Pendulum-v1 semantics, analytic dynamics. A sanity
//! task for SAC.

use crate::picture::{self, Canvas, Trail, colour};
use onedemo_core::env::{
    Backend, Env, EnvError, EnvSpec, EpisodeClock, Metric, RewardPart, StepOutcome,
};
use onedemo_core::policy::Policy;
use onedemo_core::render::{Frame, RenderError, RenderSpec};
use onedemo_core::seed::{Rng, uniform};
use onedemo_core::task::Task;
use rand::SeedableRng;
use std::f64::consts::PI;

/// Maximum angular speed, rad/s (Pendulum-v1).
pub const MAX_SPEED: f64 = 8.0;
/// Torque per unit action, N·m (Pendulum-v1's max_torque).
pub const MAX_TORQUE: f64 = 2.0;
const G: f64 = 10.0;
const M: f64 = 1.0;
const L: f64 = 1.0;
const DT: f64 = 0.05;

/// Wraps an angle to [-π, π).
pub fn angle_normalize(x: f64) -> f64 {
    (x + PI).rem_euclid(2.0 * PI) - PI
}

/// **Pendulum** (`pendulum`, version 1, analytic backend): Gymnasium
/// Pendulum-v1.
///
/// | obs | meaning | | action | meaning |
/// |---|---|---|---|---|
/// | 0 | cos θ | | 0 | torque = 2·a N·m |
/// | 1 | sin θ | | | |
/// | 2 | θ̇ (rad/s, within ±8) | | | |
///
/// θ = 0 is upright. Dynamics (semi-implicit Euler, dt = 0.05, g = 10,
/// m = l = 1): θ̇ ← clip(θ̇ + (3g/2l·sin θ + 3/(m l²)·u)·dt, ±8), θ ← θ + θ̇·dt.
/// Reset: θ ~ U(−π, π), θ̇ ~ U(−1, 1). Reward (before the step's state
/// update, as in Gymnasium): −(norm(θ)² + 0.1 θ̇² + 0.001 u²), parts `angle`,
/// `speed`, `control`. Truncated at T = 200. Metric: return.
/// Expert: [`PendulumExpert`] (energy pumping, then a PD balance).
pub struct Pendulum {
    spec: EnvSpec,
    clock: EpisodeClock,
    /// The pole tip's recent path, for pictures only.
    trail: Trail,
    theta: f64,
    theta_dot: f64,
}

impl Pendulum {
    /// The env's spec.
    pub fn spec_for() -> EnvSpec {
        EnvSpec {
            id: "pendulum".into(),
            version: 1,
            backend: Backend::Analytic,
            obs_dim: 3,
            act_dim: 1,
            horizon: 200,
            dt: DT,
            metric: Metric::Return,
            num_tasks: 1,
            obs_low: vec![-1.0, -1.0, -MAX_SPEED as f32],
            obs_high: vec![1.0, 1.0, MAX_SPEED as f32],
            // The pole's angle (cos, sin).
            goal_space: vec![0, 1],
            goal_reference: vec![],
            task_entries: vec![],
            goal_low: vec![],
            goal_high: vec![],
            forward_velocity: None,
        }
    }

    /// A new env.
    pub fn new() -> Self {
        Self {
            spec: Self::spec_for(),
            clock: EpisodeClock::default(),
            trail: Trail::default(),
            theta: 0.0,
            theta_dot: 0.0,
        }
    }

    fn observe(&self) -> Vec<f32> {
        vec![
            self.theta.cos() as f32,
            self.theta.sin() as f32,
            self.theta_dot as f32,
        ]
    }
}

impl Default for Pendulum {
    fn default() -> Self {
        Self::new()
    }
}

impl Env for Pendulum {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
        self.spec.require_empty_task(task)?;
        let mut rng = Rng::seed_from_u64(seed);
        self.theta = uniform(&mut rng, -PI, PI);
        self.theta_dot = uniform(&mut rng, -1.0, 1.0);
        self.clock.start();
        self.trail.restart(&[self.tip()]);
        Ok(self.observe())
    }

    fn task(&self) -> Task {
        Task::Empty
    }

    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let action = self.clock.begin_step(&self.spec, action)?;
        let u = MAX_TORQUE * f64::from(action[0]);
        let (th, thdot) = (self.theta, self.theta_dot);
        let angle = angle_normalize(th).powi(2);
        let speed = 0.1 * thdot * thdot;
        let control = 0.001 * u * u;
        let new_thdot = (thdot + (3.0 * G / (2.0 * L) * th.sin() + 3.0 / (M * L * L) * u) * DT)
            .clamp(-MAX_SPEED, MAX_SPEED);
        self.theta = th + new_thdot * DT;
        self.theta_dot = new_thdot;
        let truncated = self.clock.tick(&self.spec, false);
        self.trail.push(&[self.tip()]);
        let part = |name, v: f64| RewardPart {
            name,
            value: -v as f32,
        };
        Ok(StepOutcome {
            obs: self.observe(),
            reward: -(angle + speed + control) as f32,
            terminated: false,
            truncated,
            parts: vec![
                part("angle", angle),
                part("speed", speed),
                part("control", control),
            ],
        })
    }

    /// The pendulum from the front, upright up: the pivot, the pole, the
    /// tip's trail, and a faint mark at the upright goal.
    fn render(&self, spec: &RenderSpec) -> Result<Frame, RenderError> {
        picture::check_planar(&self.spec.id, spec)?;
        if !self.clock.was_reset() {
            return Err(RenderError::NotReset {
                env: self.spec.id.clone(),
            });
        }
        let mut c = Canvas::new(spec, 1.0);
        c.fill_rect([-1.0, -1.0], [1.0, 1.0], colour::FLOOR);
        c.ring([0.0, POLE_DRAWN], 0.06, 0.01, colour::POSED);
        if let Some(t) = self.trail.of(0) {
            c.trail(t, 0.015, colour::AGENT);
        }
        c.line([0.0, 0.0], self.tip(), 0.05, colour::AGENT, 1.0);
        c.disc(self.tip(), 0.045, colour::AGENT, 1.0);
        c.disc([0.0, 0.0], 0.035, colour::WALL, 1.0);
        Ok(c.frame)
    }
}

/// The pole's drawn length in a picture of side 2.
const POLE_DRAWN: f32 = 0.8;

impl Pendulum {
    /// Where the pole's tip is drawn: (sin θ, cos θ)·length, θ = 0 upright.
    fn tip(&self) -> [f32; 2] {
        [
            POLE_DRAWN * self.theta.sin() as f32,
            POLE_DRAWN * self.theta.cos() as f32,
        ]
    }
}

/// The scripted expert: pump energy toward the upright energy with maximal
/// torque, then balance with PD once near the top (|θ| < 0.6 rad).
#[derive(Debug, Clone, Default)]
pub struct PendulumExpert;

impl Policy for PendulumExpert {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let th = f64::from(obs[1]).atan2(f64::from(obs[0]));
        let thdot = f64::from(obs[2]);
        // θ̈ = 15 sin θ + 3u, so E = ½θ̇² + 15(cos θ − 1) is 0 at rest upright.
        let energy = 0.5 * thdot * thdot + 15.0 * (th.cos() - 1.0);
        let u = if th.abs() < 0.6 {
            -(25.0 * th + 5.0 * thdot)
        } else if energy < 0.0 {
            MAX_TORQUE * thdot.signum()
        } else {
            -0.5 * thdot
        };
        action[0] = (u / MAX_TORQUE).clamp(-1.0, 1.0) as f32;
    }
}
