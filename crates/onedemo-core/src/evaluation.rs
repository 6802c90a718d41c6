//! The evaluation protocol of `docs/evaluation.md`, for any demo-conditioned
//! agent (One-Demo and every baseline alike).
//!
//! For each demonstration d of the env's committed set: reset the env with an
//! *evaluation* seed (never d's own seed) and d's task, let the agent build a
//! policy from d alone (or d and n − 1 demos of the same task, paper Q5), roll
//! it out for the env's horizon, and record the env's metric. A run's score
//! is the mean over the demos. The agent never sees the demo set during
//! training: it enters only here.

use crate::algorithm::ComponentError;
use crate::demo::Demonstration;
use crate::env::Env;
use crate::policy::Policy;
use crate::rollout::{RolloutError, rollout};
use crate::task::Task;

/// How demonstrations and evaluation episodes are paired.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvalSettings {
    /// Demo d is evaluated from reset seed `seed_offset + d.seed`: distinct
    /// from every demo seed, and the same for every run and baseline.
    pub seed_offset: u64,
    /// Demonstrations given per evaluation episode (paper Q5; 1 = one-shot).
    pub demos: usize,
}

impl Default for EvalSettings {
    fn default() -> Self {
        Self {
            seed_offset: 1_000_000,
            demos: 1,
        }
    }
}

/// Why an evaluation could not run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// No demonstrations to evaluate on.
    #[error("the demo set is empty")]
    NoDemos,
    /// `demos` was 0.
    #[error("at least one demonstration per episode is needed (demos = 0)")]
    ZeroDemos,
    /// An evaluation seed equals a demo's seed: the agent would be scored on
    /// the demo's own episode.
    #[error(
        "evaluation seed {seed} of demo {demo} is the seed of a demonstration; choose another seed_offset"
    )]
    SeedCollision {
        /// Demo index.
        demo: usize,
        /// The seed.
        seed: u64,
    },
    /// Fewer demos than requested share a demo's task.
    #[error(
        "{requested} demos per episode requested, but only {available} demos share demo {demo}'s task {task:?}"
    )]
    NotEnoughDemos {
        /// Demo index.
        demo: usize,
        /// Its task.
        task: Task,
        /// Requested per episode.
        requested: usize,
        /// Demos with that task in the set.
        available: usize,
    },
    /// The agent failed to build a policy.
    #[error("agent `{agent}`: {source}")]
    Agent {
        /// The agent's name.
        agent: String,
        /// Its error.
        source: ComponentError,
    },
    /// The rollout failed (e.g. the policy produced NaN).
    #[error("agent `{agent}` on demo {demo}: {source}")]
    Rollout {
        /// The agent's name.
        agent: String,
        /// Demo index.
        demo: usize,
        /// The error.
        source: RolloutError,
    },
}

/// Something evaluated by the protocol: builds a policy from demonstrations.
pub trait DemoAgent {
    /// A short name for tables and errors (`one-demo`, `bc-1-demo`, …).
    fn name(&self) -> &str;
    /// The policy for one evaluation episode. `demos[0]` is the demo being
    /// evaluated (index `index` of the set); the rest share its task.
    fn policy<'a>(
        &'a mut self,
        demos: &[&Demonstration],
        index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError>;
}

/// One evaluation episode.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DemoScore {
    /// Index of the demo in the set.
    pub demo: usize,
    /// The evaluation episode's reset seed.
    pub seed: u64,
    /// The demo's task, imposed on the episode.
    pub task: Task,
    /// The env's metric on the episode.
    pub score: f64,
    /// The final step's reward parts.
    pub parts: Vec<(String, f64)>,
}

/// The scores of one agent over the demo set.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvalReport {
    /// The agent's name.
    pub agent: String,
    /// One entry per demo.
    pub episodes: Vec<DemoScore>,
    /// Mean score over the demos (docs/evaluation.md, step 3).
    pub mean: f64,
}

/// The evaluation seed of each demo (checked distinct from every demo seed).
pub fn eval_seeds(demos: &[Demonstration], settings: &EvalSettings) -> Result<Vec<u64>, EvalError> {
    let seeds: Vec<u64> = demos
        .iter()
        .map(|d| d.meta.seed.wrapping_add(settings.seed_offset))
        .collect();
    for (demo, seed) in seeds.iter().enumerate() {
        if demos.iter().any(|d| d.meta.seed == *seed) {
            return Err(EvalError::SeedCollision { demo, seed: *seed });
        }
    }
    Ok(seeds)
}

/// For each demo, the indices of the demos given with it: itself first, then
/// the next `n − 1` demos of the set (cyclically) that share its task.
pub fn demo_groups(demos: &[Demonstration], n: usize) -> Result<Vec<Vec<usize>>, EvalError> {
    if n == 0 {
        return Err(EvalError::ZeroDemos);
    }
    let len = demos.len();
    (0..len)
        .map(|d| {
            let task = demos[d].trajectory.task();
            let group: Vec<usize> = (0..len)
                .map(|k| (d + k) % len)
                .filter(|j| demos[*j].trajectory.task() == task)
                .take(n)
                .collect();
            if group.len() < n {
                return Err(EvalError::NotEnoughDemos {
                    demo: d,
                    task,
                    requested: n,
                    available: group.len(),
                });
            }
            Ok(group)
        })
        .collect()
}

/// Runs the protocol for `agent` on `env` over the demo set.
pub fn evaluate(
    env: &mut dyn Env,
    demos: &[Demonstration],
    agent: &mut dyn DemoAgent,
    settings: &EvalSettings,
) -> Result<EvalReport, EvalError> {
    if demos.is_empty() {
        return Err(EvalError::NoDemos);
    }
    let seeds = eval_seeds(demos, settings)?;
    let groups = demo_groups(demos, settings.demos)?;
    let metric = env.spec().metric;
    let name = agent.name().to_string();
    let mut episodes = Vec::with_capacity(demos.len());
    for (d, group) in groups.iter().enumerate() {
        let given: Vec<&Demonstration> = group.iter().map(|j| &demos[*j]).collect();
        let task = demos[d].trajectory.task();
        let mut policy = agent.policy(&given, d).map_err(|source| EvalError::Agent {
            agent: name.clone(),
            source,
        })?;
        let episode = rollout(env, &mut policy, seeds[d], Some(task)).map_err(|source| {
            EvalError::Rollout {
                agent: name.clone(),
                demo: d,
                source,
            }
        })?;
        episodes.push(DemoScore {
            demo: d,
            seed: seeds[d],
            task,
            score: episode.trajectory.score(metric),
            parts: episode
                .final_parts
                .iter()
                .map(|p| (p.name.to_string(), f64::from(p.value)))
                .collect(),
        });
    }
    let mean = episodes.iter().map(|e| e.score).sum::<f64>() / episodes.len() as f64;
    Ok(EvalReport {
        agent: name,
        episodes,
        mean,
    })
}

/// (score − random) / (expert − random) (docs/evaluation.md); `None` when the
/// expert is no better than random (the scale is undefined).
pub fn normalised_score(score: f64, random: f64, expert: f64) -> Option<f64> {
    let span = expert - random;
    (span.is_finite() && span > 0.0).then(|| (score - random) / span)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::DemoMeta;
    use crate::env::{Backend, EnvError, EnvSpec, EpisodeClock, Metric, StepOutcome};
    use crate::trajectory::{Trajectory, TrajectoryParts};

    /// A 1-d env whose task is a goal index g ∈ {0, 1}: reward −|x − g|.
    struct TwoGoals {
        spec: EnvSpec,
        clock: EpisodeClock,
        x: f32,
        goal: usize,
        resets: Vec<(u64, Option<Task>)>,
    }

    impl TwoGoals {
        fn new() -> Self {
            Self {
                spec: EnvSpec {
                    id: "two-goals".into(),
                    version: 1,
                    backend: Backend::Analytic,
                    obs_dim: 1,
                    act_dim: 1,
                    horizon: 4,
                    dt: 1.0,
                    metric: Metric::FinalReward,
                    num_tasks: 2,
                    obs_low: vec![-5.0],
                    obs_high: vec![5.0],
                    goal_space: vec![],
                    goal_reference: vec![],
                    task_entries: vec![],
                    goal_low: vec![],
                    goal_high: vec![],
                    forward_velocity: None,
                },
                clock: EpisodeClock::default(),
                x: 0.0,
                goal: 0,
                resets: vec![],
            }
        }
    }

    impl Env for TwoGoals {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
            self.resets.push((seed, task));
            self.goal = match task {
                Some(Task::Goal { index }) => index,
                _ => (seed % 2) as usize,
            };
            self.x = 0.0;
            self.clock.start();
            Ok(vec![self.x])
        }
        fn task(&self) -> Task {
            Task::Goal { index: self.goal }
        }
        fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
            let a = self.clock.begin_step(&self.spec, action)?;
            self.x += a[0] * 0.25;
            let truncated = self.clock.tick(&self.spec, false);
            Ok(StepOutcome {
                obs: vec![self.x],
                reward: -(self.x - self.goal as f32).abs(),
                terminated: false,
                truncated,
                parts: vec![],
            })
        }
    }

    fn demo(seed: u64, goal: usize) -> Demonstration {
        let sign = goal as f32;
        Demonstration {
            meta: DemoMeta {
                env_id: "two-goals".into(),
                env_version: 1,
                backend: Backend::Analytic,
                mujoco_version: None,
                expert: "test".into(),
                seed,
                metric: Metric::FinalReward,
                score: 0.0,
                created_by: "test".into(),
            },
            trajectory: Trajectory::new(TrajectoryParts {
                obs_dim: 1,
                act_dim: 1,
                observations: (0..5).map(|k| k as f32 * 0.25 * sign).collect(),
                actions: vec![sign; 4],
                rewards: vec![0.0; 4],
                terminated: false,
                truncated: true,
                task: Task::Goal { index: goal },
            })
            .expect("demo"),
        }
    }

    /// Reads the demo's last observation and drives toward it; records what
    /// it was given.
    struct Copycat {
        given: Vec<Vec<u64>>,
    }

    struct Toward(f32);

    impl Policy for Toward {
        fn act(&mut self, obs: &[f32], action: &mut [f32]) {
            action[0] = ((self.0 - obs[0]) * 4.0).clamp(-1.0, 1.0);
        }
    }

    impl DemoAgent for Copycat {
        fn name(&self) -> &str {
            "copycat"
        }
        fn policy<'a>(
            &'a mut self,
            demos: &[&Demonstration],
            _index: usize,
        ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
            self.given.push(demos.iter().map(|d| d.meta.seed).collect());
            let t = &demos[0].trajectory;
            Ok(Box::new(Toward(t.obs(t.len())[0])))
        }
    }

    #[test]
    fn the_protocol_uses_the_demos_task_and_fresh_seeds() {
        let demos = vec![demo(10, 0), demo(11, 1), demo(12, 1), demo(13, 0)];
        let mut env = TwoGoals::new();
        let mut agent = Copycat { given: vec![] };
        let report =
            evaluate(&mut env, &demos, &mut agent, &EvalSettings::default()).expect("evaluate");
        assert_eq!(report.episodes.len(), 4);
        let demo_seeds: Vec<u64> = demos.iter().map(|d| d.meta.seed).collect();
        for (k, (seed, task)) in env.resets.iter().enumerate() {
            // Reset with the demo's task, never with a demo's own seed.
            assert_eq!(*task, Some(demos[k].trajectory.task()));
            assert!(!demo_seeds.contains(seed));
        }
        // Copying the demo's end point reaches the imposed goal.
        assert!(report.mean > -1e-6, "{report:?}");
        assert_eq!(agent.given, vec![vec![10], vec![11], vec![12], vec![13]]);
    }

    #[test]
    fn several_demos_share_the_task_and_too_many_is_an_error() {
        let demos = vec![demo(10, 0), demo(11, 1), demo(12, 1), demo(13, 0)];
        let groups = demo_groups(&demos, 2).expect("groups");
        assert_eq!(groups, vec![vec![0, 3], vec![1, 2], vec![2, 1], vec![3, 0]]);
        assert!(matches!(
            demo_groups(&demos, 3),
            Err(EvalError::NotEnoughDemos { available: 2, .. })
        ));
        assert!(matches!(demo_groups(&demos, 0), Err(EvalError::ZeroDemos)));
        let mut env = TwoGoals::new();
        let r = evaluate(
            &mut env,
            &[],
            &mut Copycat { given: vec![] },
            &EvalSettings::default(),
        );
        assert!(matches!(r, Err(EvalError::NoDemos)));
    }

    #[test]
    fn an_evaluation_seed_equal_to_a_demo_seed_is_refused() {
        let demos = vec![demo(10, 0), demo(15, 1)];
        let settings = EvalSettings {
            seed_offset: 5,
            ..EvalSettings::default()
        };
        assert!(matches!(
            eval_seeds(&demos, &settings),
            Err(EvalError::SeedCollision { demo: 0, seed: 15 })
        ));
    }

    #[test]
    fn normalised_score_maps_random_to_0_and_expert_to_1() {
        assert_eq!(normalised_score(-1.0, -1.0, 0.0), Some(0.0));
        assert_eq!(normalised_score(0.0, -1.0, 0.0), Some(1.0));
        assert_eq!(normalised_score(-0.5, -1.0, 0.0), Some(0.5));
        assert_eq!(normalised_score(0.0, 0.0, 0.0), None);
    }
}
