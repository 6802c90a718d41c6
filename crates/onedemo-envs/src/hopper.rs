//! Hopper: a planar one-legged robot learns to hop forward (Gymnasium
//! Hopper-v3 semantics, on MuJoCo; feature `mujoco`).

use crate::mujoco::{Sim, env_error};
use onedemo_core::env::{
    Backend, Env, EnvError, EnvSpec, EpisodeClock, Metric, RewardPart, StepOutcome,
};
use onedemo_core::mlp_policy::MlpPolicy;
use onedemo_core::seed::{Rng, uniform};
use onedemo_core::task::Task;
use rand::SeedableRng;

/// The model, compiled into the binary.
pub const HOPPER_MJCF: &str = include_str!("../assets/mjcf/hopper/hopper.xml");
/// The expert: SAC's deterministic policy, trained by the project (see
/// `crates/onedemo-envs/assets/experts/hopper/README.md` for the command, seed and score).
pub const HOPPER_EXPERT_JSON: &str = include_str!("../assets/experts/hopper/policy.json");
/// MuJoCo steps per action (Gymnasium's frame_skip): dt = 4 × 0.002 s.
const FRAME_SKIP: usize = 4;
/// Gymnasium's `reset_noise_scale`: every qpos and qvel + U(±0.005).
const RESET_NOISE: f64 = 5e-3;
/// Gymnasium's `ctrl_cost_weight`.
const CTRL_COST: f32 = 1e-3;
/// Observed velocities are clipped to ±10 (Gymnasium).
const VEL_CLIP: f64 = 10.0;
/// Healthy while the torso is above this height (m)...
const MIN_Z: f64 = 0.7;
/// ...its pitch within ± this (rad)...
const MAX_ANGLE: f64 = 0.2;
/// ...and every state entry after x and z within ± this.
const STATE_RANGE: f64 = 100.0;

/// **Hopper** (`hopper`, version 1, MuJoCo backend).
///
/// | obs | meaning | | action | meaning |
/// |---|---|---|---|---|
/// | 0 | torso height z (m) | | 0 | thigh torque 200·a N·m |
/// | 1 | torso pitch (rad) | | 1 | leg torque 200·a N·m |
/// | 2, 3, 4 | thigh, leg, foot angles (rad) | | 2 | foot torque 200·a N·m |
/// | 5, 6 | ẋ, ż of the torso (m/s), clipped to ±10 | | | |
/// | 7 | pitch rate (rad/s), clipped to ±10 | | | |
/// | 8, 9, 10 | thigh, leg, foot rates (rad/s), clipped to ±10 | | | |
///
/// Gymnasium Hopper-v3, exactly (fact):
/// * Reset: qpos = [0, 1.25, 0, 0, 0, 0] + U(±0.005), qvel = U(±0.005), then a
///   forward pass (Gymnasium's `set_state`).
/// * Step: 4 × 0.002 s RK4 with the action held. Reward: forward velocity
///   (Δx / 0.008 s, part `forward`) + 1 (part `healthy`) − 1e-3·‖a‖² (part
///   `control`), all after the step.
/// * Terminates when unhealthy after the step: z ≤ 0.7, |pitch| ≥ 0.2, or
///   any of qpos[2:], qvel outside (−100, 100). Truncated at T = 1000.
/// * Metric: the return. Expert: a SAC policy trained by the project
///   (`crates/onedemo-envs/assets/experts/hopper/`).
pub struct Hopper {
    spec: EnvSpec,
    clock: EpisodeClock,
    sim: Sim,
    /// qpos indices of rootx, rootz, rooty, thigh, leg, foot.
    q: [usize; 6],
    /// qvel indices, same order.
    v: [usize; 6],
}

impl Hopper {
    /// The env's spec.
    pub fn spec_for() -> EnvSpec {
        use std::f32::consts::PI;
        // Heights and angles at a terminal step may pass the healthy ranges;
        // the bounds are what the model allows (the thigh and leg are limited
        // to [-150°, 0] and the foot to ±45°, softly, so a little more).
        let mut obs_low = vec![0.0, -PI, -2.8, -2.8, -1.0];
        let mut obs_high = vec![STATE_RANGE as f32, PI, 0.2, 0.2, 1.0];
        obs_low.extend([-VEL_CLIP as f32; 6]);
        obs_high.extend([VEL_CLIP as f32; 6]);
        EnvSpec {
            id: "hopper".into(),
            version: 1,
            backend: Backend::Mujoco,
            obs_dim: 11,
            act_dim: 3,
            horizon: 1000,
            dt: 0.008,
            metric: Metric::Return,
            num_tasks: 1,
            obs_low,
            obs_high,
            // Where a hopper "ends up" is its x position, which the
            // observation omits; what it *does* is its behaviour: forward
            // velocity (qvel x, entry 5) and torso height (entry 0), the
            // features issue 25 declares so that the goal explorer can ask
            // for gaits (a goal = a target speed and height, held at every
            // step). The box spans what a hopper does: from backing off at
            // 1 m/s to running at 4 m/s (the expert's mean is ≈ 2.3 m/s),
            // from crouching at the healthy limit 0.7 m to jumping at 1.7 m.
            goal_space: vec![5, 0],
            goal_reference: vec![],
            task_entries: vec![],
            goal_low: vec![-1.0, MIN_Z as f32],
            goal_high: vec![4.0, 1.7],
            forward_velocity: Some(5),
        }
    }

    /// Compiles the committed model and resolves its names.
    pub fn new() -> Result<Self, crate::error::BuildError> {
        Self::from_mjcf(
            HOPPER_MJCF,
            "crates/onedemo-envs/assets/mjcf/hopper/hopper.xml",
        )
    }

    /// The env on another hopper model with the same joint names (e.g.
    /// Gymnasium's own `hopper.xml`, to check that ours matches it).
    pub fn from_mjcf(xml: &str, name: &str) -> Result<Self, crate::error::BuildError> {
        let sim = Sim::from_xml_str(xml, name)?;
        let (mut q, mut v) = ([0; 6], [0; 6]);
        for (k, n) in [
            "rootx",
            "rootz",
            "rooty",
            "thigh_joint",
            "leg_joint",
            "foot_joint",
        ]
        .into_iter()
        .enumerate()
        {
            (q[k], v[k]) = sim.joint_address(n)?;
        }
        if sim.nq() != 6 || sim.nv() != 6 || sim.nu() != 3 {
            return Err(crate::error::BuildError::Model {
                model: name.into(),
                what: format!(
                    "a hopper has 6 qpos, 6 qvel and 3 actuators; this model has {}, {} and {}",
                    sim.nq(),
                    sim.nv(),
                    sim.nu()
                ),
            });
        }
        Ok(Self {
            spec: Self::spec_for(),
            clock: EpisodeClock::default(),
            q,
            v,
            sim,
        })
    }

    fn observe(&self) -> Vec<f32> {
        let (q, v) = (self.sim.qpos(), self.sim.qvel());
        let pos = self.q[1..].iter().map(|&i| q[i]);
        let vel = self.v.iter().map(|&i| v[i].clamp(-VEL_CLIP, VEL_CLIP));
        pos.chain(vel).map(|x| x as f32).collect()
    }

    /// Gymnasium's `is_healthy`: state_vector()[2:], z and pitch in range.
    fn healthy(&self) -> bool {
        let (q, v) = (self.sim.qpos(), self.sim.qvel());
        let (z, angle) = (q[self.q[1]], q[self.q[2]]);
        let state_ok = self.q[2..]
            .iter()
            .map(|&i| q[i])
            .chain(self.v.iter().map(|&i| v[i]))
            .all(|x| -STATE_RANGE < x && x < STATE_RANGE);
        state_ok && z > MIN_Z && -MAX_ANGLE < angle && angle < MAX_ANGLE
    }
}

/// Hopper's default camera (issue 30): the side view Gymnasium uses.
const HOPPER_VIEW: crate::mujoco::Viewpoint = crate::mujoco::Viewpoint {
    track: Some("torso"),
    lookat: [0.0, 0.0, 1.15],
    distance: 3.0,
    azimuth: 90.0,
    elevation: -15.0,
    objects: &[],
};

impl Env for Hopper {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
        self.spec.require_empty_task(task)?;
        let mut rng = Rng::seed_from_u64(seed);
        self.sim.reset();
        // qpos0 is [0, 1.25, 0, 0, 0, 0] (rootz's ref is 1.25), qvel0 is 0.
        for x in self.sim.qpos_mut() {
            *x += uniform(&mut rng, -RESET_NOISE, RESET_NOISE);
        }
        for x in self.sim.qvel_mut() {
            *x += uniform(&mut rng, -RESET_NOISE, RESET_NOISE);
        }
        self.sim
            .forward()
            .map_err(env_error(&self.spec, self.clock.steps()))?;
        self.clock.start();
        Ok(self.observe())
    }

    fn task(&self) -> Task {
        Task::Empty
    }

    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let a = self.clock.begin_step(&self.spec, action)?;
        let ctrl: Vec<f64> = a.iter().map(|x| f64::from(*x)).collect();
        let x_before = self.sim.qpos()[self.q[0]];
        self.sim
            .set_ctrl(&ctrl)
            .map_err(env_error(&self.spec, self.clock.steps()))?;
        for _ in 0..FRAME_SKIP {
            self.sim
                .step()
                .map_err(env_error(&self.spec, self.clock.steps()))?;
        }
        let x_after = self.sim.qpos()[self.q[0]];
        // Gymnasium's dt is timestep × frame_skip in f64 (0.008 exactly).
        let dt = self.sim.timestep() * FRAME_SKIP as f64;
        let forward = ((x_after - x_before) / dt) as f32;
        let control = CTRL_COST * a.iter().map(|x| x * x).sum::<f32>();
        let terminated = !self.healthy();
        let truncated = self.clock.tick(&self.spec, terminated);
        Ok(StepOutcome {
            obs: self.observe(),
            // With termination on, Gymnasium pays the healthy bonus on every
            // step, the terminal one included.
            reward: forward + 1.0 - control,
            terminated,
            truncated,
            parts: vec![
                RewardPart {
                    name: "forward",
                    value: forward,
                },
                RewardPart {
                    name: "healthy",
                    value: 1.0,
                },
                RewardPart {
                    name: "control",
                    value: -control,
                },
            ],
        })
    }

    /// MuJoCo's renderer, from the side, following the torso (Gymnasium's
    /// Hopper camera: 3 m away, slightly from above).
    fn render(
        &self,
        spec: &onedemo_core::render::RenderSpec,
    ) -> Result<onedemo_core::render::Frame, onedemo_core::render::RenderError> {
        // Posts every metre along the track, so forward motion shows
        // against the uniform floor.
        let x = self.sim.qpos()[self.q[0]];
        let posts: Vec<_> = ((x.floor() as i64 - 4)..=(x.floor() as i64 + 4))
            .map(|k| crate::mujoco::Marker {
                pos: [k as f64, 0.6, 0.0],
                radius: 0.05,
                rgba: [0.35, 0.35, 0.35, 1.0],
            })
            .collect();
        crate::mujoco::render(
            &self.sim,
            &self.spec.id,
            self.clock.was_reset(),
            spec,
            &HOPPER_VIEW,
            &posts,
        )
    }
}

/// The committed expert policy, validated (sizes 11 → 3, finite weights).
pub fn hopper_expert() -> Result<MlpPolicy, crate::error::BuildError> {
    let err = |what: String| crate::error::BuildError::Expert {
        path: "crates/onedemo-envs/assets/experts/hopper/policy.json".into(),
        what,
    };
    let p = MlpPolicy::from_json(HOPPER_EXPERT_JSON).map_err(|e| err(e.to_string()))?;
    if (p.input(), p.output()) != (11, 3) {
        return Err(err(format!(
            "maps {} → {}, hopper needs 11 → 3",
            p.input(),
            p.output()
        )));
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn healthy_obs(o: &[f32]) -> bool {
        let state_ok = o[1..].iter().all(|x| x.abs() < 100.0);
        state_ok && o[0] > 0.7 && o[1].abs() < 0.2
    }

    /// Gymnasium's termination rule, read off the observations: every step
    /// before the end is healthy, the terminal one is not.
    #[test]
    fn terminates_exactly_when_unhealthy() {
        let mut env = Hopper::new().expect("model");
        for (seed, push) in [(0, 0.0f32), (1, 0.5), (2, -0.8), (3, 1.0)] {
            let obs = env.reset(seed, None).expect("reset");
            assert!(healthy_obs(&obs), "reset must be healthy");
            assert!((obs[0] - 1.25).abs() <= 0.005 + 1e-6, "z {}", obs[0]);
            let mut steps = 0;
            loop {
                let s = env.step(&[push, -push, push]).expect("step");
                steps += 1;
                let parts: f32 = s.parts.iter().map(|p| p.value).sum();
                assert!((parts - s.reward).abs() < 1e-5);
                if s.terminated {
                    assert!(
                        !healthy_obs(&s.obs),
                        "seed {seed}: terminated while healthy"
                    );
                    break;
                }
                assert!(healthy_obs(&s.obs), "seed {seed}: unhealthy but running");
                assert!(!s.truncated, "a constant action should make it fall");
            }
            assert!(steps < 1000, "seed {seed}");
        }
    }

    #[test]
    fn the_committed_expert_loads_and_a_wrong_model_is_an_error() {
        let p = hopper_expert().expect("expert");
        assert_eq!((p.input(), p.output()), (11, 3));
        let err = Hopper::from_mjcf(crate::reacher::REACHER_MJCF, "reacher.xml")
            .err()
            .expect("reacher is no hopper");
        assert!(err.to_string().contains("rootx"), "{err}");
    }
}
