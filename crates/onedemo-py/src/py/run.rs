//! A trained One-Demo run from Python (`Run.load`).
//!
//! A [`Run`] is not `Send` (its components are trait objects), yet its long
//! calls — `imitate` and `evaluate`, seconds to minutes — must not hold the
//! GIL. So the run lives on a thread of its own, made at load and ended when
//! the Python object goes: `imitate` and `evaluate` are requests to it,
//! awaited with the GIL released (and Ctrl-C checked every 100 ms), and the
//! object can be used from any Python thread. `encode` and `act` (micro- to
//! milliseconds, called per step) use a copy of the agent held here.

use super::demo::trajectory;
use super::{spec_json, value_error};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use onedemo_core::env::EnvSpec;
use onedemo_core::task::Task;
use onedemo_train::agents::OneDemoAgent;
use onedemo_train::run::Run;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::time::Duration;

/// `evaluate`'s answer: One-Demo's per-demo scores, then the means of
/// One-Demo, no encoder and hindsight.
type Scores = (Vec<f64>, f64, f64, f64);

/// What the run's thread is asked to do; each request carries where its
/// answer goes (an error is a `ValueError`, made there without the GIL).
enum Request {
    Imitate {
        demo: PathBuf,
        episodes: usize,
        seed: u64,
        reply: Sender<PyResult<Vec<f64>>>,
    },
    Evaluate {
        demos: usize,
        reply: Sender<PyResult<Scores>>,
    },
}

/// What the thread sends back once the run is loaded.
struct Loaded {
    spec: EnvSpec,
    config_toml: String,
    iterations: usize,
    agent: OneDemoAgent,
}

/// A trained One-Demo run, loaded from its directory's checkpoint.
#[pyclass(module = "onedemo._onedemo")]
pub(super) struct RawRun {
    spec: EnvSpec,
    config_toml: String,
    iterations: usize,
    agent: Mutex<OneDemoAgent>,
    /// To the run's thread; dropping it ends the thread.
    requests: Mutex<Sender<Request>>,
}

/// Loads the run at `ckpt` on this thread, answers `ready`, then serves
/// requests until every sender is gone.
fn serve(ckpt: PathBuf, ready: Sender<PyResult<Loaded>>, requests: Receiver<Request>) {
    let mut run = match Run::load(&ckpt) {
        Ok(run) => run,
        Err(e) => {
            let _ = ready.send(Err(value_error(e)));
            return;
        }
    };
    let loaded = Loaded {
        spec: run.spec().clone(),
        config_toml: run.config().to_toml(),
        iterations: run.iterations_done(),
        agent: run.one_demo_agent(),
    };
    if ready.send(Ok(loaded)).is_err() {
        return;
    }
    // A failed send means the caller stopped waiting (Ctrl-C): nothing to do.
    for request in requests {
        match request {
            Request::Imitate {
                demo,
                episodes,
                seed,
                reply,
            } => {
                let _ = reply.send(imitate(&run, &demo, episodes, seed));
            }
            Request::Evaluate { demos, reply } => {
                let _ = reply.send(
                    run.evaluate_now(demos)
                        .map(|e| {
                            (
                                e.one_demo.episodes.iter().map(|x| x.score).collect(),
                                e.one_demo.mean,
                                e.no_encoder.mean,
                                e.hindsight.mean,
                            )
                        })
                        .map_err(value_error),
                );
            }
        }
    }
}

/// `onedemo imitate` on the run: each episode's metric.
fn imitate(run: &Run, demo: &Path, episodes: usize, seed: u64) -> PyResult<Vec<f64>> {
    let demos =
        onedemo_train::imitate::load_user_demos(demo, run.env_spec()).map_err(value_error)?;
    let settings = onedemo_train::imitate::ImitateSettings {
        episodes,
        seed,
        ..Default::default()
    };
    let im = onedemo_train::imitate::imitate(run, &demos, &settings).map_err(value_error)?;
    Ok(im.rollouts.iter().map(|r| r.meta.score).collect())
}

/// The answer on `rx`, awaited with the GIL released; Ctrl-C (any pending
/// signal's exception) is raised within 100 ms, the request then finishing
/// on the run's thread unheard.
fn wait<T: Send>(py: Python<'_>, mut rx: Receiver<PyResult<T>>) -> PyResult<T> {
    loop {
        // The receiver travels into the detached closure and back (it is
        // `Send`, not `Sync`).
        let (answer, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(100)), rx));
        rx = back;
        match answer {
            Ok(answer) => return answer,
            Err(RecvTimeoutError::Timeout) => py.check_signals()?,
            Err(RecvTimeoutError::Disconnected) => return Err(stopped()),
        }
    }
}

fn stopped() -> PyErr {
    PyRuntimeError::new_err(
        "the run's thread has stopped (a panic inside onedemo: please report it)",
    )
}

impl RawRun {
    fn ask(&self, request: Request) -> PyResult<()> {
        self.requests
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .send(request)
            .map_err(|_| stopped())
    }
}

#[pymethods]
impl RawRun {
    #[new]
    #[pyo3(signature = (run_dir, best=false))]
    fn new(py: Python<'_>, run_dir: PathBuf, best: bool) -> PyResult<Self> {
        let dir = onedemo_train::run_dir::RunDir::new(&run_dir);
        let ckpt = if best { dir.best() } else { dir.checkpoint() };
        if onedemo_core::checkpoint::last_complete(&ckpt).is_none() {
            return Err(PyOSError::new_err(if best {
                format!(
                    "{}: no best checkpoint (best/); the run must be trained with keep_best = true",
                    run_dir.display()
                )
            } else {
                format!(
                    "{}: no checkpoint (is it a run directory of `onedemo train`?)",
                    run_dir.display()
                )
            }));
        }
        let (ready_tx, ready) = channel();
        let (requests, rx) = channel();
        std::thread::Builder::new()
            .name("onedemo-run".into())
            .spawn(move || serve(ckpt, ready_tx, rx))
            .map_err(|e| PyOSError::new_err(format!("starting the run's thread: {e}")))?;
        let loaded = wait(py, ready)?;
        Ok(Self {
            spec: loaded.spec,
            config_toml: loaded.config_toml,
            iterations: loaded.iterations,
            agent: Mutex::new(loaded.agent),
            requests: Mutex::new(requests),
        })
    }

    /// The spec of the env the run's agents observe, as JSON.
    fn spec_json(&self) -> PyResult<String> {
        spec_json(&self.spec)
    }

    /// The run's resolved config as TOML.
    fn config_toml(&self) -> String {
        self.config_toml.clone()
    }

    /// Iterations trained.
    fn iterations(&self) -> usize {
        self.iterations
    }

    /// E(τ)'s posterior over z: (mean, variance).
    #[allow(clippy::type_complexity)]
    fn encode<'py>(
        &self,
        py: Python<'py>,
        observations: PyReadonlyArray2<'py, f32>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>)> {
        let spec = &self.spec;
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
        let (mean, var) = self
            .agent
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .encode(&t);
        Ok((PyArray1::from_vec(py, mean), PyArray1::from_vec(py, var)))
    }

    /// π(s, z)'s deterministic action.
    fn act<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArray1<'py, f32>,
        z: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let obs = obs.as_slice().map_err(value_error)?;
        if obs.len() != self.spec.obs_dim {
            return Err(PyValueError::new_err(format!(
                "obs has {} entries, the run's env observes {}",
                obs.len(),
                self.spec.obs_dim
            )));
        }
        let mut action = vec![0.0; self.spec.act_dim];
        self.agent
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .act(obs, z.as_slice().map_err(value_error)?, &mut action)
            .map_err(value_error)?;
        Ok(PyArray1::from_vec(py, action))
    }

    /// `onedemo imitate`: the demo file(s) at `demo`, `episodes` episodes
    /// from seeds `seed`, `seed + 1`, …; the metric of each. Runs on the
    /// run's thread with the GIL released.
    #[pyo3(signature = (demo, episodes=10, seed=0))]
    fn imitate(
        &self,
        py: Python<'_>,
        demo: PathBuf,
        episodes: usize,
        seed: u64,
    ) -> PyResult<Vec<f64>> {
        let (reply, rx) = channel();
        self.ask(Request::Imitate {
            demo,
            episodes,
            seed,
            reply,
        })?;
        wait(py, rx)
    }

    /// `onedemo eval`: the protocol on the run's demo set with `demos`
    /// demos per episode — One-Demo's per-demo scores, then the means of
    /// One-Demo, no encoder and hindsight. Runs on the run's thread with
    /// the GIL released.
    #[pyo3(signature = (demos=1))]
    fn evaluate(&self, py: Python<'_>, demos: usize) -> PyResult<Scores> {
        let (reply, rx) = channel();
        self.ask(Request::Evaluate { demos, reply })?;
        wait(py, rx)
    }
}
