//! One env as `RawEnv` (the Python package's `OnedemoEnv` wraps it), and
//! `rust_step_seconds`, the Rust loop its per-step cost is measured against.

use super::{env_error, make, parse_task, plan_seed, render_spec, spec_json, task_dict, task_json};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use onedemo_core::env::{Env, EnvSpec};
use pyo3::exceptions::PyRuntimeError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// One env, stepped in Rust.
#[pyclass(module = "onedemo._onedemo")]
pub(super) struct RawEnv {
    env: Mutex<Box<dyn Env>>,
    spec: EnvSpec,
    /// The seed of the last seeded reset, and episodes since.
    base: Option<u64>,
    episodes: u64,
    /// The episode's task as a dict (`None` before the first reset).
    task: Option<Py<PyDict>>,
    /// Nanoseconds spent inside the Rust env's `step` and `reset`: what the
    /// binding and Python add is the rest of a loop's time
    /// (docs/benchmarks.md).
    env_ns: AtomicU64,
    /// The reward parts' names as Python strings, made once: the step's
    /// `reward_parts` keys (a cached `str` also keeps its hash).
    names: Vec<(&'static str, Py<PyString>)>,
}

impl RawEnv {
    /// The Python string of a reward part's name, made once per name (an
    /// env has a handful). Compared by content: two equal `'static` strs
    /// need not share an address (the compiler may or may not merge them).
    fn name<'py>(&mut self, py: Python<'py>, name: &'static str) -> Bound<'py, PyString> {
        if let Some((_, s)) = self.names.iter().find(|(n, _)| *n == name) {
            return s.bind(py).clone();
        }
        let s = PyString::new(py, name);
        self.names.push((name, s.clone().unbind()));
        s
    }

    /// `f` on the env with the GIL released, its time counted in `env_ns`.
    fn timed<T: Send>(&self, py: Python<'_>, f: impl FnOnce(&mut dyn Env) -> T + Send) -> T {
        py.detach(|| {
            let mut env = self.env.lock().unwrap_or_else(|p| p.into_inner());
            let start = Instant::now();
            let out = f(env.as_mut());
            self.env_ns
                .fetch_add(start.elapsed().as_nanos() as u64, Ordering::Relaxed);
            out
        })
    }
}

#[pymethods]
impl RawEnv {
    #[new]
    #[pyo3(signature = (env_id, backend=None))]
    fn new(env_id: &str, backend: Option<&str>) -> PyResult<Self> {
        let env = make(env_id, backend)?;
        let spec = env.spec().clone();
        Ok(Self {
            env: Mutex::new(env),
            spec,
            base: None,
            episodes: 0,
            task: None,
            env_ns: AtomicU64::new(0),
            names: Vec::new(),
        })
    }

    /// The env's spec as JSON.
    fn spec_json(&self) -> PyResult<String> {
        spec_json(&self.spec)
    }

    /// Resets with `seed` (or, without one, the next episode's seed after
    /// the last seeded reset: `episode_seed`); returns (obs, info) with
    /// info = {"task": the episode's task, "seed": the reset seed used}.
    #[pyo3(signature = (seed=None, task=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        task: Option<&str>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let task = parse_task(task)?;
        let (base, k) = plan_seed(seed, self.base, self.episodes)?;
        let s = crate::episode_seed(base, k);
        let (obs, task) = self
            .timed(py, |env| env.reset(s, task).map(|obs| (obs, env.task())))
            .map_err(env_error)?;
        self.base = Some(base);
        self.episodes = k;
        let task = task_dict(py, task)?;
        let info = PyDict::new(py);
        info.set_item("task", task.copy()?)?;
        info.set_item("seed", s)?;
        self.task = Some(task.unbind());
        Ok((PyArray1::from_vec(py, obs), info))
    }

    /// Seconds spent inside the Rust env's `step` and `reset` since the env
    /// was made (the GIL released, the binding and Python excluded).
    fn env_seconds(&self) -> f64 {
        self.env_ns.load(Ordering::Relaxed) as f64 * 1e-9
    }

    /// One step: (obs, reward, terminated, truncated, info) with info =
    /// {"reward_parts": {name: value}, "task": the episode's task}, every
    /// dict fresh (Gymnasium forbids infos sharing objects). `action` is any
    /// array-like of `act_dim` numbers; a 1-D contiguous float32 array (what
    /// `action_space.sample()` gives) is read as it is, anything else goes
    /// through `numpy.ascontiguousarray(action, float32).reshape(-1)` first.
    /// All of it is here, not in Python: `OnedemoEnv.step` is this method, so
    /// Python's per-step cost is one native call (docs/benchmarks.md).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f32,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let a = action_vec(py, action)?;
        let out = self.timed(py, |env| env.step(&a)).map_err(env_error)?;
        let parts = PyDict::new(py);
        for p in &out.parts {
            parts.set_item(self.name(py, p.name), p.value)?;
        }
        let info = PyDict::new(py);
        info.set_item(intern!(py, "reward_parts"), parts)?;
        match &self.task {
            Some(t) => info.set_item(intern!(py, "task"), t.bind(py).copy()?)?,
            None => info.set_item(intern!(py, "task"), PyDict::new(py))?,
        }
        Ok((
            // Copied into an array numpy owns: one Python object, not an
            // array plus the capsule that would keep a Rust `Vec` alive.
            PyArray1::from_slice(py, &out.obs),
            out.reward,
            out.terminated,
            out.truncated,
            info,
        ))
    }

    /// The current episode's task (JSON).
    fn task(&self) -> String {
        task_json(self.env.lock().unwrap_or_else(|p| p.into_inner()).task())
    }

    /// An (height, width, 3) uint8 picture of the state.
    #[pyo3(signature = (width=320, height=240, camera=None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
        camera: Option<String>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let spec = render_spec(width, height, camera);
        let env = &self.env;
        let frame = py
            .detach(|| env.lock().unwrap_or_else(|p| p.into_inner()).render(&spec))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        PyArray1::from_vec(py, frame.rgb)
            .reshape([frame.height as usize, frame.width as usize, 3])
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }
}

/// The action as a `Vec`: a 1-D contiguous float32 array is copied as it is
/// (no borrow registration: it is read once, under the GIL); anything else is
/// converted by numpy first, its errors numpy's.
fn action_vec(py: Python<'_>, action: &Bound<'_, PyAny>) -> PyResult<Vec<f32>> {
    if let Ok(a) = action.cast::<PyArray1<f32>>()
        && let Ok(v) = a.to_vec()
    {
        return Ok(v);
    }
    let a = py
        .import(intern!(py, "numpy"))?
        .call_method1(
            intern!(py, "ascontiguousarray"),
            (action, intern!(py, "float32")),
        )?
        .call_method1(intern!(py, "reshape"), (-1,))?;
    Ok(a.cast_into::<PyArray1<f32>>()?.to_vec()?)
}

/// Seconds per env step of `steps` steps taken in a Rust loop (resetting at
/// each episode's end, actions cycling through a fixed pattern in [-1, 1]):
/// the baseline the benchmarks compare Python's per-step cost with.
#[pyfunction]
#[pyo3(signature = (env_id, steps, backend=None))]
pub(super) fn rust_step_seconds(
    py: Python<'_>,
    env_id: &str,
    steps: usize,
    backend: Option<&str>,
) -> PyResult<f64> {
    let mut env = make(env_id, backend)?;
    let d = env.spec().act_dim;
    py.detach(|| {
        let mut seed = 0;
        env.reset(seed, None)?;
        let mut a = vec![0.0f32; d];
        let start = std::time::Instant::now();
        for t in 0..steps {
            for (k, x) in a.iter_mut().enumerate() {
                *x = (((t * 7 + k * 13) % 21) as f32 - 10.0) / 10.0;
            }
            let out = env.step(&a)?;
            if out.terminated || out.truncated {
                seed += 1;
                env.reset(seed, None)?;
            }
        }
        Ok(start.elapsed().as_secs_f64() / steps.max(1) as f64)
    })
    .map_err(env_error)
}
