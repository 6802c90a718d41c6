//! What the agents trained on B observe (`observation`, `observation_hidden`, `observation_scaling`;
//! `onedemo_envs::view`, ADR 0011): the run's env and demos through the
//! view, and the full ones the references keep.

use onedemo_core::demo::Demonstration;
use onedemo_core::env::{Backend, Env};
use serde::{Deserialize, Serialize};

/// What the agents trained on B observe (`observation`;
/// `onedemo_envs::view`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservationKind {
    /// The env's whole observation (the paper).
    #[default]
    Full,
    /// Without the env's declared task entries (`EnvSpec::task_entries`,
    /// sawyer's goal and hand − goal): the task reaches One-Demo through
    /// the demo's trajectory alone (issue 31, docs/adr/0011).
    WithoutTask,
}

/// How the agents trained on B see each observation entry
/// (`observation_scaling`; `onedemo_envs::view`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservationScaling {
    /// As the env reports it (the paper).
    #[default]
    Raw,
    /// Mapped from the env's declared bounds to [−1, 1] (a fixed affine map).
    Bounds,
}

/// Why the agents' view could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ObservationError {
    /// The env cannot be seen that way (e.g. it declares no task entries).
    #[error(transparent)]
    View(#[from] onedemo_envs::view::ViewError),
    /// The second env instance, for the references, could not be built.
    #[error(transparent)]
    Make(#[from] onedemo_envs::MakeError),
    /// A demo could not be projected.
    #[error("{path}: a demo seen through the view: {what}")]
    Demo {
        /// The demo set.
        path: String,
        /// What failed.
        what: String,
    },
}

/// The whole observation, for the references (random, expert, BC (1 demo)),
/// beside a run whose agents see a view of it.
pub(crate) struct FullObservation {
    pub(crate) env: Box<dyn Env>,
    pub(crate) demos: Vec<Demonstration>,
    pub(crate) view: onedemo_envs::view::ObservationView,
}

/// The agents' env and demos under `config.observation`, and the full ones
/// for the references when they differ.
/// What the run's agents see: the config's `observation` and
/// `observation_scaling`, the env to build a second instance of for the
/// references, and the demo set's name for errors.
pub(crate) struct Observed<'a> {
    pub(crate) kind: ObservationKind,
    pub(crate) scaling: ObservationScaling,
    /// `observation_hidden`: entries of the full observation hidden as well.
    pub(crate) hidden: &'a [usize],
    pub(crate) env: &'a str,
    pub(crate) backend: Option<Backend>,
    pub(crate) demo_source: String,
}

/// The agents' env and demos, and the full ones when they differ.
pub(crate) struct Seen {
    pub(crate) env: Box<dyn Env>,
    pub(crate) demos: Vec<Demonstration>,
    pub(crate) full: Option<FullObservation>,
}

pub(crate) fn observed(
    config: &Observed<'_>,
    env: Box<dyn Env>,
    demos: Vec<Demonstration>,
) -> Result<Seen, ObservationError> {
    let view = match config.kind {
        ObservationKind::Full
            if config.scaling == ObservationScaling::Raw && config.hidden.is_empty() =>
        {
            return Ok(Seen {
                env,
                demos,
                full: None,
            });
        }
        ObservationKind::Full => onedemo_envs::view::ObservationView::full(env.spec()),
        ObservationKind::WithoutTask => {
            onedemo_envs::view::ObservationView::without_task(env.spec())?
        }
    };
    let view = view.hiding(env.spec(), config.hidden)?;
    let view = match config.scaling {
        ObservationScaling::Raw => view,
        ObservationScaling::Bounds => view.scaled(),
    };
    let seen = view_demos(&view, &demos, &config.demo_source)?;
    let full = FullObservation {
        env: onedemo_envs::make(config.env, config.backend)?,
        demos,
        view: view.clone(),
    };
    Ok(Seen {
        env: Box::new(onedemo_envs::view::Viewed::new(env, view)),
        demos: seen,
        full: Some(full),
    })
}

/// `demos` as `view` sees them.
pub(crate) fn view_demos(
    view: &onedemo_envs::view::ObservationView,
    demos: &[Demonstration],
    demo_source: &str,
) -> Result<Vec<Demonstration>, ObservationError> {
    demos
        .iter()
        .map(|d| {
            view.demo(d).map_err(|e| ObservationError::Demo {
                path: demo_source.to_string(),
                what: e.to_string(),
            })
        })
        .collect()
}

/// A policy that sees observations through a view: the agents of a run with
/// a view act in the env itself (`onedemo imitate`), so its rollouts are
/// demonstrations of the env, and π still sees what it was trained on.
pub(crate) struct ViewedPolicy<'a> {
    pub(crate) inner: Box<dyn onedemo_core::policy::Policy + 'a>,
    pub(crate) view: &'a onedemo_envs::view::ObservationView,
}

impl onedemo_core::policy::Policy for ViewedPolicy<'_> {
    fn reset(&mut self, task: onedemo_core::task::Task) {
        self.inner.reset(task);
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        self.inner.act(&self.view.project(obs), action);
    }
}
