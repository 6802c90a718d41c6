//! One process per run directory: an exclusive lock on `<dir>/.lock` held
//! for the life of a `train`, `rl` or `experiment` (the OS releases it when
//! the process ends, however it ends). A second process gets a one-line
//! error naming the holder's pid.

use crate::error::RunError;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read as _, Seek as _, Write as _};
use std::path::{Path, PathBuf};

/// The lock file's name inside a run directory.
pub const LOCK_FILE: &str = ".lock";

/// A held lock; released when dropped.
#[derive(Debug)]
pub struct RunLock {
    _file: File,
    path: PathBuf,
}

impl RunLock {
    /// Takes the lock of `dir` (creating the directory), or says who holds it.
    pub fn acquire(dir: &Path) -> Result<Self, RunError> {
        let io = |path: &Path, source| RunError::Output {
            path: path.to_path_buf(),
            source,
        };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|e| io(&path, e))?;
        match file.try_lock() {
            Ok(()) => {
                // Record the holder for the error message of the next one.
                file.set_len(0).map_err(|e| io(&path, e))?;
                file.rewind().map_err(|e| io(&path, e))?;
                write!(file, "{}", std::process::id()).map_err(|e| io(&path, e))?;
                file.flush().map_err(|e| io(&path, e))?;
                Ok(Self { _file: file, path })
            }
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                Err(RunError::Locked {
                    dir: dir.to_path_buf(),
                    holder: holder.trim().to_string(),
                })
            }
            Err(TryLockError::Error(e)) => Err(io(&path, e)),
        }
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_a_directory_names_the_holder_and_waits_for_its_release() {
        let tmp = tempfile::tempdir().expect("tmp");
        let dir = tmp.path().join("run");
        let first = RunLock::acquire(&dir).expect("first");
        let e = RunLock::acquire(&dir).expect_err("second");
        let msg = e.to_string();
        assert!(msg.contains(&std::process::id().to_string()), "{msg}");
        assert!(msg.contains("in use"), "{msg}");
        drop(first);
        assert!(RunLock::acquire(&dir).is_ok(), "released on drop");
    }
}
