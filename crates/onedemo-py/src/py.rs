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

use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use onedemo_core::demo::{DemoMeta, Demonstration};
use onedemo_core::env::{Backend, Env, EnvError, EnvSpec};
use onedemo_core::render::{Camera, RenderSpec};
use onedemo_core::task::Task;
use onedemo_core::trajectory::{Trajectory, TrajectoryParts};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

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

/// One env, stepped in Rust.
#[pyclass(module = "onedemo._onedemo")]
struct RawEnv {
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
}

impl RawEnv {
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
    /// dict fresh (Gymnasium forbids infos sharing objects). Built here, not
    /// in Python: Python's per-step cost is docs/benchmarks.md's.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f32,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let a = action.as_slice().map_err(value_error)?.to_vec();
        let out = self.timed(py, |env| env.step(&a)).map_err(env_error)?;
        let parts = PyDict::new(py);
        for p in &out.parts {
            parts.set_item(p.name, p.value)?;
        }
        let info = PyDict::new(py);
        info.set_item("reward_parts", parts)?;
        match &self.task {
            Some(t) => info.set_item("task", t.bind(py).copy()?)?,
            None => info.set_item("task", PyDict::new(py))?,
        }
        Ok((
            PyArray1::from_vec(py, out.obs),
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

/// N copies of one env stepped together in Rust, with Gymnasium 1.x's
/// next-step autoreset: the step after an episode ends resets that copy
/// (its action ignored; reward 0, both flags false).
#[pyclass(module = "onedemo._onedemo")]
struct RawVecEnv {
    envs: Mutex<Vec<Box<dyn Env>>>,
    spec: EnvSpec,
    bases: Vec<Option<u64>>,
    episodes: Vec<u64>,
    needs_reset: Vec<bool>,
}

#[pymethods]
impl RawVecEnv {
    #[new]
    #[pyo3(signature = (env_id, num_envs, backend=None))]
    fn new(env_id: &str, num_envs: usize, backend: Option<&str>) -> PyResult<Self> {
        if !(1..=4096).contains(&num_envs) {
            return Err(PyValueError::new_err(format!(
                "num_envs = {num_envs} must be in 1..=4096"
            )));
        }
        let envs: Vec<_> = (0..num_envs)
            .map(|_| make(env_id, backend))
            .collect::<PyResult<_>>()?;
        let spec = envs[0].spec().clone();
        Ok(Self {
            envs: Mutex::new(envs),
            spec,
            bases: vec![None; num_envs],
            episodes: vec![0; num_envs],
            needs_reset: vec![false; num_envs],
        })
    }

    /// The env's spec as JSON.
    fn spec_json(&self) -> PyResult<String> {
        spec_json(&self.spec)
    }

    /// Resets every copy: copy i with `seed + i` (as Gymnasium's
    /// `SyncVectorEnv`), or each with its next episode's seed.
    #[pyo3(signature = (seed=None, task=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        task: Option<&str>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Vec<String>)> {
        let task = parse_task(task)?;
        let n = self.bases.len();
        let mut plan = Vec::with_capacity(n);
        for i in 0..n {
            let seed_i = seed.map(|s| s.wrapping_add(i as u64));
            plan.push(plan_seed(seed_i, self.bases[i], self.episodes[i])?);
        }
        let envs = &self.envs;
        let (obs, tasks) = py
            .detach(|| {
                let mut envs = envs.lock().unwrap_or_else(|p| p.into_inner());
                let mut obs = vec![];
                let mut tasks = vec![];
                for (env, (base, k)) in envs.iter_mut().zip(&plan) {
                    obs.extend(env.reset(crate::episode_seed(*base, *k), task)?);
                    tasks.push(task_json(env.task()));
                }
                Ok::<_, EnvError>((obs, tasks))
            })
            .map_err(env_error)?;
        for (i, (base, k)) in plan.into_iter().enumerate() {
            self.bases[i] = Some(base);
            self.episodes[i] = k;
            self.needs_reset[i] = false;
        }
        Ok((matrix(py, obs, self.spec.obs_dim)?, tasks))
    }

    /// One step of every copy: (obs, rewards, terminated, truncated).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let n = self.bases.len();
        let d = self.spec.act_dim;
        if actions.shape() != [n, d] {
            return Err(PyValueError::new_err(format!(
                "actions have shape {:?}, the vector env expects ({n}, {d})",
                actions.shape()
            )));
        }
        if self.bases.iter().any(Option::is_none) {
            return Err(PyRuntimeError::new_err("step before reset; call reset"));
        }
        let a = actions.as_slice().map_err(value_error)?.to_vec();
        let obs_dim = self.spec.obs_dim;
        let envs = &self.envs;
        let (bases, episodes, needs_reset) =
            (&self.bases, &mut self.episodes, &mut self.needs_reset);
        let result = py.detach(|| {
            let mut envs = envs.lock().unwrap_or_else(|p| p.into_inner());
            let mut obs = Vec::with_capacity(n * obs_dim);
            let (mut rewards, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
            for (i, env) in envs.iter_mut().enumerate() {
                if needs_reset[i] {
                    let k = episodes[i] + 1;
                    let base = bases[i].unwrap_or_default();
                    obs.extend(env.reset(crate::episode_seed(base, k), None)?);
                    episodes[i] = k;
                    needs_reset[i] = false;
                } else {
                    let out = env.step(&a[i * d..(i + 1) * d])?;
                    rewards[i] = out.reward;
                    term[i] = out.terminated;
                    trunc[i] = out.truncated;
                    needs_reset[i] = out.terminated || out.truncated;
                    obs.extend(out.obs);
                }
            }
            Ok::<_, EnvError>((obs, rewards, term, trunc))
        });
        let (obs, rewards, term, trunc) = result.map_err(env_error)?;
        Ok((
            matrix(py, obs, self.spec.obs_dim)?,
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, term),
            PyArray1::from_vec(py, trunc),
        ))
    }

    /// Copy `index`'s picture, (height, width, 3) uint8.
    #[pyo3(signature = (index, width=320, height=240, camera=None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        width: u32,
        height: u32,
        camera: Option<String>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let spec = render_spec(width, height, camera);
        let envs = self.envs.lock().unwrap_or_else(|p| p.into_inner());
        let env = envs
            .get(index)
            .ok_or_else(|| PyValueError::new_err(format!("no copy {index}")))?;
        let frame = env
            .render(&spec)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        PyArray1::from_vec(py, frame.rgb)
            .reshape([frame.height as usize, frame.width as usize, 3])
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }
}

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
fn load_demo(py: Python<'_>, path: PathBuf) -> PyResult<DemoParts<'_>> {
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
fn save_demo(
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

fn trajectory(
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

/// A trained One-Demo run, loaded from its directory's checkpoint.
#[pyclass(module = "onedemo._onedemo", unsendable)]
struct RawRun {
    run: onedemo_train::run::Run,
    agent: onedemo_train::agents::OneDemoAgent,
}

#[pymethods]
impl RawRun {
    #[new]
    fn new(py: Python<'_>, run_dir: PathBuf) -> PyResult<Self> {
        let ckpt = run_dir.join("checkpoint");
        if onedemo_core::checkpoint::last_complete(&ckpt).is_none() {
            return Err(PyOSError::new_err(format!(
                "{}: no checkpoint (is it a run directory of `onedemo train`?)",
                run_dir.display()
            )));
        }
        // A run is not `Send` (its components are trait objects), so it is
        // loaded with the GIL held; loading takes milliseconds.
        let _ = py;
        let run = onedemo_train::run::Run::load(&ckpt).map_err(value_error)?;
        let agent = run.one_demo_agent();
        Ok(Self { run, agent })
    }

    /// The spec of the env the run's agents observe, as JSON.
    fn spec_json(&self) -> PyResult<String> {
        spec_json(self.run.spec())
    }

    /// The run's resolved config as TOML.
    fn config_toml(&self) -> String {
        self.run.config().to_toml()
    }

    /// Iterations trained.
    fn iterations(&self) -> usize {
        self.run.iterations_done()
    }

    /// E(τ)'s posterior over z: (mean, variance).
    #[allow(clippy::type_complexity)]
    fn encode<'py>(
        &self,
        py: Python<'py>,
        observations: PyReadonlyArray2<'py, f32>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>)> {
        let spec = self.run.spec();
        let (o, a) = (observations.shape(), actions.shape());
        if o[1] != spec.obs_dim || a[1] != spec.act_dim {
            return Err(PyValueError::new_err(format!(
                "observations ({}, {}) and actions ({}, {}): the run's env has obs_dim {} and act_dim {}",
                o[0], o[1], a[0], a[1], spec.obs_dim, spec.act_dim
            )));
        }
        let steps = a[0];
        // A trajectory needs an ending; for encoding only its steps count.
        let t = trajectory(
            &observations,
            &actions,
            vec![0.0; steps],
            false,
            true,
            Task::Empty,
        )?;
        let (mean, var) = self.agent.encode(&t);
        Ok((PyArray1::from_vec(py, mean), PyArray1::from_vec(py, var)))
    }

    /// π(s, z)'s deterministic action.
    fn act<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArray1<'py, f32>,
        z: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let spec = self.run.spec();
        let obs = obs.as_slice().map_err(value_error)?;
        if obs.len() != spec.obs_dim {
            return Err(PyValueError::new_err(format!(
                "obs has {} entries, the run's env observes {}",
                obs.len(),
                spec.obs_dim
            )));
        }
        let mut action = vec![0.0; spec.act_dim];
        self.agent
            .act(obs, z.as_slice().map_err(value_error)?, &mut action)
            .map_err(value_error)?;
        Ok(PyArray1::from_vec(py, action))
    }

    /// `onedemo imitate`: the demo file(s) at `demo`, `episodes` episodes
    /// from seeds `seed`, `seed + 1`, …; the metric of each.
    #[pyo3(signature = (demo, episodes=10, seed=0))]
    fn imitate(&self, demo: PathBuf, episodes: usize, seed: u64) -> PyResult<Vec<f64>> {
        let demos = onedemo_train::imitate::load_user_demos(&demo, self.run.env_spec())
            .map_err(value_error)?;
        let settings = onedemo_train::imitate::ImitateSettings {
            episodes,
            seed,
            ..Default::default()
        };
        let im =
            onedemo_train::imitate::imitate(&self.run, &demos, &settings).map_err(value_error)?;
        Ok(im.rollouts.iter().map(|r| r.meta.score).collect())
    }

    /// `onedemo eval`: the protocol on the run's demo set with `demos`
    /// demos per episode — One-Demo's per-demo scores, then the means of
    /// One-Demo, no encoder and hindsight.
    #[pyo3(signature = (demos=1))]
    fn evaluate(&mut self, demos: usize) -> PyResult<(Vec<f64>, f64, f64, f64)> {
        let e = self.run.evaluate_now(demos).map_err(value_error)?;
        Ok((
            e.one_demo.episodes.iter().map(|x| x.score).collect(),
            e.one_demo.mean,
            e.no_encoder.mean,
            e.hindsight.mean,
        ))
    }
}

/// Seconds per env step of `steps` steps taken in a Rust loop (resetting at
/// each episode's end, actions cycling through a fixed pattern in [-1, 1]):
/// the baseline the benchmarks compare Python's per-step cost with.
#[pyfunction]
#[pyo3(signature = (env_id, steps, backend=None))]
fn rust_step_seconds(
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

#[pymodule]
fn _onedemo(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RawEnv>()?;
    m.add_class::<RawVecEnv>()?;
    m.add_class::<RawRun>()?;
    m.add_function(wrap_pyfunction!(load_demo, m)?)?;
    m.add_function(wrap_pyfunction!(save_demo, m)?)?;
    m.add_function(wrap_pyfunction!(env_ids, m)?)?;
    m.add_function(wrap_pyfunction!(episode_seed, m)?)?;
    m.add_function(wrap_pyfunction!(rust_step_seconds, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
