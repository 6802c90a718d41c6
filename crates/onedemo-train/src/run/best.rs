//! The best checkpoint (`keep_best`): early stopping on the evaluation demos.
//! One-Demo's score on Hopper moves by a factor of five between records
//! (docs/results.md §15.3), so the last checkpoint is a poor pick; like SB3's
//! `EvalCallback` (`best_model`) and `onedemo rl` (`best_policy.json`), the run
//! keeps the state of its best evaluation so far. Chosen on the run's demo
//! set, it is an honest estimate only on another set (`onedemo eval --best
//! --demo-dir`): the maximum of noisy scores is biased upwards.

use super::Run;
use crate::error::RunError;
use crate::run_dir::RunDir;

impl Run {
    /// Whether the run stands at its best evaluation so far: the latest
    /// record was taken at the current iteration and its One-Demo score is
    /// finite and above every earlier record's (ties keep the earlier).
    pub fn at_best_record(&self) -> bool {
        let Some((last, before)) = self.records.split_last() else {
            return false;
        };
        last.iteration == self.iteration
            && last.one_demo.is_finite()
            && before
                .iter()
                .all(|r| r.one_demo < last.one_demo || r.one_demo.is_nan())
    }

    /// With `keep_best`, writes the whole checkpoint to `<run>/best/` when the
    /// run stands at its best record (atomically, as [`Run::save`]: a crash
    /// leaves the previous best). Idempotent: the state at a record is the
    /// same whenever it is saved.
    pub fn keep_best(&self, dir: &RunDir) -> Result<(), RunError> {
        if self.config.keep_best && self.at_best_record() {
            self.save(&dir.best())?;
        }
        Ok(())
    }
}
