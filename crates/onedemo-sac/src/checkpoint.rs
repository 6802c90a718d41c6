//! Checkpoint files of SAC and its trainer: burnpack for networks and
//! optimizers (via `onedemo_nn::checkpoint`), JSON for the rest, each
//! written atomically.

use std::path::{Path, PathBuf};

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// A network or optimizer file.
    #[error(transparent)]
    Record(#[from] onedemo_nn::checkpoint::CheckpointError),
    /// A file system error.
    #[error("checkpoint {}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A JSON file is malformed or of another version.
    #[error("checkpoint {}: {what}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// serde's message.
        what: String,
    },
    /// The stored replay buffer is invalid.
    #[error("checkpoint {}: {what}", path.display())]
    Buffer {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
}

pub(crate) fn io_err(path: &Path, source: std::io::Error) -> CheckpointError {
    CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Serialises `value` to `path` atomically.
pub(crate) fn write_json<T: serde::Serialize>(
    path: &Path,
    value: &T,
) -> Result<(), CheckpointError> {
    let text = serde_json::to_vec(value).map_err(|e| CheckpointError::Json {
        path: path.to_path_buf(),
        what: e.to_string(),
    })?;
    onedemo_core::io::write_atomic(path, &text).map_err(|e| io_err(path, e))
}

/// Reads a JSON file written by [`write_json`].
pub(crate) fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, CheckpointError> {
    let text = std::fs::read(path).map_err(|e| io_err(path, e))?;
    serde_json::from_slice(&text).map_err(|e| CheckpointError::Json {
        path: path.to_path_buf(),
        what: e.to_string(),
    })
}
