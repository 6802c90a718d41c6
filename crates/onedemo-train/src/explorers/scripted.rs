//! What the scripted explorers share (`random`, `random_targets`): a policy
//! that learns nothing — no batches drawn, no updates — and whose only
//! state is its draw stream, checkpointed under `scripted_explorer`.

use super::{ExplorerState, RunExplorer};
use onedemo_core::algorithm::Explorer;
use onedemo_core::buffer::{BufferError, TrajectoryBuffer, TransitionBatch};
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::policy::Policy;
use onedemo_core::seed::Rng;
use std::path::Path;

/// A scripted policy's draw stream.
pub(super) trait DrawStream {
    /// The stream, to checkpoint.
    fn stream(&self) -> &Rng;
}

/// A scripted policy as Algorithm 1's explorer.
pub(super) struct Scripted<P>(pub P);

impl<P: Policy> Explorer for Scripted<P> {
    fn policy(&mut self) -> &mut dyn Policy {
        &mut self.0
    }

    fn update(&mut self, _: &TransitionBatch) {}

    /// It learns nothing: no batches are drawn.
    fn explore_step(
        &mut self,
        _: &TrajectoryBuffer,
        _: &mut Rng,
        _: usize,
    ) -> Result<(), BufferError> {
        Ok(())
    }
}

impl<P: Policy + DrawStream> RunExplorer for Scripted<P> {
    fn save(&self, _: &Path, state: &mut ExplorerState) -> Result<(), CheckpointError> {
        state.scripted = Some(self.0.stream().clone());
        Ok(())
    }
}
