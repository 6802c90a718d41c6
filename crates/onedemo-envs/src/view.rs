//! What the agents trained on B observe (`observation = "without_task"`,
//! issue 31): the env's observation less its declared task entries
//! ([`EnvSpec::task_entries`]).
//!
//! On Sawyer Reach the observation holds the episode's goal (obs 15..18) and
//! the hand's offset to it (21..24). In B those are random numbers the
//! explorer's behaviour has nothing to do with, constant over a trajectory:
//! a perfect name for each trajectory that the encoder can key on, and
//! inputs whose link to the actions π must learn to ignore. Only in a demo
//! do they agree with where the hand goes. With the view, E, π and the
//! baselines trained on B (no encoder, hindsight) never see them: the task
//! reaches One-Demo through the demo's trajectory alone, as the paper's
//! premise has it. The references (random, the expert, BC (1 demo)) keep
//! the full observation: they are the env's own scale and the baseline
//! that may use everything a demo shows.
//!
//! A view may also rescale ([`ObservationView::scaled`]): each kept entry
//! mapped from its declared bounds to [−1, 1]. The arm's positions span
//! ±0.2 m and its expert's gain is 60 per metre (a 1.7 cm error saturates
//! the action), so in metres the function π must fit is steep in tiny
//! inputs; a fixed affine map (no running statistics, so nothing drifts
//! between B and a demo) makes every entry O(1).

use onedemo_core::demo::Demonstration;
use onedemo_core::env::{Env, EnvError, EnvSpec, StepOutcome};
use onedemo_core::task::Task;
use onedemo_core::trajectory::{Trajectory, TrajectoryError};

/// Why a view cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ViewError {
    /// The env declares no task entries.
    #[error(
        "observation = \"without_task\" needs declared task entries, and env `{0}` declares none"
    )]
    NoTaskEntries(String),
    /// A goal-space (or reference) entry is also a task entry.
    #[error("env `{env}`: entry {entry} is both a goal-space and a task entry")]
    GoalIsTask {
        /// The env.
        env: String,
        /// The entry.
        entry: usize,
    },
    /// An entry to hide is not in the observation.
    #[error(
        "observation_hidden: env `{env}` has {obs_dim} observation entries, there is no entry {entry}"
    )]
    NoSuchEntry {
        /// The env.
        env: String,
        /// The entry asked for.
        entry: usize,
        /// The observation's size.
        obs_dim: usize,
    },
    /// An entry to hide is one the goal space (or its reference) reads.
    #[error(
        "observation_hidden: env `{env}`: entry {entry} is a goal-space entry, which the goal explorer and the hindsight baseline need"
    )]
    GoalHidden {
        /// The env.
        env: String,
        /// The entry.
        entry: usize,
    },
}

/// The observation entries kept, and the spec of the view.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationView {
    keep: Vec<usize>,
    /// Per kept entry (low, high) of the full spec when scaled.
    scale: Option<Vec<(f32, f32)>>,
    spec: EnvSpec,
}

impl ObservationView {
    /// The whole observation, unchanged.
    pub fn full(spec: &EnvSpec) -> Self {
        Self {
            keep: (0..spec.obs_dim).collect(),
            scale: None,
            spec: spec.clone(),
        }
    }

    /// The view of `spec` without its task entries.
    pub fn without_task(spec: &EnvSpec) -> Result<Self, ViewError> {
        if spec.task_entries.is_empty() {
            return Err(ViewError::NoTaskEntries(spec.id.clone()));
        }
        let keep: Vec<usize> = (0..spec.obs_dim)
            .filter(|i| !spec.task_entries.contains(i))
            .collect();
        Self::keeping(spec, keep)
    }

    /// This view with each entry mapped from its declared bounds to [−1, 1]
    /// (an entry whose bounds are equal maps to 0).
    pub fn scaled(mut self) -> Self {
        let bounds: Vec<(f32, f32)> = self
            .spec
            .obs_low
            .iter()
            .copied()
            .zip(self.spec.obs_high.iter().copied())
            .collect();
        // A declared goal box is in the observation's units: it scales with
        // its entries.
        let spec = &mut self.spec;
        for (k, &entry) in spec.goal_space.iter().enumerate() {
            let (lo, hi) = bounds[entry];
            if let Some(x) = spec.goal_low.get_mut(k) {
                *x = onedemo_core::env::to_unit(*x, lo, hi);
            }
            if let Some(x) = spec.goal_high.get_mut(k) {
                *x = onedemo_core::env::to_unit(*x, lo, hi);
            }
        }
        // Scaled, the entry is no longer in m/s: no forward distance from it.
        self.spec.forward_velocity = None;
        self.spec.obs_low = vec![-1.0; bounds.len()];
        self.spec.obs_high = vec![1.0; bounds.len()];
        self.scale = Some(bounds);
        self
    }

    /// This view without the full observation's `entries` as well: entries
    /// the agents on B should not see although the env does not declare them
    /// as the task (sawyer-reach's block, a distractor placed at random each
    /// episode and left where it is: in B it names each trajectory, as the
    /// task entries did, docs/results.md §13.9). Each must be an entry of the
    /// observation and none a goal-space entry.
    pub fn hiding(self, spec: &EnvSpec, entries: &[usize]) -> Result<Self, ViewError> {
        if entries.is_empty() {
            return Ok(self);
        }
        for &entry in entries {
            if entry >= spec.obs_dim {
                return Err(ViewError::NoSuchEntry {
                    env: spec.id.clone(),
                    entry,
                    obs_dim: spec.obs_dim,
                });
            }
            if spec.goal_space.contains(&entry) || spec.goal_reference.contains(&entry) {
                return Err(ViewError::GoalHidden {
                    env: spec.id.clone(),
                    entry,
                });
            }
        }
        let keep = self
            .keep
            .iter()
            .copied()
            .filter(|i| !entries.contains(i))
            .collect();
        let scaled = self.scale.is_some();
        let view = Self::keeping(spec, keep)?;
        Ok(if scaled { view.scaled() } else { view })
    }

    fn keeping(spec: &EnvSpec, keep: Vec<usize>) -> Result<Self, ViewError> {
        let at = |entry: usize| {
            keep.iter()
                .position(|k| *k == entry)
                .ok_or(ViewError::GoalIsTask {
                    env: spec.id.clone(),
                    entry,
                })
        };
        let goal_space = spec
            .goal_space
            .iter()
            .map(|e| at(*e))
            .collect::<Result<_, _>>()?;
        let goal_reference = spec
            .goal_reference
            .iter()
            .map(|e| at(*e))
            .collect::<Result<_, _>>()?;
        // A dropped velocity entry leaves no forward velocity to integrate.
        let forward_velocity = spec
            .forward_velocity
            .and_then(|e| keep.iter().position(|k| *k == e));
        let view = EnvSpec {
            forward_velocity,
            obs_dim: keep.len(),
            obs_low: keep.iter().map(|i| spec.obs_low[*i]).collect(),
            obs_high: keep.iter().map(|i| spec.obs_high[*i]).collect(),
            goal_space,
            goal_reference,
            task_entries: vec![],
            ..spec.clone()
        };
        Ok(Self {
            keep,
            scale: None,
            spec: view,
        })
    }

    /// The spec the agents see.
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// The kept entries of a full observation (scaled when the view is).
    pub fn project(&self, obs: &[f32]) -> Vec<f32> {
        match &self.scale {
            None => self.keep.iter().map(|i| obs[*i]).collect(),
            Some(bounds) => self
                .keep
                .iter()
                .zip(bounds)
                .map(|(i, (lo, hi))| onedemo_core::env::to_unit(obs[*i], *lo, *hi))
                .collect(),
        }
    }

    /// An observation of this view with its entries back in the env's own
    /// units (the kept entries, in the view's order; unchanged when the view
    /// is not scaled): for a scripted policy that steers by the env's
    /// coordinates, such as the covering explorers.
    pub fn in_env_units(&self, obs: &[f32]) -> Vec<f32> {
        match &self.scale {
            None => obs.to_vec(),
            Some(bounds) => obs
                .iter()
                .zip(bounds)
                .map(|(u, (lo, hi))| onedemo_core::env::from_unit(*u, *lo, *hi))
                .collect(),
        }
    }

    /// A full-observation trajectory as the view sees it.
    pub fn trajectory(&self, t: &Trajectory) -> Result<Trajectory, TrajectoryError> {
        let mut parts = t.clone().into_parts();
        parts.observations = parts
            .observations
            .chunks(parts.obs_dim)
            .flat_map(|o| self.project(o))
            .collect();
        parts.obs_dim = self.keep.len();
        Trajectory::new(parts)
    }

    /// A demonstration as the view sees it (its provenance unchanged).
    pub fn demo(&self, d: &Demonstration) -> Result<Demonstration, TrajectoryError> {
        Ok(Demonstration {
            meta: d.meta.clone(),
            trajectory: self.trajectory(&d.trajectory)?,
        })
    }
}

/// An env seen through an [`ObservationView`].
pub struct Viewed {
    inner: Box<dyn Env>,
    view: ObservationView,
}

impl Viewed {
    /// `inner` seen through `view` (built from `inner`'s spec).
    pub fn new(inner: Box<dyn Env>, view: ObservationView) -> Self {
        Self { inner, view }
    }

    /// The view.
    pub fn view(&self) -> &ObservationView {
        &self.view
    }
}

impl Env for Viewed {
    fn spec(&self) -> &EnvSpec {
        self.view.spec()
    }

    fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
        Ok(self.view.project(&self.inner.reset(seed, task)?))
    }

    fn task(&self) -> Task {
        self.inner.task()
    }

    fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let mut out = self.inner.step(action)?;
        out.obs = self.view.project(&out.obs);
        Ok(out)
    }

    /// The view changes what the agent observes, not the scene.
    fn render(
        &self,
        spec: &onedemo_core::render::RenderSpec,
    ) -> Result<onedemo_core::render::Frame, onedemo_core::render::RenderError> {
        self.inner.render(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use onedemo_core::env::{Backend, Metric};

    fn spec(task_entries: Vec<usize>) -> EnvSpec {
        EnvSpec {
            id: "toy".into(),
            version: 1,
            backend: Backend::Analytic,
            obs_dim: 5,
            act_dim: 1,
            horizon: 3,
            dt: 0.1,
            metric: Metric::FinalReward,
            num_tasks: 1,
            obs_low: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            obs_high: vec![10.0, 11.0, 12.0, 13.0, 14.0],
            goal_space: vec![0, 3],
            goal_reference: vec![],
            task_entries,
            goal_low: vec![],
            goal_high: vec![],
            forward_velocity: None,
        }
    }

    /// A scaled view's observation maps back to the env's units; an unscaled
    /// one is returned as it is.
    #[test]
    fn in_env_units_inverts_the_scaling_of_the_kept_entries() {
        let full = spec(vec![2]);
        let view = ObservationView::without_task(&full).expect("view").scaled();
        let obs = [2.5, 11.0, 7.0, 3.0, 9.0];
        let seen = view.project(&obs);
        assert_eq!(seen, vec![-0.5, 1.0, -1.0, 0.0]);
        let back = view.in_env_units(&seen);
        for (b, x) in back.iter().zip([2.5, 11.0, 3.0, 9.0]) {
            assert!((b - x).abs() < 1e-5, "{b} vs {x}");
        }
        let raw = ObservationView::without_task(&full).expect("view");
        assert_eq!(
            raw.in_env_units(&raw.project(&obs)),
            vec![2.5, 11.0, 3.0, 9.0]
        );
    }

    #[test]
    fn the_view_drops_the_task_entries_and_remaps_the_goal_space() {
        let v = ObservationView::without_task(&spec(vec![1, 2])).expect("view");
        assert_eq!(v.spec().obs_dim, 3);
        assert_eq!(v.spec().obs_low, vec![0.0, 3.0, 4.0]);
        assert_eq!(v.spec().goal_space, vec![0, 1]);
        assert!(v.spec().task_entries.is_empty());
        assert_eq!(v.project(&[5.0, 6.0, 7.0, 8.0, 9.0]), vec![5.0, 8.0, 9.0]);
        assert_eq!(
            ObservationView::without_task(&spec(vec![])),
            Err(ViewError::NoTaskEntries("toy".into()))
        );
        assert_eq!(
            ObservationView::without_task(&spec(vec![3])),
            Err(ViewError::GoalIsTask {
                env: "toy".into(),
                entry: 3
            })
        );
        let t = Trajectory::new(onedemo_core::trajectory::TrajectoryParts {
            obs_dim: 5,
            act_dim: 1,
            observations: (0..10).map(|x| x as f32).collect(),
            actions: vec![0.5],
            rewards: vec![1.0],
            terminated: false,
            truncated: true,
            task: Task::Empty,
        })
        .expect("trajectory");
        let seen = v.trajectory(&t).expect("projected");
        assert_eq!(seen.obs(0), &[0.0, 3.0, 4.0]);
        assert_eq!(seen.obs(1), &[5.0, 8.0, 9.0]);
        assert_eq!(seen.action(0), t.action(0));
        // Scaled: each kept entry from its bounds to [−1, 1].
        let scaled = ObservationView::full(&spec(vec![])).scaled();
        assert_eq!(scaled.spec().obs_high, vec![1.0; 5]);
        assert_eq!(
            scaled.project(&[0.0, 6.0, 12.0, 8.0, 9.0]),
            vec![-1.0, 0.0, 1.0, 0.0, 0.0]
        );
    }

    #[test]
    fn hidden_entries_leave_the_view_and_the_goal_space_is_remapped() {
        let s = spec(vec![1]);
        let v = ObservationView::without_task(&s)
            .expect("view")
            .hiding(&s, &[4, 2])
            .expect("hidden");
        assert_eq!(v.spec().obs_dim, 2);
        assert_eq!(v.spec().obs_low, vec![0.0, 3.0]);
        assert_eq!(v.spec().goal_space, vec![0, 1]);
        assert_eq!(v.project(&[5.0, 6.0, 7.0, 8.0, 9.0]), vec![5.0, 8.0]);
        // Scaled after hiding: the kept entries' own bounds.
        let scaled = ObservationView::full(&s)
            .hiding(&s, &[1])
            .expect("hidden")
            .scaled();
        assert_eq!(
            scaled.project(&[0.0, 6.0, 12.0, 13.0, 4.0]),
            vec![-1.0, 1.0, 1.0, -1.0]
        );
        // Hiding nothing is the view itself.
        assert_eq!(
            ObservationView::full(&s).hiding(&s, &[]),
            Ok(ObservationView::full(&s))
        );
        assert_eq!(
            ObservationView::full(&s).hiding(&s, &[5]),
            Err(ViewError::NoSuchEntry {
                env: "toy".into(),
                entry: 5,
                obs_dim: 5
            })
        );
        assert_eq!(
            ObservationView::full(&s).hiding(&s, &[2, 3]),
            Err(ViewError::GoalHidden {
                env: "toy".into(),
                entry: 3
            })
        );
    }
}
