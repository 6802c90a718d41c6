//! Demonstration files ↔ numpy arrays, through the Rust loader's checks.

use super::{matrix, parse_task, task_json, value_error};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use onedemo_core::demo::{DemoMeta, Demonstration};
use onedemo_core::task::Task;
use onedemo_core::trajectory::{Trajectory, TrajectoryParts};
use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A demonstration's parts: (meta JSON, observations, actions, rewards,
/// terminated, truncated, task JSON).
type DemoParts<'py> = (
    String,
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f32>>,
    bool,
    bool,
    String,
);

fn demo_parts<'py>(py: Python<'py>, demo: Demonstration) -> PyResult<DemoParts<'py>> {
    let meta =
        serde_json::to_string(&demo.meta).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let task = task_json(demo.trajectory.task());
    let p = demo.trajectory.into_parts();
    Ok((
        meta,
        matrix(py, p.observations, p.obs_dim)?,
        matrix(py, p.actions, p.act_dim)?,
        PyArray1::from_vec(py, p.rewards),
        p.terminated,
        p.truncated,
        task,
    ))
}

/// Reads a demonstration file, checked by the loader (against its env's
/// spec when the env is in this build).
#[pyfunction]
pub(super) fn load_demo(py: Python<'_>, path: PathBuf) -> PyResult<DemoParts<'_>> {
    let demo = Demonstration::load(&path, None).map_err(|e| match e.kind {
        onedemo_core::demo::DemoErrorKind::Io(_) => PyOSError::new_err(e.to_string()),
        _ => value_error(e),
    })?;
    if let Ok(entry) = onedemo_envs::entry(&demo.meta.env_id) {
        demo.check(Some(&entry.spec))
            .map_err(|k| value_error(format!("{}: {k}", path.display())))?;
    }
    demo_parts(py, demo)
}

/// Builds a demonstration from its parts, checks it as the loader would,
/// and writes it atomically.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(super) fn save_demo(
    path: PathBuf,
    meta: &str,
    observations: PyReadonlyArray2<'_, f32>,
    actions: PyReadonlyArray2<'_, f32>,
    rewards: PyReadonlyArray1<'_, f32>,
    terminated: bool,
    truncated: bool,
    task: &str,
) -> PyResult<()> {
    let demo = build_demo(
        meta,
        &observations,
        &actions,
        &rewards,
        terminated,
        truncated,
        task,
    )?;
    if let Ok(entry) = onedemo_envs::entry(&demo.meta.env_id) {
        demo.check(Some(&entry.spec)).map_err(value_error)?;
    } else {
        demo.check(None).map_err(value_error)?;
    }
    demo.save(&path)
        .map_err(|e| PyOSError::new_err(e.to_string()))
}

pub(super) fn trajectory(
    observations: &PyReadonlyArray2<'_, f32>,
    actions: &PyReadonlyArray2<'_, f32>,
    rewards: Vec<f32>,
    terminated: bool,
    truncated: bool,
    task: Task,
) -> PyResult<Trajectory> {
    let (o, a) = (observations.shape(), actions.shape());
    Trajectory::new(TrajectoryParts {
        obs_dim: o[1],
        act_dim: a[1],
        observations: observations.as_slice().map_err(value_error)?.to_vec(),
        actions: actions.as_slice().map_err(value_error)?.to_vec(),
        rewards,
        terminated,
        truncated,
        task,
    })
    .map_err(value_error)
}

fn build_demo(
    meta: &str,
    observations: &PyReadonlyArray2<'_, f32>,
    actions: &PyReadonlyArray2<'_, f32>,
    rewards: &PyReadonlyArray1<'_, f32>,
    terminated: bool,
    truncated: bool,
    task: &str,
) -> PyResult<Demonstration> {
    let meta: DemoMeta =
        serde_json::from_str(meta).map_err(|e| value_error(format!("demo meta: {e}")))?;
    let task = parse_task(Some(task))?.unwrap_or_default();
    let rewards = rewards.as_slice().map_err(value_error)?.to_vec();
    Ok(Demonstration {
        meta,
        trajectory: trajectory(observations, actions, rewards, terminated, truncated, task)?,
    })
}
