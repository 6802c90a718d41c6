//! N copies of one env stepped together in Rust (`make_vec`).

use super::{
    env_error, make, matrix, parse_task, plan_seed, render_spec, spec_json, task_json, value_error,
};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use onedemo_core::env::{Env, EnvError, EnvSpec};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::Mutex;
use std::time::Instant;

/// How a vector step runs its copies (`make_vec(..., parallel=)`); the
/// results are the same either way, bit for bit (each copy is its own env).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Schedule {
    /// One after another on the calling thread.
    Sequential,
    /// Spread over rayon's threads.
    Parallel,
    /// Sequential for the first [`PROBE_STEPS`] vector steps, timed; then
    /// parallel if a vector step's work is at least [`PARALLEL_MIN_NS`] and
    /// there is more than one thread: a hand-off to the pool costs
    /// microseconds, a point-mass step ~5 µs, a hopper step ~60 µs.
    Auto,
}

/// Vector steps timed before `Schedule::Auto` decides.
const PROBE_STEPS: usize = 8;
/// A vector step's sequential time above which `Auto` goes parallel.
const PARALLEL_MIN_NS: u64 = 100_000;

/// One copy and where its episodes stand.
struct EnvCopy {
    env: Box<dyn Env>,
    /// The seed of the last seeded reset (`None` before the first reset).
    base: Option<u64>,
    /// Episodes since that reset.
    episodes: u64,
    /// The last step ended an episode: the next step resets instead.
    needs_reset: bool,
}

/// What one copy's step gives back.
struct CopyStep {
    obs: Vec<f32>,
    reward: f32,
    terminated: bool,
    truncated: bool,
}

impl EnvCopy {
    /// Gymnasium 1.x's next-step autoreset: after an episode's end the step
    /// resets (its action ignored, reward 0, both flags false).
    fn step(&mut self, action: &[f32]) -> Result<CopyStep, EnvError> {
        if self.needs_reset {
            let k = self.episodes + 1;
            let obs = self
                .env
                .reset(crate::episode_seed(self.base.unwrap_or_default(), k), None)?;
            self.episodes = k;
            self.needs_reset = false;
            return Ok(CopyStep {
                obs,
                reward: 0.0,
                terminated: false,
                truncated: false,
            });
        }
        let out = self.env.step(action)?;
        self.needs_reset = out.terminated || out.truncated;
        Ok(CopyStep {
            obs: out.obs,
            reward: out.reward,
            terminated: out.terminated,
            truncated: out.truncated,
        })
    }
}

/// N copies of one env stepped together in Rust, with Gymnasium 1.x's
/// next-step autoreset: the step after an episode ends resets that copy
/// (its action ignored; reward 0, both flags false).
#[pyclass(module = "onedemo._onedemo")]
pub(super) struct RawVecEnv {
    copies: Mutex<Vec<EnvCopy>>,
    spec: EnvSpec,
    schedule: Schedule,
    /// Sequential vector steps timed so far (`Schedule::Auto`), and their
    /// total nanoseconds.
    probe: (usize, u64),
}

#[pymethods]
impl RawVecEnv {
    /// `parallel`: `True` spreads the copies over threads, `False` keeps
    /// them on one, `None` decides from the first vector steps' times.
    #[new]
    #[pyo3(signature = (env_id, num_envs, backend=None, parallel=None))]
    fn new(
        env_id: &str,
        num_envs: usize,
        backend: Option<&str>,
        parallel: Option<bool>,
    ) -> PyResult<Self> {
        if !(1..=4096).contains(&num_envs) {
            return Err(PyValueError::new_err(format!(
                "num_envs = {num_envs} must be in 1..=4096"
            )));
        }
        let copies: Vec<_> = (0..num_envs)
            .map(|_| {
                Ok(EnvCopy {
                    env: make(env_id, backend)?,
                    base: None,
                    episodes: 0,
                    needs_reset: false,
                })
            })
            .collect::<PyResult<_>>()?;
        let spec = copies[0].env.spec().clone();
        let schedule = match parallel {
            Some(true) => Schedule::Parallel,
            Some(false) => Schedule::Sequential,
            None => Schedule::Auto,
        };
        Ok(Self {
            copies: Mutex::new(copies),
            spec,
            schedule,
            probe: (0, 0),
        })
    }

    /// The env's spec as JSON.
    fn spec_json(&self) -> PyResult<String> {
        spec_json(&self.spec)
    }

    /// Whether vector steps now run their copies in parallel (with
    /// `parallel=None`, decided after the first few steps).
    fn parallel(&self) -> bool {
        self.schedule == Schedule::Parallel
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
        let copies = self.copies.get_mut().unwrap_or_else(|p| p.into_inner());
        let plan = copies
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let seed_i = seed.map(|s| s.wrapping_add(i as u64));
                plan_seed(seed_i, c.base, c.episodes)
            })
            .collect::<PyResult<Vec<_>>>()?;
        let (obs, tasks) = py
            .detach(|| {
                let mut obs = vec![];
                let mut tasks = vec![];
                for (c, (base, k)) in copies.iter_mut().zip(&plan) {
                    obs.extend(c.env.reset(crate::episode_seed(*base, *k), task)?);
                    tasks.push(task_json(c.env.task()));
                    (c.base, c.episodes, c.needs_reset) = (Some(*base), *k, false);
                }
                Ok::<_, EnvError>((obs, tasks))
            })
            .map_err(env_error)?;
        Ok((matrix(py, obs, self.spec.obs_dim)?, tasks))
    }

    /// One step of every copy: (obs, rewards, terminated, truncated). The
    /// actions are checked first (shape, finite), so bad input steps no copy.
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
        let d = self.spec.act_dim;
        let copies = self.copies.get_mut().unwrap_or_else(|p| p.into_inner());
        let n = copies.len();
        if actions.shape() != [n, d] {
            return Err(PyValueError::new_err(format!(
                "actions have shape {:?}, the vector env expects ({n}, {d})",
                actions.shape()
            )));
        }
        if copies.iter().any(|c| c.base.is_none()) {
            return Err(PyRuntimeError::new_err("step before reset; call reset"));
        }
        let a = actions.as_slice().map_err(value_error)?;
        if let Some(k) = a.iter().position(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "action {} of copy {} is {}: actions must be finite (no copy was stepped)",
                k % d,
                k / d,
                a[k]
            )));
        }
        let parallel = self.schedule == Schedule::Parallel;
        let (steps, ns) = py.detach(|| {
            let start = Instant::now();
            let steps: Result<Vec<CopyStep>, EnvError> = if parallel {
                copies
                    .par_iter_mut()
                    .zip(a.par_chunks(d.max(1)))
                    .map(|(c, a)| c.step(a))
                    .collect()
            } else {
                copies
                    .iter_mut()
                    .zip(a.chunks(d.max(1)))
                    .map(|(c, a)| c.step(a))
                    .collect()
            };
            (steps, start.elapsed().as_nanos() as u64)
        });
        if self.schedule == Schedule::Auto {
            self.probe = (self.probe.0 + 1, self.probe.1 + ns);
            if self.probe.0 >= PROBE_STEPS {
                let per_step = self.probe.1 / self.probe.0 as u64;
                self.schedule =
                    if per_step >= PARALLEL_MIN_NS && rayon::current_num_threads() > 1 && n > 1 {
                        Schedule::Parallel
                    } else {
                        Schedule::Sequential
                    };
            }
        }
        let steps = steps.map_err(env_error)?;
        let mut obs = Vec::with_capacity(n * self.spec.obs_dim);
        for s in &steps {
            obs.extend_from_slice(&s.obs);
        }
        Ok((
            matrix(py, obs, self.spec.obs_dim)?,
            PyArray1::from_iter(py, steps.iter().map(|s| s.reward)),
            PyArray1::from_iter(py, steps.iter().map(|s| s.terminated)),
            PyArray1::from_iter(py, steps.iter().map(|s| s.truncated)),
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
        let copies = self.copies.lock().unwrap_or_else(|p| p.into_inner());
        let copy = copies
            .get(index)
            .ok_or_else(|| PyValueError::new_err(format!("no copy {index}")))?;
        let frame = copy
            .env
            .render(&spec)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        PyArray1::from_vec(py, frame.rgb)
            .reshape([frame.height as usize, frame.width as usize, 3])
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }
}
