//! SAC as One-Demo's exploration policy ρ (core's [`Explorer`] behaviour).

use crate::sac::Sac;
use onedemo_core::algorithm::Explorer;
use onedemo_core::buffer::TransitionBatch;
use onedemo_core::policy::Policy;

/// Exploration samples from π(·|s).
impl Policy for Sac {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        action.copy_from_slice(&Sac::act(self, obs, false));
    }
}

impl Explorer for Sac {
    fn policy(&mut self) -> &mut dyn Policy {
        self
    }

    fn update(&mut self, batch: &TransitionBatch) {
        Sac::update(self, batch);
    }
}
