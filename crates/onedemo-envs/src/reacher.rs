//! Reacher: a two-link arm reaches a target (Gymnasium Reacher-v2 semantics,
//! on MuJoCo; feature `mujoco`).

use crate::mujoco::{ObjKind, Sim, env_error};
use onedemo_core::env::{
    Backend, Env, EnvError, EnvSpec, EpisodeClock, Metric, RewardPart, StepOutcome,
};
use onedemo_core::policy::Policy;
use onedemo_core::seed::{Rng, uniform};
use onedemo_core::task::Task;
use rand::SeedableRng;

/// The model, compiled into the binary.
pub const REACHER_MJCF: &str = include_str!("../assets/mjcf/reacher/reacher.xml");
/// Link lengths: shoulder to elbow, elbow to fingertip (m).
pub const LINKS: [f64; 2] = [0.1, 0.11];
/// MuJoCo steps per action (Gymnasium's frame_skip).
const FRAME_SKIP: usize = 2;
/// Declared bound on the joint speeds (rad/s): the motors' 200 N·m against
/// the joints' damping of 1 N·m·s/rad give at most 200 rad/s.
const SPEED_BOUND: f32 = 250.0;

/// **Reacher** (`reacher`, version 2, MuJoCo backend).
///
/// | obs | meaning | | action | meaning |
/// |---|---|---|---|---|
/// | 0, 1 | cos θ1, cos θ2 | | 0 | shoulder torque 200·a N·m |
/// | 2, 3 | sin θ1, sin θ2 | | 1 | elbow torque 200·a N·m |
/// | 4, 5 | target x, y (m) | | | |
/// | 6, 7 | θ̇1, θ̇2 (rad/s) | | | |
/// | 8..11 | fingertip − target (x, y, z; z is always 0) | | | |
///
/// * Reset (Gymnasium): every qpos + U(±0.1); target uniform in the disc of
///   radius 0.2 (rejection from [-0.2, 0.2]²); arm qvel U(±0.005), target at rest.
///   The target is the episode's task, [`Task::Drawn`] (version 2): drawn from
///   the task's seed (by default the reset seed), the arm's noise from the
///   reset seed, so evaluation poses a demo's target again from another start
///   (version 1 drew both from the reset seed: every evaluation episode asked
///   for another target than its demo showed; issue 31, docs/results.md §14).
/// * Step: 2 × 0.01 s RK4 with the action held. Reward: −‖fingertip − target‖
///   (part `distance`) − Σ a² (part `control`), evaluated **after** the step
///   (Gymnasium evaluates the distance before it; after is what the final-step
///   metric should score). Observations are taken after a forward pass, so the
///   fingertip is where the joints now are. Never terminates; T = 50.
/// * Expert: [`ReacherExpert`], inverse kinematics + joint-space PD.
pub struct Reacher {
    spec: EnvSpec,
    clock: EpisodeClock,
    sim: Sim,
    q: [usize; 4],
    v: [usize; 4],
    fingertip: usize,
    target: usize,
    /// The seed the target was drawn from ([`Task::Drawn`]).
    task_seed: u64,
}

/// The target's own random stream, apart from the arm's noise.
const TARGET_STREAM: u64 = 0x5EED_7A86_E700_0002;

impl Reacher {
    /// The env's spec.
    pub fn spec_for() -> EnvSpec {
        let mut obs_low = vec![
            -1.0,
            -1.0,
            -1.0,
            -1.0,
            -0.2,
            -0.2,
            -SPEED_BOUND,
            -SPEED_BOUND,
        ];
        let mut obs_high = vec![1.0, 1.0, 1.0, 1.0, 0.2, 0.2, SPEED_BOUND, SPEED_BOUND];
        // |fingertip| ≤ 0.21 and |target| ≤ 0.2; z is declared constant.
        obs_low.extend([-0.41, -0.41, 0.0]);
        obs_high.extend([0.41, 0.41, 0.0]);
        EnvSpec {
            id: "reacher".into(),
            version: 2,
            backend: Backend::Mujoco,
            obs_dim: 11,
            act_dim: 2,
            horizon: 50,
            dt: 0.02,
            metric: Metric::FinalReward,
            num_tasks: 1,
            obs_low,
            obs_high,
            // The arm's configuration (cos θ, sin θ of both joints): the
            // fingertip's place without the target.
            goal_space: vec![0, 1, 2, 3],
            goal_reference: vec![],
            task_entries: vec![],
            goal_low: vec![],
            goal_high: vec![],
            forward_velocity: None,
        }
    }

    /// Compiles the model and resolves its names.
    pub fn new() -> Result<Self, crate::error::BuildError> {
        let sim = Sim::from_xml_str(
            REACHER_MJCF,
            "crates/onedemo-envs/assets/mjcf/reacher/reacher.xml",
        )?;
        let (mut q, mut v) = ([0; 4], [0; 4]);
        for (k, n) in ["joint0", "joint1", "target_x", "target_y"]
            .into_iter()
            .enumerate()
        {
            (q[k], v[k]) = sim.joint_address(n)?;
        }
        let body = |n: &str| sim.id(ObjKind::Body, n);
        Ok(Self {
            spec: Self::spec_for(),
            clock: EpisodeClock::default(),
            q,
            v,
            fingertip: body("fingertip")?,
            target: body("target")?,
            task_seed: 0,
            sim,
        })
    }

    fn observe(&self) -> Vec<f32> {
        let (q, v) = (self.sim.qpos(), self.sim.qvel());
        let (t1, t2) = (q[self.q[0]], q[self.q[1]]);
        let f = self.sim.body_pos(self.fingertip);
        let t = self.sim.body_pos(self.target);
        [
            t1.cos(),
            t2.cos(),
            t1.sin(),
            t2.sin(),
            q[self.q[2]],
            q[self.q[3]],
            v[self.v[0]],
            v[self.v[1]],
            f[0] - t[0],
            f[1] - t[1],
            f[2] - t[2],
        ]
        .map(|x| x as f32)
        .to_vec()
    }
}

/// Reacher's default camera (issue 30): the arena from straight above.
const REACHER_VIEW: crate::mujoco::Viewpoint = crate::mujoco::Viewpoint {
    track: None,
    lookat: [0.0, 0.0, 0.0],
    distance: 0.55,
    azimuth: 90.0,
    elevation: -90.0,
    objects: &["target"],
};

impl Env for Reacher {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
        let task_seed = match task {
            Some(Task::Drawn { seed: t }) => t,
            None | Some(Task::Empty) => seed,
            Some(task) => {
                return Err(EnvError::BadTask {
                    env: self.spec.id.clone(),
                    task,
                });
            }
        };
        let mut rng = Rng::seed_from_u64(seed);
        self.sim.reset();
        let noise: Vec<f64> = (0..4).map(|_| uniform(&mut rng, -0.1, 0.1)).collect();
        self.task_seed = task_seed;
        let mut target_rng = Rng::seed_from_u64(task_seed ^ TARGET_STREAM);
        let goal = loop {
            let g = [
                uniform(&mut target_rng, -0.2, 0.2),
                uniform(&mut target_rng, -0.2, 0.2),
            ];
            if (g[0] * g[0] + g[1] * g[1]).sqrt() < 0.2 {
                break g;
            }
        };
        let vel: Vec<f64> = (0..2).map(|_| uniform(&mut rng, -0.005, 0.005)).collect();
        let (q, v) = (self.q, self.v);
        let qpos = self.sim.qpos_mut();
        qpos[q[0]] += noise[0];
        qpos[q[1]] += noise[1];
        qpos[q[2]] = goal[0];
        qpos[q[3]] = goal[1];
        let qvel = self.sim.qvel_mut();
        qvel[v[0]] = vel[0];
        qvel[v[1]] = vel[1];
        self.sim
            .forward()
            .map_err(env_error(&self.spec, self.clock.steps()))?;
        self.clock.start();
        Ok(self.observe())
    }

    fn task(&self) -> Task {
        Task::Drawn {
            seed: self.task_seed,
        }
    }

    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let a = self.clock.begin_step(&self.spec, action)?;
        let ctrl: Vec<f64> = a.iter().map(|x| f64::from(*x)).collect();
        self.sim
            .set_ctrl(&ctrl)
            .map_err(env_error(&self.spec, self.clock.steps()))?;
        for _ in 0..FRAME_SKIP {
            self.sim
                .step()
                .map_err(env_error(&self.spec, self.clock.steps()))?;
        }
        self.sim
            .forward()
            .map_err(env_error(&self.spec, self.clock.steps()))?;
        let obs = self.observe();
        let distance = (obs[8] * obs[8] + obs[9] * obs[9] + obs[10] * obs[10]).sqrt();
        let control: f32 = a.iter().map(|x| x * x).sum();
        let truncated = self.clock.tick(&self.spec, false);
        Ok(StepOutcome {
            obs,
            reward: -distance - control,
            terminated: false,
            truncated,
            parts: vec![
                RewardPart {
                    name: "distance",
                    value: -distance,
                },
                RewardPart {
                    name: "control",
                    value: -control,
                },
            ],
        })
    }

    /// MuJoCo's renderer, from straight above the arena; the target in
    /// the object colour.
    fn render(
        &self,
        spec: &onedemo_core::render::RenderSpec,
    ) -> Result<onedemo_core::render::Frame, onedemo_core::render::RenderError> {
        crate::mujoco::render(
            &self.sim,
            &self.spec.id,
            self.clock.was_reset(),
            spec,
            &REACHER_VIEW,
            &[],
        )
    }
}

/// The scripted expert: inverse kinematics for the target (the elbow branch
/// nearer the current elbow angle), then PD in joint space.
#[derive(Debug, Clone, Default)]
pub struct ReacherExpert;

/// The joint angles putting the fingertip at (x, y), choosing the elbow sign.
fn inverse_kinematics(x: f64, y: f64, elbow_sign: f64) -> [f64; 2] {
    let [l1, l2] = LINKS;
    let r2 = (x * x + y * y).clamp((l2 - l1).powi(2), (l1 + l2).powi(2));
    let c2 = ((r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = elbow_sign * c2.acos();
    let t1 = y.atan2(x) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
    [t1, t2]
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

impl Policy for ReacherExpert {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let o: Vec<f64> = obs.iter().map(|x| f64::from(*x)).collect();
        let theta = [o[2].atan2(o[0]), o[3].atan2(o[1])];
        let sign = if theta[1] >= 0.0 { 1.0 } else { -1.0 };
        let goal = inverse_kinematics(o[4], o[5], sign);
        let (kp, kd) = (EXPERT_KP, EXPERT_KD);
        for k in 0..2 {
            let e = wrap(goal[k] - theta[k]);
            action[k] = (kp * e - kd * o[6 + k]).clamp(-1.0, 1.0) as f32;
        }
    }
}

/// PD gains of the expert, per unit of normalised torque (200 N·m): with the
/// joints' inertia ≈ 1 kg·m² (armature) this is a critically damped response
/// of ω ≈ 12 rad/s (200·kp = ω², 200·kd + 1 = 2ω), settling well within 1 s.
const EXPERT_KP: f64 = 0.72;
/// See [`EXPERT_KP`].
const EXPERT_KD: f64 = 0.115;
