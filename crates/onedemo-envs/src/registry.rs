//! The env registry: every task by id and backend, and each task's expert.

use crate::cylinder::{Cylinder, CylinderExpert};
use crate::pendulum::{Pendulum, PendulumExpert};
use crate::point_chase::{ChaseExpert, PointChase};
use crate::point_multi_goal::{MultiGoalExpert, PointMultiGoal};
use onedemo_core::env::{Backend, Env, EnvSpec};
use onedemo_core::policy::Policy;

/// Why an env could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MakeError {
    /// No task has this id.
    #[error("unknown env `{id}`; known envs: {known}")]
    UnknownEnv {
        /// The id asked for.
        id: String,
        /// The registered ids, comma-separated.
        known: String,
    },
    /// The backend failed to build the env (e.g. MuJoCo rejected a model).
    #[error("env `{id}` on `{backend}`: {message}")]
    Backend {
        /// The id.
        id: String,
        /// The backend.
        backend: &'static str,
        /// What failed.
        message: String,
    },
    /// The task has no expert in this build.
    #[error("env `{id}` has no expert: {why}")]
    NoExpert {
        /// The id.
        id: String,
        /// Why.
        why: &'static str,
    },
    /// The task exists, but not on this backend in this build.
    #[error("env `{id}` has no `{backend}` backend in this build (available: {available}){hint}")]
    UnavailableBackend {
        /// The id.
        id: String,
        /// The backend asked for.
        backend: &'static str,
        /// The backends it has here.
        available: String,
        /// How to get it, if possible.
        hint: &'static str,
    },
}

/// A registered task.
#[derive(Debug, Clone)]
pub struct EnvEntry {
    /// Its spec (on its default backend).
    pub spec: EnvSpec,
    /// The backends implemented in this build, default first.
    pub backends: Vec<Backend>,
    /// The expert's name (recorded in demo metadata).
    pub expert: &'static str,
}

/// Every registered task, in a stable order.
pub fn list() -> Vec<EnvEntry> {
    vec![
        EnvEntry {
            spec: PointChase::spec_for(),
            backends: point_backends(),
            expert: "pd-pursuit",
        },
        EnvEntry {
            spec: PointMultiGoal::spec_for(),
            backends: point_backends(),
            expert: "pd-to-goal",
        },
        EnvEntry {
            spec: Cylinder::spec_for(),
            backends: point_backends(),
            expert: "stage-and-push",
        },
        EnvEntry {
            spec: Pendulum::spec_for(),
            backends: vec![Backend::Analytic],
            expert: "energy-pump-pd",
        },
        #[cfg(feature = "mujoco")]
        EnvEntry {
            spec: crate::reacher::Reacher::spec_for(),
            backends: vec![Backend::Mujoco],
            expert: "ik-pd",
        },
        #[cfg(feature = "mujoco")]
        EnvEntry {
            spec: crate::hopper::Hopper::spec_for(),
            backends: vec![Backend::Mujoco],
            expert: "sac",
        },
        #[cfg(feature = "mujoco")]
        EnvEntry {
            spec: crate::sawyer::Sawyer::spec_for(crate::sawyer::SawyerTask::Reach),
            backends: vec![Backend::Mujoco],
            expert: "straight-to-goal",
        },
        #[cfg(feature = "mujoco")]
        EnvEntry {
            spec: crate::sawyer::Sawyer::spec_for(crate::sawyer::SawyerTask::Pick),
            backends: vec![Backend::Mujoco],
            expert: "hover-descend-close",
        },
    ]
}

/// MuJoCo's version string in this build (`None` without the `mujoco`
/// feature), for demo metadata.
pub fn mujoco_version() -> Option<String> {
    #[cfg(feature = "mujoco")]
    return Some(crate::mujoco::version());
    #[cfg(not(feature = "mujoco"))]
    None
}

/// The backends of the point tasks (point-chase, point-multi-goal, cylinder) in this build.
fn point_backends() -> Vec<Backend> {
    let mut b = vec![Backend::Rapier];
    if cfg!(feature = "mujoco") {
        b.push(Backend::Mujoco);
    }
    b
}

/// The hint for a MuJoCo request this build cannot serve.
const MUJOCO_HINT: &str = if cfg!(feature = "mujoco") {
    "; this task is not on MuJoCo yet"
} else {
    "; build with the `mujoco` cargo feature (`--features onedemo-envs/mujoco`) after `apt-get install libmujoco-dev libclang-dev`"
};

/// The ids of the tasks the paper runs on MuJoCo, which this build lacks.
const MUJOCO_ONLY: [&str; 4] = ["reacher", "hopper", "sawyer-reach", "sawyer-pick"];

/// Looks a task up by id.
pub fn entry(id: &str) -> Result<EnvEntry, MakeError> {
    list().into_iter().find(|e| e.spec.id == id).ok_or_else(|| {
        if MUJOCO_ONLY.contains(&id) {
            MakeError::UnavailableBackend {
                id: id.into(),
                backend: Backend::Mujoco.name(),
                available: "none".into(),
                hint: MUJOCO_HINT,
            }
        } else {
            MakeError::UnknownEnv {
                id: id.into(),
                known: list()
                    .iter()
                    .map(|e| e.spec.id.clone())
                    .collect::<Vec<_>>()
                    .join(", "),
            }
        }
    })
}

/// Makes the env `id` on `backend` (`None`: its default backend).
pub fn make(id: &str, backend: Option<Backend>) -> Result<Box<dyn Env>, MakeError> {
    let e = entry(id)?;
    let backend = backend.unwrap_or(e.backends[0]);
    if !e.backends.contains(&backend) {
        return Err(MakeError::UnavailableBackend {
            id: id.into(),
            backend: backend.name(),
            available: e
                .backends
                .iter()
                .map(|b| b.name())
                .collect::<Vec<_>>()
                .join(", "),
            hint: if backend == Backend::Mujoco {
                MUJOCO_HINT
            } else {
                ""
            },
        });
    }
    let failed = |message: String| MakeError::Backend {
        id: id.into(),
        backend: backend.name(),
        message,
    };
    Ok(match id {
        "point-chase" => Box::new(PointChase::with_backend(backend).map_err(failed)?),
        "point-multi-goal" => Box::new(
            PointMultiGoal::with_backend(crate::point_multi_goal::GoalLayout::Nominal, backend)
                .map_err(failed)?,
        ),
        "cylinder" => Box::new(Cylinder::with_backend(backend).map_err(failed)?),
        #[cfg(feature = "mujoco")]
        "reacher" => Box::new(crate::reacher::Reacher::new().map_err(failed)?),
        #[cfg(feature = "mujoco")]
        "hopper" => Box::new(crate::hopper::Hopper::new().map_err(failed)?),
        #[cfg(feature = "mujoco")]
        "sawyer-reach" => {
            Box::new(crate::sawyer::Sawyer::new(crate::sawyer::SawyerTask::Reach).map_err(failed)?)
        }
        #[cfg(feature = "mujoco")]
        "sawyer-pick" => {
            Box::new(crate::sawyer::Sawyer::new(crate::sawyer::SawyerTask::Pick).map_err(failed)?)
        }
        "pendulum" => Box::new(Pendulum::new()),
        // A registered id without a constructor is a bug in this file; say
        // so rather than building some other env.
        _ => return Err(failed("registered but not constructible".into())),
    })
}

/// The expert of task `id`: scripted, or for Hopper the committed SAC policy.
pub fn expert(id: &str) -> Result<Box<dyn Policy + Send>, MakeError> {
    entry(id)?;
    Ok(match id {
        "point-chase" => Box::new(ChaseExpert::default()),
        "point-multi-goal" => Box::new(MultiGoalExpert::default()),
        "cylinder" => Box::new(CylinderExpert::default()),
        #[cfg(feature = "mujoco")]
        "reacher" => Box::new(crate::reacher::ReacherExpert),
        #[cfg(feature = "mujoco")]
        "sawyer-reach" => Box::new(crate::sawyer_expert::ReachExpert),
        #[cfg(feature = "mujoco")]
        "sawyer-pick" => Box::new(crate::sawyer_expert::PickExpert),
        "pendulum" => Box::new(PendulumExpert),
        #[cfg(feature = "mujoco")]
        "hopper" => {
            Box::new(
                crate::hopper::hopper_expert().map_err(|message| MakeError::Backend {
                    id: id.into(),
                    backend: Backend::Mujoco.name(),
                    message,
                })?,
            )
        }
        _ => {
            return Err(MakeError::NoExpert {
                id: id.into(),
                why: "no expert is committed for it yet",
            });
        }
    })
}
