//! The environment contract (docs/environments.md, "The contract every
//! environment keeps").

use crate::render::{Frame, RenderError, RenderSpec};
use crate::task::Task;

/// How an env's episodes are scored (docs/evaluation.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// The reward of the last step: the paper's measure for every task but Hopper.
    FinalReward,
    /// The sum of rewards (Hopper, Pendulum).
    Return,
}

impl Metric {
    /// The metric's value on an episode's rewards; `None` for an empty episode.
    pub fn score(self, rewards: &[f32]) -> Option<f64> {
        match self {
            Metric::FinalReward => rewards.last().map(|r| f64::from(*r)),
            Metric::Return => {
                (!rewards.is_empty()).then(|| rewards.iter().map(|r| f64::from(*r)).sum())
            }
        }
    }

    /// The name used in configs, files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Metric::FinalReward => "final_reward",
            Metric::Return => "return",
        }
    }
}

/// Which simulator implements a task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// The pure-Rust rapier3d backend (always built).
    Rapier,
    /// Closed-form dynamics, no physics engine (pendulum).
    Analytic,
    /// Debian's MuJoCo through `onedemo-mujoco-sys` (cargo feature `mujoco`).
    Mujoco,
}

impl Backend {
    /// The name used on the command line and in demo metadata.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Rapier => "rapier",
            Backend::Analytic => "analytic",
            Backend::Mujoco => "mujoco",
        }
    }

    /// Parses [`Backend::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        [Backend::Rapier, Backend::Analytic, Backend::Mujoco]
            .into_iter()
            .find(|b| b.name() == name)
    }
}

/// The static description of an env.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnvSpec {
    /// Registry id, e.g. `point-multi-goal`.
    pub id: String,
    /// Bumped whenever dynamics, observations or rewards change, so stored
    /// demonstrations from an older version are recognised.
    pub version: u32,
    /// The simulator.
    pub backend: Backend,
    /// Observation size.
    pub obs_dim: usize,
    /// Action size; actions are normalised to [-1, 1].
    pub act_dim: usize,
    /// Horizon T: `truncated` is set on step T.
    pub horizon: usize,
    /// Control period in seconds (one `step`).
    pub dt: f64,
    /// The evaluation metric.
    pub metric: Metric,
    /// Number of distinct tasks (1 when the task is [`Task::Empty`]).
    pub num_tasks: usize,
    /// Per-dimension lower bound every observation respects.
    pub obs_low: Vec<f32>,
    /// Per-dimension upper bound every observation respects.
    pub obs_high: Vec<f32>,
    /// The observation entries that say "where the agent ends up" (a
    /// position, an arm configuration, an object's place) or, for an env
    /// with no place to end up, what it does (Hopper's behaviour features:
    /// forward velocity and torso height, issue 25): the space the
    /// goal-conditioned explorer draws its goals in and the coverage
    /// diagnostics plot. Empty when the env declares none. It carries no
    /// task information: it is a fixed selection of entries.
    #[serde(default)]
    pub goal_space: Vec<usize>,
    /// The goal space's box where the observation bounds are too loose to
    /// be one (Hopper's velocity bound ±10 m/s is a clip, not a range a
    /// hopper reaches): one lower corner entry per goal-space entry, in the
    /// observation's units. Empty: the box is the observation bounds of the
    /// goal-space entries.
    #[serde(default)]
    pub goal_low: Vec<f32>,
    /// The box's upper corner; empty exactly when `goal_low` is.
    #[serde(default)]
    pub goal_high: Vec<f32>,
    /// The observation entry of the body's forward velocity (m/s), for a
    /// locomotion task (Hopper: qvel x): the locomotion diagnostics (issue
    /// 25) integrate it over dt into the forward distance each trajectory
    /// covers. `None` for the tasks that go somewhere rather than move.
    #[serde(default)]
    pub forward_velocity: Option<usize>,
    /// The observation entries of a moving reference that the goal space
    /// can be taken relative to (`goal.relative = true`): entry by entry,
    /// φ(s) = s[goal_space] − s[goal_reference] — point-chase's target
    /// position, so that a goal is an offset from the target and reaching it
    /// means pursuit. Empty when the env declares none; else as long as
    /// `goal_space`. Like `goal_space` it is a fixed selection of entries.
    #[serde(default)]
    pub goal_reference: Vec<usize>,
    /// The observation entries that carry the task the env poses this
    /// episode and nothing of the agent's own state: a goal's position, the
    /// offset to it (Gymnasium-Robotics' `desired_goal` and what is derived
    /// from it). An explorer may leave them out of its input
    /// (`goal.hide_task_entries`, issue 31): to a task-agnostic explorer
    /// they are noise that changes every episode. Empty when the env
    /// declares none (the task is hidden, or not separable).
    #[serde(default)]
    pub task_entries: Vec<usize>,
}

impl EnvSpec {
    /// Errors unless `task` is absent or [`Task::Empty`]: for envs that hide
    /// nothing from the observation.
    pub fn require_empty_task(&self, task: Option<Task>) -> Result<(), EnvError> {
        match task {
            None | Some(Task::Empty) => Ok(()),
            Some(task) => Err(EnvError::BadTask {
                env: self.id.clone(),
                task,
            }),
        }
    }

    /// The goal-space entries of `obs` (empty when none is declared).
    pub fn goal_of(&self, obs: &[f32]) -> Vec<f32> {
        self.goal_space.iter().map(|&i| obs[i]).collect()
    }

    /// The goal space's box: the declared one ([`EnvSpec::goal_low`]), else
    /// the observation bounds of its entries: (low, high).
    pub fn goal_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        if self.goal_low.is_empty() {
            (self.goal_of(&self.obs_low), self.goal_of(&self.obs_high))
        } else {
            (self.goal_low.clone(), self.goal_high.clone())
        }
    }

    /// The box of s[goal_space] − s[goal_reference], from the observation
    /// bounds: [low_g − high_r, high_g − low_r] (empty when no reference is
    /// declared).
    pub fn relative_goal_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        let pick = |v: &[f32]| -> Vec<f32> { self.goal_reference.iter().map(|&i| v[i]).collect() };
        let (gl, gh) = self.goal_bounds();
        let (rl, rh) = (pick(&self.obs_low), pick(&self.obs_high));
        (
            gl.iter().zip(&rh).map(|(g, r)| g - r).collect(),
            gh.iter().zip(&rl).map(|(g, r)| g - r).collect(),
        )
    }

    /// The error for stepping an env that was never reset.
    pub fn not_reset(&self) -> EnvError {
        EnvError::NotRunning {
            env: self.id.clone(),
            why: "step called before reset",
        }
    }
}

/// `x` mapped from its declared bounds [lo, hi] to [−1, 1] (a degenerate
/// range maps to 0): the fixed scaling of observation views and of the goal
/// explorer's input (issue 31), one affine map with no running statistics.
pub fn to_unit(x: f32, lo: f32, hi: f32) -> f32 {
    if hi > lo {
        2.0 * (x - lo) / (hi - lo) - 1.0
    } else {
        0.0
    }
}

/// The inverse of [`to_unit`]: `u` in [−1, 1] back to [lo, hi] (an entry
/// whose bounds are equal maps back to `lo`).
pub fn from_unit(u: f32, lo: f32, hi: f32) -> f32 {
    if hi > lo {
        lo + 0.5 * (u + 1.0) * (hi - lo)
    } else {
        lo
    }
}

/// A named part of the reward, reported in the step info.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardPart {
    /// e.g. `distance`, `control`.
    pub name: &'static str,
    /// Its contribution (the parts sum to the reward).
    pub value: f32,
}

/// What one `step` returns, with Gymnasium's meaning of the flags.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutcome {
    /// The observation after the step.
    pub obs: Vec<f32>,
    /// The step's reward.
    pub reward: f32,
    /// A true terminal state was reached (stops bootstrapping).
    pub terminated: bool,
    /// The horizon T was reached (bootstrapping continues).
    pub truncated: bool,
    /// The reward's parts.
    pub parts: Vec<RewardPart>,
}

/// Errors from an env. The env's state is unchanged after any of them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// The action has the wrong number of entries.
    #[error("action has {found} entries, env `{env}` expects {expected}")]
    ActionSize {
        /// Env id.
        env: String,
        /// act_dim.
        expected: usize,
        /// What was given.
        found: usize,
    },
    /// An action entry is NaN or infinite.
    #[error("action entry {index} is {value}, not finite (env `{env}`)")]
    NonFiniteAction {
        /// Env id.
        env: String,
        /// The entry.
        index: usize,
        /// Its value.
        value: f32,
    },
    /// `step` before `reset`, or after the episode ended.
    #[error("env `{env}`: {why}")]
    NotRunning {
        /// Env id.
        env: String,
        /// Which of the two.
        why: &'static str,
    },
    /// The task does not belong to this env.
    #[error("env `{env}` has no task {task:?}")]
    BadTask {
        /// Env id.
        env: String,
        /// The rejected task.
        task: Task,
    },
    /// The simulator produced a non-finite state.
    #[error("env `{env}` diverged at step {step}: {what}")]
    Diverged {
        /// Env id.
        env: String,
        /// Step index.
        step: usize,
        /// What was non-finite.
        what: String,
    },
}

/// An environment, per docs/environments.md.
///
/// Only [`crate::rollout::rollout`] calls [`Env::step`] in the project, so the
/// episode bookkeeping (horizon, flags) lives in one place.
pub trait Env: Send {
    /// The env's static description.
    fn spec(&self) -> &EnvSpec;

    /// Starts an episode. Deterministic in `seed`; `task = None` draws the task
    /// from the seed, `Some` imposes it (evaluation with a demo's task).
    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError>;

    /// The current episode's task.
    fn task(&self) -> Task;

    /// Advances one control period. Actions are clipped to [-1, 1]; a
    /// non-finite entry or a wrong size is an error that leaves the env
    /// unchanged.
    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError>;

    /// A picture of the current state (issue 30; Gymnasium's `render_mode =
    /// "rgb_array"`). Optional: an env without a renderer answers
    /// [`RenderError::Unsupported`]. It must not change the state, and the
    /// same state on the same build gives the same pixels.
    fn render(&self, spec: &RenderSpec) -> Result<Frame, RenderError> {
        let _ = spec;
        Err(RenderError::Unsupported {
            env: self.spec().id.clone(),
        })
    }
}

/// Checks an action against the contract: the size, and every entry finite.
/// Returns the action clipped to [-1, 1].
pub fn check_action(spec: &EnvSpec, action: &[f32]) -> Result<Vec<f32>, EnvError> {
    if action.len() != spec.act_dim {
        return Err(EnvError::ActionSize {
            env: spec.id.clone(),
            expected: spec.act_dim,
            found: action.len(),
        });
    }
    if let Some(index) = action.iter().position(|a| !a.is_finite()) {
        return Err(EnvError::NonFiniteAction {
            env: spec.id.clone(),
            index,
            value: action[index],
        });
    }
    Ok(action.iter().map(|a| a.clamp(-1.0, 1.0)).collect())
}

/// Episode bookkeeping shared by env implementations: the step counter, the
/// horizon and the "not running" errors.
#[derive(Debug, Clone, Default)]
pub struct EpisodeClock {
    steps: usize,
    running: bool,
}

impl EpisodeClock {
    /// Marks an episode as started.
    pub fn start(&mut self) {
        self.steps = 0;
        self.running = true;
    }

    /// Errors unless a step may be taken now.
    pub fn check_running(&self, spec: &EnvSpec) -> Result<(), EnvError> {
        if self.running {
            Ok(())
        } else if self.steps == 0 {
            Err(spec.not_reset())
        } else {
            Err(EnvError::NotRunning {
                env: spec.id.clone(),
                why: "step called after the episode ended; call reset",
            })
        }
    }

    /// The checks before a step, in the contract's order: the episode is
    /// running, and the action is valid. Returns the action clipped to [-1, 1].
    /// Nothing has been changed when this errs.
    pub fn begin_step(&self, spec: &EnvSpec, action: &[f32]) -> Result<Vec<f32>, EnvError> {
        self.check_running(spec)?;
        check_action(spec, action)
    }

    /// Counts a completed step; returns `truncated` (horizon reached).
    /// `terminated` ends the episode too.
    pub fn tick(&mut self, spec: &EnvSpec, terminated: bool) -> bool {
        self.steps += 1;
        let truncated = self.steps >= spec.horizon && !terminated;
        if terminated || truncated {
            self.running = false;
        }
        truncated
    }

    /// Steps taken in this episode.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Whether an episode was ever started (there is a state to show, also
    /// after the episode ended).
    pub fn was_reset(&self) -> bool {
        self.running || self.steps > 0
    }
}
