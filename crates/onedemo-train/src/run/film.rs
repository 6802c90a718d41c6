//! Pictures of what B holds (issue 30, `eval.video = true`): at each
//! evaluation, the explorer's latest trajectories replayed from their reset
//! seeds and stored actions and drawn as a film strip, one row each — what
//! the buffer is filled with, seen rather than read from the diagnostics.
//!
//! Episode k of a run was reset with [`LoopStreams::episode_seed`]`(k)`, and
//! B numbers its trajectories in the order they were collected, so the
//! trajectory with id k is episode k; the replay is checked against the
//! stored observations (a mismatch is an error, never a picture of another
//! episode). Replaying resets the run's env, which every collection and
//! evaluation resets again before use, so the run itself is unchanged.
//!
//! [`LoopStreams::episode_seed`]: onedemo_core::algorithm::LoopStreams::episode_seed

use super::Run;
use crate::error::RunError;
use crate::video::{self, Recording};
use onedemo_core::render::{Frame, RenderSpec};

/// How many of B's latest trajectories a strip shows.
pub const EXPLORER_FILMS: usize = 3;
/// Frames per trajectory in the strip.
pub const EXPLORER_FRAMES: usize = 8;

impl Run {
    /// The latest evaluation's strip of B and its iteration (`eval.video`;
    /// `None` before the first evaluation of this process).
    pub fn explorer_strip(&self) -> Option<(usize, &Frame)> {
        self.explorer_strip.as_ref().map(|(i, f)| (*i, f))
    }

    /// The strip of B's latest [`EXPLORER_FILMS`] trajectories, oldest on
    /// top, or `None` while B is empty.
    pub(super) fn film_explorer(&mut self) -> Result<Option<Frame>, RunError> {
        let skip = self.buffer.len().saturating_sub(EXPLORER_FILMS);
        let latest: Vec<_> = self
            .buffer
            .iter()
            .skip(skip)
            .map(|(id, t)| (id, t.clone()))
            .collect();
        if latest.is_empty() {
            return Ok(None);
        }
        let size = RenderSpec::new(160, 120);
        let mut recordings: Vec<Recording> = vec![];
        for (id, t) in &latest {
            let seed = self.streams.episode_seed(id.0);
            let stride = (t.len() / (EXPLORER_FRAMES - 1)).max(1);
            recordings.push(video::record_replay(
                self.env.as_mut(),
                t,
                seed,
                &size,
                stride,
                &format!("B #{}", id.0),
                "this run's explorer",
            )?);
        }
        let rows: Vec<&Recording> = recordings.iter().collect();
        Ok(Some(video::film_strip(&rows, EXPLORER_FRAMES)?))
    }
}
