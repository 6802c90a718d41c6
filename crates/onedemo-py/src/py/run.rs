//! A trained One-Demo run from Python (`Run.load`).

use super::demo::trajectory;
use super::{spec_json, value_error};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use onedemo_core::task::Task;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A trained One-Demo run, loaded from its directory's checkpoint.
#[pyclass(module = "onedemo._onedemo", unsendable)]
pub(super) struct RawRun {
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
