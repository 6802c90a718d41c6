//! A run's checkpoint: every network, optimizer, stream and record, written
//! as one directory swapped in whole, and restored so that the run continues
//! exactly as the saved one would have.

use super::{EvalRecord, References, Run, load_demos, observed_as};
use crate::config::{ImitationEngine, TrainConfig};
use crate::error::RunError;
use crate::explorers::ExplorerState;
use crate::imitator::RunImitator;
use onedemo_core::algorithm::{LoopStreams, PhaseTimes};
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::checkpoint::{CheckpointError, read_json, write_dir_atomically, write_json};
use onedemo_core::demo::Demonstration;
use onedemo_core::seed::Rng;
use onedemo_sac::conditioned::ConditionedState;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The scalar state of a checkpoint.
#[derive(Serialize, Deserialize)]
struct RunState {
    config: TrainConfig,
    iteration: usize,
    wall_s: f64,
    streams: LoopStreams,
    z_noise: Rng,
    diagnostics_rng: Rng,
    references: References,
    records: Vec<EvalRecord>,
    phase_times: PhaseTimes,
    pending_losses: Vec<f64>,
    last_report: Option<(f64, f64)>,
    #[serde(default)]
    scripted_explorer: Option<Rng>,
    #[serde(default)]
    conditioned_explorer: Option<ConditionedState>,
    /// The evaluation demo set's fingerprint at the start ([`demo_fingerprint`]);
    /// absent in checkpoints from before it was recorded.
    #[serde(default)]
    demo_fingerprint: Option<String>,
}

/// A fingerprint of a demo set: CRC-32 over every demo's JSON, in order. A
/// resumed run refuses a set whose fingerprint changed (resume must equal
/// an uninterrupted run).
pub fn demo_fingerprint(demos: &[Demonstration]) -> String {
    let mut h = crc32fast::Hasher::new();
    for d in demos {
        h.update(d.to_json().unwrap_or_default().as_bytes());
    }
    format!("{} demos, crc32 {:08x}", demos.len(), h.finalize())
}

impl Run {
    /// Writes the whole state into `dir` (replacing a previous checkpoint
    /// only once the new one is complete).
    pub fn save(&self, dir: &Path) -> Result<(), RunError> {
        write_dir_atomically(dir, |tmp| {
            let mut explorer = ExplorerState::default();
            self.explorer.save(tmp, &mut explorer)?;
            self.imitator.save(tmp)?;
            self.learner.save(tmp)?;
            write_json(&tmp.join("buffer.json"), &self.buffer.snapshot())?;
            write_json(
                &tmp.join("state.json"),
                &RunState {
                    config: self.config.clone(),
                    iteration: self.iteration,
                    wall_s: self.wall_s,
                    streams: self.streams.clone(),
                    z_noise: self.imitator.main.learner.rng().clone(),
                    diagnostics_rng: self.diagnostics_rng.clone(),
                    references: self.references.clone(),
                    records: self.records.clone(),
                    phase_times: self.phase_times,
                    pending_losses: self.pending_losses.clone(),
                    last_report: self.last_report,
                    scripted_explorer: explorer.scripted,
                    conditioned_explorer: explorer.conditioned,
                    demo_fingerprint: Some(self.demo_fingerprint.clone()),
                },
            )
        })?;
        Ok(())
    }

    /// Restores a run saved by [`Run::save`]; it continues exactly as the
    /// saved one would have. A checkpoint interrupted between its two
    /// renames is found under its `.old` name; every file is checked against
    /// the checkpoint's manifest (a corrupt file is a typed error naming it).
    pub fn load(dir: &Path) -> Result<Self, RunError> {
        if let Some(root) = dir.parent()
            && crate::run_dir::RunDir::new(root).holds_rl_run()
        {
            return Err(RunError::WrongKind {
                dir: root.to_path_buf(),
                what: format!(
                    "this is an `onedemo rl` run, not a One-Demo run: continue it with \
                     `onedemo rl --resume --out {}`",
                    root.display()
                ),
            });
        }
        let dir = &onedemo_core::checkpoint::open_checkpoint(dir)?;
        let path = dir.join("state.json");
        let raw: serde_json::Value = read_json(&path)?;
        // A checkpoint written before a key existed ran on burn, whatever
        // today's default engine is (issue 24 made the fused engines default).
        let legacy_sac = raw.pointer("/config/sac/engine").is_none();
        let legacy_imitation = raw.pointer("/config/imitation/engine").is_none();
        let mut state: RunState =
            serde_json::from_value(raw).map_err(|e| CheckpointError::Json {
                path: path.clone(),
                what: e.to_string(),
            })?;
        if legacy_sac {
            state.config.sac.engine = onedemo_sac::Engine::Burn;
        }
        if legacy_imitation {
            state.config.imitation.engine = ImitationEngine::Burn;
        }
        let config = state.config;
        let env = onedemo_envs::make(&config.env, config.backend)?;
        let demos = load_demos(&config, env.spec())?;
        let fingerprint = demo_fingerprint(&demos);
        if let Some(saved) = state.demo_fingerprint.filter(|f| *f != fingerprint) {
            return Err(RunError::DemoSetChanged {
                dir: config.demo_source().to_string(),
                what: format!(
                    "the demo set changed since the run started ({saved} then, {fingerprint} now): \
                     restore it, or start a new run"
                ),
            });
        }
        let crate::observation::Seen { env, demos, full } =
            crate::observation::observed(&observed_as(&config), env, demos)?;
        let spec = env.spec().clone();
        let explorer = crate::explorers::load(
            &config.explorer_settings_behind(full.as_ref().map(|f| &f.view)),
            &spec,
            dir,
            ExplorerState {
                scripted: state.scripted_explorer,
                conditioned: state.conditioned_explorer,
            },
        )?;
        let imitator = RunImitator::load(&config, &spec, dir, state.z_noise)?;
        let learner = crate::learner::load(&config, &spec, dir)?;
        let buffer =
            TrajectoryBuffer::restore(read_json(&dir.join("buffer.json"))?).map_err(|e| {
                RunError::Mismatch {
                    path: dir.join("buffer.json").display().to_string(),
                    what: e.to_string(),
                }
            })?;
        Ok(Self {
            config,
            env,
            spec,
            demos,
            explorer,
            imitator,
            learner,
            buffer,
            streams: state.streams,
            diagnostics_rng: state.diagnostics_rng,
            iteration: state.iteration,
            wall_s: state.wall_s,
            references: state.references,
            records: state.records,
            phase_times: state.phase_times,
            pending_losses: state.pending_losses,
            last_report: state.last_report,
            demo_fingerprint: fingerprint,
            full,
            explorer_strip: None,
        })
    }
}
