//! The native module `onedemo._onedemo`: envs, a vectorised env, demo
//! files and trained runs, with numpy arrays in and out. The Python package
//! (`python/onedemo/__init__.py`) turns these into Gymnasium's classes; the
//! GIL is released while Rust steps, resets, renders or evaluates.
//!
//! Errors are Python exceptions carrying the Rust message: bad input (a NaN
//! or wrongly sized action, a foreign task, a malformed demo) is a
//! `ValueError` and leaves the env unchanged; stepping an env that is not
//! running, or a simulator failure, is a `RuntimeError`; file errors are
//! `OSError`s.

//!
//! One file per concept: `env` (one env, and the Rust loop the benchmark
//! compares it with), `vec_env` (N copies stepped together), `demo` (demo
//! files ↔ arrays), `run` (a trained run). This file holds what they share:
//! the error mapping, task/seed/array conversions, and the module itself.

mod demo;
mod env;
mod run;
mod vec_env;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use onedemo_core::env::{Backend, Env, EnvError, EnvSpec};
use onedemo_core::render::{Camera, RenderSpec};
use onedemo_core::task::Task;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An env error as Python sees it: the caller's input is a `ValueError`,
/// the env's state a `RuntimeError`.
fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::ActionSize { .. }
        | EnvError::NonFiniteAction { .. }
        | EnvError::BadTask { .. } => PyValueError::new_err(e.to_string()),
        EnvError::NotRunning { .. } | EnvError::Diverged { .. } => {
            PyRuntimeError::new_err(e.to_string())
        }
    }
}

fn parse_backend(backend: Option<&str>) -> PyResult<Option<Backend>> {
    backend
        .map(|b| {
            Backend::from_name(b).ok_or_else(|| {
                PyValueError::new_err(format!("unknown backend `{b}` (rapier, analytic, mujoco)"))
            })
        })
        .transpose()
}

fn make(id: &str, backend: Option<&str>) -> PyResult<Box<dyn Env>> {
    onedemo_envs::make(id, parse_backend(backend)?).map_err(value_error)
}

fn parse_task(task: Option<&str>) -> PyResult<Option<Task>> {
    task.map(|t| {
        serde_json::from_str(t).map_err(|e| {
            PyValueError::new_err(format!(
                "task {t}: {e} (e.g. {{\"kind\": \"goal\", \"index\": 2}})"
            ))
        })
    })
    .transpose()
}

fn task_json(task: Task) -> String {
    serde_json::to_string(&task).unwrap_or_else(|_| "{\"kind\":\"empty\"}".into())
}

fn spec_json(spec: &EnvSpec) -> PyResult<String> {
    serde_json::to_string(spec).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Rows of `n` entries as an (rows, n) array.
fn matrix<'py>(py: Python<'py>, data: Vec<f32>, n: usize) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let rows = data.len() / n.max(1);
    PyArray1::from_vec(py, data)
        .reshape([rows, n])
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

fn render_spec(width: u32, height: u32, camera: Option<String>) -> RenderSpec {
    RenderSpec {
        width,
        height,
        camera: camera.map_or(Camera::Default, Camera::Named),
    }
}

/// The reset seed to use and its episode count: `seed` itself (episode 0),
/// or, without one, the next episode after the last seeded reset `base`
/// (`episode_seed(base, episodes + 1)`, as `onedemo rollout --episodes`).
fn plan_seed(seed: Option<u64>, base: Option<u64>, episodes: u64) -> PyResult<(u64, u64)> {
    match (seed, base) {
        (Some(s), _) => Ok((s, 0)),
        (None, Some(b)) => Ok((b, episodes + 1)),
        (None, None) => Err(PyValueError::new_err(
            "the first reset needs a seed (the Python wrapper draws one)",
        )),
    }
}

/// The task as a Python dict (through `json`, once per reset: every step's
/// info gets a copy of it).
fn task_dict<'py>(py: Python<'py>, task: Task) -> PyResult<Bound<'py, PyDict>> {
    Ok(py
        .import("json")?
        .call_method1("loads", (task_json(task),))?
        .cast_into::<PyDict>()?)
}

/// The envs of this build: (id, spec version).
#[pyfunction]
fn env_ids() -> Vec<(String, u32)> {
    onedemo_envs::list()
        .into_iter()
        .filter(|e| !e.backends.is_empty())
        .map(|e| (e.spec.id.clone(), e.spec.version))
        .collect()
}

/// The reset seed of episode k after a seeded reset with `base`.
#[pyfunction]
fn episode_seed(base: u64, k: u64) -> u64 {
    crate::episode_seed(base, k)
}

#[pymodule]
fn _onedemo(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::RawEnv>()?;
    m.add_class::<vec_env::RawVecEnv>()?;
    m.add_class::<run::RawRun>()?;
    m.add_function(wrap_pyfunction!(demo::load_demo, m)?)?;
    m.add_function(wrap_pyfunction!(demo::save_demo, m)?)?;
    m.add_function(wrap_pyfunction!(env_ids, m)?)?;
    m.add_function(wrap_pyfunction!(episode_seed, m)?)?;
    m.add_function(wrap_pyfunction!(env::rust_step_seconds, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
