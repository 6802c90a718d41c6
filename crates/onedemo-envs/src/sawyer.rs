//! Sawyer Reach and Sawyer Pick: a Sawyer-like arm whose hand follows a
//! mocap target, over a table with a 4 cm block (on MuJoCo; feature `mujoco`).

use crate::mujoco::{ObjKind, Sim, env_error};
use onedemo_core::env::{
    Backend, Env, EnvError, EnvSpec, EpisodeClock, Metric, RewardPart, StepOutcome,
};
use onedemo_core::seed::{Rng, uniform};
use onedemo_core::task::Task;
use rand::SeedableRng;

/// The model, compiled into the binary.
pub const SAWYER_MJCF: &str = include_str!("../assets/mjcf/sawyer/sawyer.xml");
/// MuJoCo steps per action (the authors' frame_skip): dt = 5 × 0.01 s.
const FRAME_SKIP: usize = 5;
/// Each env step adds a[0:3] × this (m) to the hand's target (the authors' envs).
pub const ACTION_SCALE: f64 = 0.01;
/// Where the grip point's target may go: x, y, z lower and upper bounds (m);
/// the authors' reach workspace widened in y and lowered to the table (their
/// hand_low/high: (−0.2, 0.55, 0.05)/(0.2, 0.75, 0.3)). The far corners are
/// within 0.03 m of the arm's full stretch (shoulder to wrist ≤ 0.8 m).
/// z ≥ 0.02 puts the grip point at the height of a block's centre on the
/// table, the fingertips at the table's surface.
pub const WORKSPACE: [[f64; 2]; 3] = [[-0.2, 0.2], [0.45, 0.8], [0.02, 0.3]];
/// The grip point's start (m).
pub const HAND_START: [f64; 3] = [0.0, 0.6, 0.2];
/// Where the block is placed at reset (x, y bounds; it rests on the table).
pub const BLOCK_RANGE: [[f64; 2]; 2] = [[-0.15, 0.15], [0.5, 0.75]];
/// The block's half size (m).
pub const BLOCK_HALF: f64 = 0.02;
/// The mocap body sits this far above the grip point (the hand frame is at
/// the wrist pivot, the grip site 0.215 m below it).
const GRIP_OFFSET: f64 = 0.215;
/// Finger joint travel: 0 = open, this = closed (m).
const FINGER_TRAVEL: f64 = 0.04;
/// Finger separation when open (inner faces, m).
const OPEN_WIDTH: f64 = 0.09;
/// Mixed into Reach's task seed, so the goal's draw is not the block's.
const GOAL_STREAM: u64 = 0x5EED_6A0A_1000_0000;
/// Simulated seconds the arm settles into its start pose when the env is built.
const SETTLE_S: f64 = 1.0;

/// Which of the two tasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SawyerTask {
    /// `sawyer-reach`: move the hand to a goal anywhere in the workspace.
    Reach,
    /// `sawyer-pick`: move to the block and close the gripper around it.
    Pick,
}

impl SawyerTask {
    /// The env id.
    pub fn id(self) -> &'static str {
        match self {
            SawyerTask::Reach => "sawyer-reach",
            SawyerTask::Pick => "sawyer-pick",
        }
    }
}

/// **Sawyer Reach** (`sawyer-reach`) and **Sawyer Pick** (`sawyer-pick`),
/// version 1, MuJoCo backend.
///
/// | obs | meaning | | action | meaning |
/// |---|---|---|---|---|
/// | 0..3 | hand (grip point) x, y, z (m) | | 0..3 | hand target += 0.01·a (m), clipped to the workspace |
/// | 3..6 | hand velocity (m/s) | | 3 | gripper: −1 open … +1 closed |
/// | 6 | gripper opening (m: 0.09 open, 0.01 closed on nothing) | | | |
/// | 7, 8 | right, left finger touching the block (0/1) | | | |
/// | 9..12 | block x, y, z (m) | | | |
/// | 12..15 | block velocity (m/s) | | | |
/// | 15..18 | goal x, y, z (m) | | | |
/// | 18..21 | hand − block | | | |
/// | 21..24 | hand − goal | | | |
///
/// * The hand is welded to a mocap body (fact, as in the authors' envs); the
///   arm's 7 joints are passive and follow. timestep 0.01 s, frame_skip 5.
/// * Reset: the arm in its settled start pose with the grip point at
///   (0, 0.6, 0.2), fingers open; the block flat on the table, uniform in
///   x ∈ [−0.15, 0.15], y ∈ [0.5, 0.75].
///   Reach: goal uniform in the workspace, drawn from the task's seed
///   ([`Task::Drawn`], by default the reset seed): the task, so the
///   protocol's evaluation episode poses the demo's goal from a fresh start
///   (version 2; in version 1 it came from the reset seed, and every
///   evaluation episode asked for another goal than its demo showed).
///   The block is a distractor.
///   Pick: the goal is the block's start.
/// * Reward, after the step. Reach: −‖hand − goal‖ (part `distance`).
///   Pick: −‖hand − block‖ (part `distance`) + 1 while both fingers touch
///   the block and the gripper is closing, a[3] > 0 (part `grasp`).
/// * Never terminates; T = 100 (Reach), 150 (Pick). Metric: final reward.
pub struct Sawyer {
    task: SawyerTask,
    spec: EnvSpec,
    clock: EpisodeClock,
    sim: Sim,
    mocap: usize,
    grip: usize,
    block_q: usize,
    block_v: usize,
    block_geom: usize,
    fingers: [usize; 2],
    finger_q: [usize; 2],
    /// The settled start pose (qpos of the whole model).
    home: Vec<f64>,
    /// The grip point's target (the mocap, less the grip offset).
    target: [f64; 3],
    goal: [f64; 3],
    /// The seed Reach's goal was drawn from ([`Task::Drawn`]).
    task_seed: u64,
    last_hand: [f64; 3],
}

impl Sawyer {
    /// The spec of `task`.
    pub fn spec_for(task: SawyerTask) -> EnvSpec {
        let ws = WORKSPACE;
        // Bounds: the hand tracks its (clipped) target within a few cm; the
        // block stays on the table or falls to the floor at z = −0.8.
        let mut low = vec![ws[0][0] - 0.05, ws[1][0] - 0.05, ws[2][0] - 0.05];
        let mut high = vec![ws[0][1] + 0.05, ws[1][1] + 0.05, ws[2][1] + 0.05];
        // The opening is 0.01..0.09 m within the finger joints' limits, but
        // the weld can drive a finger into the block hard enough to bend it
        // past a limit (measured: 0.102 m under random actions); declared
        // with a margin of 5 cm either way.
        low.extend([-2.0, -2.0, -2.0, -0.05, 0.0, 0.0]);
        high.extend([2.0, 2.0, 2.0, OPEN_WIDTH + 0.05, 1.0, 1.0]);
        low.extend([-0.6, 0.2, -0.8, -10.0, -10.0, -10.0]);
        high.extend([0.6, 1.0, 0.6, 10.0, 10.0, 10.0]);
        let (goal_low, goal_high) = match task {
            SawyerTask::Reach => (
                [ws[0][0], ws[1][0], ws[2][0]],
                [ws[0][1], ws[1][1], ws[2][1]],
            ),
            SawyerTask::Pick => (
                [BLOCK_RANGE[0][0], BLOCK_RANGE[1][0], BLOCK_HALF],
                [BLOCK_RANGE[0][1], BLOCK_RANGE[1][1], BLOCK_HALF],
            ),
        };
        low.extend(goal_low);
        high.extend(goal_high);
        low.extend([-2.0; 6]);
        high.extend([2.0; 6]);
        EnvSpec {
            id: task.id().into(),
            // Reach 2: the goal is the episode's task (`Task::Drawn`), drawn
            // from the task seed, so evaluation poses the demo's goal (issue 31).
            version: match task {
                SawyerTask::Reach => 2,
                SawyerTask::Pick => 1,
            },
            backend: Backend::Mujoco,
            obs_dim: 24,
            act_dim: 4,
            horizon: match task {
                SawyerTask::Reach => 100,
                SawyerTask::Pick => 150,
            },
            dt: 0.05,
            metric: Metric::FinalReward,
            num_tasks: 1,
            obs_low: low.into_iter().map(|x: f64| x as f32).collect(),
            obs_high: high.into_iter().map(|x: f64| x as f32).collect(),
            // Where the hand ends up; for Pick also where the block does.
            goal_space: match task {
                SawyerTask::Reach => vec![0, 1, 2],
                SawyerTask::Pick => vec![0, 1, 2, 9, 10, 11],
            },
            goal_reference: vec![],
            // The goal (15..18) and the hand's offset to it (21..24): the
            // task of the episode, not where the arm or block is.
            task_entries: vec![15, 16, 17, 21, 22, 23],
            goal_low: vec![],
            goal_high: vec![],
            forward_velocity: None,
        }
    }

    /// Compiles the model, resolves its names and settles the arm into its
    /// start pose.
    pub fn new(task: SawyerTask) -> Result<Self, crate::error::BuildError> {
        let mut sim = Sim::from_xml_str(
            SAWYER_MJCF,
            "crates/onedemo-envs/assets/mjcf/sawyer/sawyer.xml",
        )?;
        let id = |sim: &Sim, kind, n: &str| sim.id(kind, n);
        let joint = |sim: &Sim, n: &str| sim.joint_address(n);
        let (block_q, block_v) = joint(&sim, "block")?;
        let finger_q = [joint(&sim, "r_close")?.0, joint(&sim, "l_close")?.0];
        let mocap = id(&sim, ObjKind::Body, "mocap")?;
        // Settle: hold the mocap at the start for SETTLE_S with the fingers
        // open, so every episode starts from the same resting arm pose.
        let start = [HAND_START[0], HAND_START[1], HAND_START[2] + GRIP_OFFSET];
        sim.set_mocap_pos(mocap, start)?;
        for _ in 0..(SETTLE_S / sim.timestep()).round() as usize {
            sim.step().map_err(|e| crate::error::BuildError::Model {
                model: "crates/onedemo-envs/assets/mjcf/sawyer/sawyer.xml".into(),
                what: format!("settling the arm: {e}"),
            })?;
        }
        let home = sim.qpos().to_vec();
        let mut env = Self {
            task,
            spec: Self::spec_for(task),
            clock: EpisodeClock::default(),
            mocap,
            grip: id(&sim, ObjKind::Site, "grip")?,
            block_q,
            block_v,
            block_geom: id(&sim, ObjKind::Geom, "block")?,
            fingers: [
                id(&sim, ObjKind::Geom, "rightfinger")?,
                id(&sim, ObjKind::Geom, "leftfinger")?,
            ],
            finger_q,
            home,
            target: HAND_START,
            goal: HAND_START,
            task_seed: 0,
            last_hand: HAND_START,
            sim,
        };
        env.last_hand = env.hand();
        Ok(env)
    }

    fn hand(&self) -> [f64; 3] {
        self.sim.site_pos(self.grip)
    }

    fn block(&self) -> [f64; 3] {
        let q = &self.sim.qpos()[self.block_q..self.block_q + 3];
        [q[0], q[1], q[2]]
    }

    /// Whether each finger (right, left) touches the block now.
    fn touching(&self) -> [bool; 2] {
        let mut t = [false; 2];
        for (a, b) in self.sim.contacts() {
            for (k, f) in self.fingers.iter().enumerate() {
                if (a == *f && b == self.block_geom) || (b == *f && a == self.block_geom) {
                    t[k] = true;
                }
            }
        }
        t
    }

    fn observe(&self) -> Vec<f32> {
        let hand = self.hand();
        let block = self.block();
        let dt = self.spec.dt;
        let vel: Vec<f64> = (0..3).map(|k| (hand[k] - self.last_hand[k]) / dt).collect();
        let q = self.sim.qpos();
        let opening = OPEN_WIDTH - q[self.finger_q[0]] - q[self.finger_q[1]];
        let touch = self.touching().map(|t| if t { 1.0 } else { 0.0 });
        let bv = &self.sim.qvel()[self.block_v..self.block_v + 3];
        let mut o: Vec<f64> = Vec::with_capacity(24);
        o.extend(hand);
        o.extend(vel);
        o.push(opening);
        o.extend(touch);
        o.extend(block);
        o.extend(bv);
        o.extend(self.goal);
        o.extend((0..3).map(|k| hand[k] - block[k]));
        o.extend((0..3).map(|k| hand[k] - self.goal[k]));
        o.into_iter().map(|x| x as f32).collect()
    }

    fn move_mocap(&mut self) -> Result<(), EnvError> {
        let t = self.target;
        self.sim
            .set_mocap_pos(self.mocap, [t[0], t[1], t[2] + GRIP_OFFSET])
            .map_err(env_error(&self.spec, self.clock.steps()))
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Sawyer's default camera (issue 30): the table from the front, above.
const SAWYER_VIEW: crate::mujoco::Viewpoint = crate::mujoco::Viewpoint {
    track: None,
    lookat: [0.0, 0.6, 0.3],
    distance: 1.6,
    azimuth: 240.0,
    elevation: -30.0,
    objects: &["block"],
};

impl Env for Sawyer {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
        let task_seed = match (self.task, task) {
            (SawyerTask::Reach, Some(Task::Drawn { seed: t })) => t,
            (_, None | Some(Task::Empty)) => seed,
            (_, Some(task)) => {
                return Err(EnvError::BadTask {
                    env: self.spec.id.clone(),
                    task,
                });
            }
        };
        let mut rng = Rng::seed_from_u64(seed);
        let block = [
            uniform(&mut rng, BLOCK_RANGE[0][0], BLOCK_RANGE[0][1]),
            uniform(&mut rng, BLOCK_RANGE[1][0], BLOCK_RANGE[1][1]),
        ];
        self.goal = match self.task {
            // Reach's task is its goal, drawn from the task's own seed
            // (version 2): a demo's goal is posed again from another start.
            SawyerTask::Reach => {
                let mut goal_rng = Rng::seed_from_u64(task_seed ^ GOAL_STREAM);
                WORKSPACE.map(|[lo, hi]| uniform(&mut goal_rng, lo, hi))
            }
            SawyerTask::Pick => [block[0], block[1], BLOCK_HALF],
        };
        self.task_seed = task_seed;
        self.sim.reset();
        self.sim.qpos_mut().copy_from_slice(&self.home);
        let b = self.block_q;
        self.sim.qpos_mut()[b..b + 7]
            .copy_from_slice(&[block[0], block[1], BLOCK_HALF, 1.0, 0.0, 0.0, 0.0]);
        self.target = HAND_START;
        self.move_mocap()?;
        self.sim
            .set_ctrl(&[0.0, 0.0])
            .map_err(env_error(&self.spec, self.clock.steps()))?;
        self.sim
            .forward()
            .map_err(env_error(&self.spec, self.clock.steps()))?;
        self.last_hand = self.hand();
        self.clock.start();
        Ok(self.observe())
    }

    fn task(&self) -> Task {
        match self.task {
            SawyerTask::Reach => Task::Drawn {
                seed: self.task_seed,
            },
            SawyerTask::Pick => Task::Empty,
        }
    }

    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let a = self.clock.begin_step(&self.spec, action)?;
        for k in 0..3 {
            let [lo, hi] = WORKSPACE[k];
            self.target[k] = (self.target[k] + ACTION_SCALE * f64::from(a[k])).clamp(lo, hi);
        }
        self.move_mocap()?;
        let close = (f64::from(a[3]) + 1.0) / 2.0 * FINGER_TRAVEL;
        self.sim
            .set_ctrl(&[close, close])
            .map_err(env_error(&self.spec, self.clock.steps()))?;
        self.last_hand = self.hand();
        for _ in 0..FRAME_SKIP {
            self.sim
                .step()
                .map_err(env_error(&self.spec, self.clock.steps()))?;
        }
        let obs = self.observe();
        let hand = self.hand();
        let (reward, parts) = match self.task {
            SawyerTask::Reach => {
                let d = -norm([0, 1, 2].map(|k| hand[k] - self.goal[k])) as f32;
                (
                    d,
                    vec![RewardPart {
                        name: "distance",
                        value: d,
                    }],
                )
            }
            SawyerTask::Pick => {
                let block = self.block();
                let d = -norm([0, 1, 2].map(|k| hand[k] - block[k])) as f32;
                // obs[7], obs[8]: the finger-contact flags observe() just read.
                let grasp = if obs[7] > 0.5 && obs[8] > 0.5 && a[3] > 0.0 {
                    1.0
                } else {
                    0.0
                };
                (
                    d + grasp,
                    vec![
                        RewardPart {
                            name: "distance",
                            value: d,
                        },
                        RewardPart {
                            name: "grasp",
                            value: grasp,
                        },
                    ],
                )
            }
        };
        let truncated = self.clock.tick(&self.spec, false);
        Ok(StepOutcome {
            obs,
            reward,
            terminated: false,
            truncated,
            parts,
        })
    }

    /// MuJoCo's renderer, the workspace from the front and above; Reach's
    /// goal (which the model does not contain) as a translucent green
    /// sphere, the block in the object colour.
    fn render(
        &self,
        spec: &onedemo_core::render::RenderSpec,
    ) -> Result<onedemo_core::render::Frame, onedemo_core::render::RenderError> {
        // Reach's goal lives only in the env; Pick's is the block's start,
        // where the block itself is drawn.
        let goal = crate::mujoco::Marker {
            pos: self.goal,
            radius: 0.03,
            rgba: [0.0, 0.62, 0.45, 0.5],
        };
        let markers = match self.task {
            SawyerTask::Reach => vec![goal],
            SawyerTask::Pick => vec![],
        };
        crate::mujoco::render(
            &self.sim,
            &self.spec.id,
            self.clock.was_reset(),
            spec,
            &SAWYER_VIEW,
            &markers,
        )
    }
}
