//! Checkpoints: every module and optimizer state in burn's record format
//! (burnpack), written atomically so a crash never leaves half a file.

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use burn::store::ModuleRecord;
use burn::tensor::Bytes;
use std::path::Path;

/// Why a checkpoint could not be written or read (core's, shared by every
/// crate that saves one).
pub use onedemo_core::checkpoint::CheckpointError;

fn record_err(path: &Path, e: impl std::fmt::Display) -> CheckpointError {
    CheckpointError::Record {
        path: path.to_path_buf(),
        what: e.to_string(),
    }
}

/// A module's parameters as burnpack bytes.
pub fn module_bytes<M: Module>(module: &M) -> Result<Vec<u8>, crate::layout::LayoutError> {
    module
        .clone()
        .into_record()
        .into_bytes()
        .map(|b| b.to_vec())
        .map_err(|e| crate::layout::LayoutError::Record(e.to_string()))
}

/// Loads parameters from burnpack bytes into `module` (same architecture).
pub fn module_from_bytes<M: Module>(
    module: M,
    bytes: &[u8],
) -> Result<M, crate::layout::LayoutError> {
    use crate::layout::LayoutError;
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| LayoutError::Record(e.to_string()))?;
    module
        .try_load_record(record)
        .map_err(|e| LayoutError::Record(e.to_string()))
}

/// Saves a module atomically.
pub fn save_module<M: Module>(module: &M, path: &Path) -> Result<(), CheckpointError> {
    let bytes = module_bytes(module).map_err(|e| record_err(path, e))?;
    onedemo_core::io::write_atomic(path, &bytes).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Loads a module saved by [`save_module`] into `module`.
pub fn load_module<M: Module>(module: M, path: &Path) -> Result<M, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    module_from_bytes(module, &bytes).map_err(|e| record_err(path, e.to_string()))
}

/// Saves an optimizer's state atomically.
pub fn save_optimizer(optim: &ModuleOptimizer, path: &Path) -> Result<(), CheckpointError> {
    let bytes = optim.into_bytes().map_err(|e| record_err(path, e))?;
    onedemo_core::io::write_atomic(path, &bytes).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Loads an optimizer state saved by [`save_optimizer`] into `optim`.
pub fn load_optimizer(
    optim: ModuleOptimizer,
    path: &Path,
) -> Result<ModuleOptimizer, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    optim
        .from_bytes(Bytes::from_bytes_vec(bytes))
        .map_err(|e| record_err(path, e))
}
