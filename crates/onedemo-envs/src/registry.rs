//! The env registry: every task by id and backend, and each task's expert.

use crate::cylinder::{Cylinder, CylinderExpert};
use crate::error::BuildError;
use crate::pendulum::{Pendulum, PendulumExpert};
use crate::point_chase::{ChaseExpert, PointChase};
use crate::point_multi_goal::{MultiGoalExpert, PointMultiGoal};
use onedemo_core::demo::DemoMeta;
use onedemo_core::env::{Backend, Env, EnvSpec};
use onedemo_core::policy::Policy;
use onedemo_core::task::Task;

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
    /// The backend failed to build the env or its expert (e.g. MuJoCo
    /// rejected a model).
    #[error("env `{id}` on `{backend}`: {source}")]
    Backend {
        /// The id.
        id: String,
        /// The backend.
        backend: &'static str,
        /// What failed.
        source: BuildError,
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

/// How to build a task, in a build that has its backend.
struct Constructors {
    spec: fn() -> EnvSpec,
    backends: fn() -> Vec<Backend>,
    make: fn(Backend) -> Result<Box<dyn Env>, BuildError>,
    expert: fn() -> Result<Box<dyn Policy + Send>, BuildError>,
}

/// Where an observation puts the agent (or what it moves) in a plane, for
/// pictures of paths: the map and the axes' names.
#[derive(Clone, Copy)]
struct Plane {
    position: fn(&[f32]) -> [f32; 2],
    axes: (&'static str, &'static str),
    /// The goals or targets an observation shows, in the same plane, and
    /// whether the episode's task poses each one.
    targets: fn(&[f32], Task) -> Vec<PlaneTarget>,
}

/// A goal or target in a [`Plane`], and whether the episode's task poses it.
pub type PlaneTarget = ([f32; 2], bool);

/// Everything the registry knows about one task: the one place each id is
/// listed.
struct Registration {
    id: &'static str,
    /// The expert's name (recorded in demo metadata).
    expert: &'static str,
    /// `None` where this build lacks the task's backend (MuJoCo).
    built: Option<Constructors>,
    plane: Option<Plane>,
}

/// `Some(constructors)` in builds with the `mujoco` feature, else `None`
/// (the expression is not compiled there).
macro_rules! on_mujoco {
    ($e:expr) => {{
        #[cfg(feature = "mujoco")]
        let built = Some($e);
        #[cfg(not(feature = "mujoco"))]
        let built: Option<Constructors> = None;
        built
    }};
}

/// The agent's (x, y): obs 0, 1 of every point task.
/// Point Chase: the agent, and the target it chases (obs 4, 5).
const CHASE_XY: Plane = Plane {
    position: |o| [o[0], o[1]],
    axes: ("x (m)", "y (m)"),
    targets: |o, _| vec![([o[4], o[5]], true)],
};

/// Point Multi-Goal: the agent, and the four goals (obs 4..12), the task's
/// one posed.
const MULTI_GOAL_XY: Plane = Plane {
    position: |o| [o[0], o[1]],
    axes: ("x (m)", "y (m)"),
    targets: |o, task| {
        (0..crate::point_multi_goal::NUM_GOALS)
            .map(|k| {
                let posed = task == Task::Goal { index: k };
                ([o[4 + 2 * k], o[5 + 2 * k]], posed)
            })
            .collect()
    },
};

/// Every task, in a stable order.
fn registrations() -> Vec<Registration> {
    vec![
        Registration {
            id: "point-chase",
            expert: "pd-pursuit",
            built: Some(Constructors {
                spec: PointChase::spec_for,
                backends: point_backends,
                make: |b| Ok(Box::new(PointChase::with_backend(b)?)),
                expert: || Ok(Box::new(ChaseExpert::default())),
            }),
            plane: Some(CHASE_XY),
        },
        Registration {
            id: "point-multi-goal",
            expert: "pd-to-goal",
            built: Some(Constructors {
                spec: PointMultiGoal::spec_for,
                backends: point_backends,
                make: |b| {
                    Ok(Box::new(PointMultiGoal::with_backend(
                        crate::point_multi_goal::GoalLayout::Nominal,
                        b,
                    )?))
                },
                expert: || Ok(Box::new(MultiGoalExpert::default())),
            }),
            plane: Some(MULTI_GOAL_XY),
        },
        Registration {
            id: "cylinder",
            expert: "stage-and-push",
            built: Some(Constructors {
                spec: Cylinder::spec_for,
                backends: point_backends,
                make: |b| Ok(Box::new(Cylinder::with_backend(b)?)),
                expert: || Ok(Box::new(CylinderExpert::default())),
            }),
            // The pushed cylinder (obs 4, 5): what the task is about.
            plane: Some(Plane {
                position: |o| [o[4], o[5]],
                axes: ("cylinder x (m)", "cylinder y (m)"),
                targets: |o, _| vec![([o[8], o[9]], true)],
            }),
        },
        Registration {
            id: "pendulum",
            expert: "energy-pump-pd",
            built: Some(Constructors {
                spec: Pendulum::spec_for,
                backends: || vec![Backend::Analytic],
                make: |_| Ok(Box::new(Pendulum::new())),
                expert: || Ok(Box::new(PendulumExpert)),
            }),
            // The pole's tip (cos θ, sin θ).
            plane: Some(Plane {
                position: |o| [o[1], o[0]],
                axes: ("sin θ", "cos θ"),
                // Upright.
                targets: |_, _| vec![([0.0, 1.0], true)],
            }),
        },
        Registration {
            id: "reacher",
            expert: "ik-pd",
            built: on_mujoco!(Constructors {
                spec: crate::reacher::Reacher::spec_for,
                backends: || vec![Backend::Mujoco],
                make: |_| Ok(Box::new(crate::reacher::Reacher::new()?)),
                expert: || Ok(Box::new(crate::reacher::ReacherExpert)),
            }),
            // The fingertip: target (obs 4, 5) + fingertip − target (8, 9).
            plane: Some(Plane {
                position: |o| [o[4] + o[8], o[5] + o[9]],
                axes: ("fingertip x (m)", "fingertip y (m)"),
                targets: |o, _| vec![([o[4], o[5]], true)],
            }),
        },
        Registration {
            id: "hopper",
            expert: "sac",
            built: on_mujoco!(Constructors {
                spec: crate::hopper::Hopper::spec_for,
                backends: || vec![Backend::Mujoco],
                make: |_| Ok(Box::new(crate::hopper::Hopper::new()?)),
                expert: || Ok(Box::new(crate::hopper::hopper_expert()?)),
            }),
            // Its x position is not observed.
            plane: None,
        },
        Registration {
            id: "sawyer-reach",
            expert: "straight-to-goal",
            built: on_mujoco!(Constructors {
                spec: || crate::sawyer::Sawyer::spec_for(crate::sawyer::SawyerTask::Reach),
                backends: || vec![Backend::Mujoco],
                make: |_| {
                    Ok(Box::new(crate::sawyer::Sawyer::new(
                        crate::sawyer::SawyerTask::Reach,
                    )?))
                },
                expert: || Ok(Box::new(crate::sawyer_expert::ReachExpert)),
            }),
            plane: Some(SAWYER_HAND),
        },
        Registration {
            id: "sawyer-pick",
            expert: "hover-descend-close",
            built: on_mujoco!(Constructors {
                spec: || crate::sawyer::Sawyer::spec_for(crate::sawyer::SawyerTask::Pick),
                backends: || vec![Backend::Mujoco],
                make: |_| {
                    Ok(Box::new(crate::sawyer::Sawyer::new(
                        crate::sawyer::SawyerTask::Pick,
                    )?))
                },
                expert: || Ok(Box::new(crate::sawyer_expert::PickExpert)),
            }),
            plane: Some(SAWYER_HAND),
        },
    ]
}

/// The Sawyer hand's (x, y) from above (obs 0, 1).
/// Sawyer: the hand, and the goal (obs 15..17: Reach's goal, Pick's
/// block).
const SAWYER_HAND: Plane = Plane {
    position: |o| [o[0], o[1]],
    axes: ("hand x (m)", "hand y (m)"),
    targets: |o, _| vec![([o[15], o[16]], true)],
};

fn registration(id: &str) -> Option<Registration> {
    registrations().into_iter().find(|r| r.id == id)
}

fn constructors(id: &str) -> Option<Constructors> {
    registration(id)?.built
}

/// Every task this build can make, in a stable order.
pub fn list() -> Vec<EnvEntry> {
    registrations()
        .into_iter()
        .filter_map(|r| {
            let c = r.built?;
            Some(EnvEntry {
                spec: (c.spec)(),
                backends: (c.backends)(),
                expert: r.expert,
            })
        })
        .collect()
}

/// Where observation `obs` of env `id` puts the agent (or the object the
/// task moves) in a plane, for pictures of paths; `None` for envs without
/// one (hopper) or an observation too short for the map.
pub fn plane_position(id: &str, obs: &[f32]) -> Option<[f32; 2]> {
    let plane = registration(id)?.plane?;
    let spec = entry(id).ok()?.spec;
    (obs.len() == spec.obs_dim).then(|| (plane.position)(obs))
}

/// The goals or targets observation `obs` of env `id` shows, in
/// [`plane_position`]'s plane, each with whether `task` poses it (empty
/// where the env declares none, or `obs` is not one of its observations).
pub fn plane_targets(id: &str, obs: &[f32], task: Task) -> Vec<PlaneTarget> {
    let Some(plane) = registration(id).and_then(|r| r.plane) else {
        return vec![];
    };
    let fits = entry(id).is_ok_and(|e| e.spec.obs_dim == obs.len());
    if fits {
        (plane.targets)(obs, task)
    } else {
        vec![]
    }
}

/// The names of [`plane_position`]'s axes for env `id`.
pub fn plane_axes(id: &str) -> Option<(&'static str, &'static str)> {
    Some(registration(id)?.plane?.axes)
}

/// The provenance of an episode recorded on an env with `spec` in this
/// build (its backend, and MuJoCo's version where MuJoCo ran it), for a
/// demonstration file.
pub fn demo_meta(
    spec: &EnvSpec,
    expert: &str,
    seed: u64,
    score: f64,
    created_by: String,
) -> DemoMeta {
    DemoMeta {
        env_id: spec.id.clone(),
        env_version: spec.version,
        backend: spec.backend,
        mujoco_version: (spec.backend == Backend::Mujoco)
            .then(mujoco_version)
            .flatten(),
        expert: expert.into(),
        seed,
        metric: spec.metric,
        score,
        created_by,
    }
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

/// Looks a task up by id.
pub fn entry(id: &str) -> Result<EnvEntry, MakeError> {
    list().into_iter().find(|e| e.spec.id == id).ok_or_else(|| {
        if registration(id).is_some() {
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
    // `entry` succeeded, so this build has the task's constructors.
    let Some(c) = constructors(id) else {
        return Err(entry(id).err().unwrap_or(MakeError::NoExpert {
            id: id.into(),
            why: "registered without constructors",
        }));
    };
    (c.make)(backend).map_err(|source| MakeError::Backend {
        id: id.into(),
        backend: backend.name(),
        source,
    })
}

/// The expert of task `id`: scripted, or for Hopper the committed SAC policy.
pub fn expert(id: &str) -> Result<Box<dyn Policy + Send>, MakeError> {
    let e = entry(id)?;
    let c = constructors(id).ok_or(MakeError::NoExpert {
        id: id.into(),
        why: "no expert is committed for it yet",
    })?;
    (c.expert)().map_err(|source| MakeError::Backend {
        id: id.into(),
        backend: e.backends[0].name(),
        source,
    })
}
