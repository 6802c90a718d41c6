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
use std::sync::Mutex;

/// N copies of one env stepped together in Rust, with Gymnasium 1.x's
/// next-step autoreset: the step after an episode ends resets that copy
/// (its action ignored; reward 0, both flags false).
#[pyclass(module = "onedemo._onedemo")]
pub(super) struct RawVecEnv {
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
