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

/// A file-system error at `path` as a checkpoint error.
pub fn io_err(path: &Path, source: std::io::Error) -> CheckpointError {
    CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Serialises `value` to `path` atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), CheckpointError> {
    let text = serde_json::to_vec(value).map_err(|e| CheckpointError::Json {
        path: path.to_path_buf(),
        what: e.to_string(),
    })?;
    onedemo_core::io::write_atomic(path, &text).map_err(|e| io_err(path, e))
}

/// Reads a JSON file written by [`write_json`].
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, CheckpointError> {
    let text = std::fs::read(path).map_err(|e| io_err(path, e))?;
    serde_json::from_slice(&text).map_err(|e| CheckpointError::Json {
        path: path.to_path_buf(),
        what: e.to_string(),
    })
}

/// Writes a checkpoint directory as a whole: `write` fills a fresh sibling
/// directory, which then replaces `dir` by renames. The previous checkpoint
/// in `dir` stays intact until the new one is complete, so a crash or a kill
/// at any point leaves one complete checkpoint.
pub fn write_dir_atomically(
    dir: &Path,
    write: impl FnOnce(&Path) -> Result<(), CheckpointError>,
) -> Result<(), CheckpointError> {
    let parent = dir.parent().unwrap_or(Path::new("."));
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = parent.join(format!(".{name}.partial"));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| io_err(&tmp, e))?;
    write(&tmp)?;
    // Swap directories: old → .old, new → dir, then drop .old.
    let old = parent.join(format!(".{name}.old"));
    let _ = std::fs::remove_dir_all(&old);
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| io_err(dir, e))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| io_err(dir, e))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}
