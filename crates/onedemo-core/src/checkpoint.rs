//! Checkpoints as files and directories, for every crate that saves one
//! (networks in `onedemo_nn::checkpoint`, SAC and its trainer, a run):
//! JSON files written atomically, and checkpoint directories written as a
//! whole — filled beside the old one, listed in a manifest of CRC-32s, then
//! swapped in by renames — so a crash at any point leaves one complete,
//! verifiable checkpoint (docs/reliability.md).

use std::path::{Path, PathBuf};

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// A network or optimizer file is not a record of that network (burn's
    /// message, from `onedemo_nn::checkpoint`).
    #[error("checkpoint {}: {what}", path.display())]
    Record {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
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
    /// A file's bytes differ from the checksum its checkpoint recorded
    /// (corruption), or a recorded file is missing.
    #[error("checkpoint {}: {what}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What differs.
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
    crate::io::write_atomic(path, &text).map_err(|e| io_err(path, e))
}

/// Reads a JSON file written by [`write_json`].
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, CheckpointError> {
    let text = std::fs::read(path).map_err(|e| io_err(path, e))?;
    serde_json::from_slice(&text).map_err(|e| CheckpointError::Json {
        path: path.to_path_buf(),
        what: e.to_string(),
    })
}

/// The manifest every checkpoint directory carries: a CRC-32 per file.
pub const MANIFEST: &str = "MANIFEST.json";

/// The marker every checkpoint directory written with a manifest carries:
/// without the manifest beside it the checkpoint is refused (deleting
/// `MANIFEST.json` must not turn the check off); only a checkpoint with
/// neither, written before manifests existed, loads unchecked.
pub const FORMAT: &str = "FORMAT";

/// [`FORMAT`]'s content.
const FORMAT_TEXT: &str = "onedemo checkpoint 2: every file is listed in MANIFEST.json\n";

/// `dir`'s sibling `.<name>.<suffix>` (the swap's temporary names).
fn sibling(dir: &Path, suffix: &str) -> PathBuf {
    let parent = dir.parent().unwrap_or(Path::new("."));
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    parent.join(format!(".{name}.{suffix}"))
}

/// Where the last complete checkpoint of `dir` is: `dir`, or its `.old`
/// sibling when a save stopped between its two renames (`None`: there is
/// none). Read-only: [`write_dir_atomically`] moves `.old` back.
pub fn last_complete(dir: &Path) -> Option<PathBuf> {
    let old = sibling(dir, "old");
    if dir.is_dir() {
        Some(dir.to_path_buf())
    } else if old.is_dir() {
        Some(old)
    } else {
        None
    }
}

/// The last complete checkpoint of `dir` ([`last_complete`]), checked
/// against its manifest ([`verify`]); the error when there is none.
pub fn open_checkpoint(dir: &Path) -> Result<PathBuf, CheckpointError> {
    let found = last_complete(dir).ok_or_else(|| {
        io_err(
            dir,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no checkpoint here"),
        )
    })?;
    verify(&found)?;
    Ok(found)
}

/// Every file under `dir` (relative paths with `/`), sorted.
fn files_under(dir: &Path) -> Result<Vec<String>, CheckpointError> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) -> Result<(), CheckpointError> {
        for e in std::fs::read_dir(dir).map_err(|e| io_err(dir, e))? {
            let path = e.map_err(|e| io_err(dir, e))?.path();
            if path.is_dir() {
                walk(root, &path, out)?;
            } else if let Ok(rel) = path.strip_prefix(root) {
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
        Ok(())
    }
    let mut out = vec![];
    walk(dir, dir, &mut out)?;
    out.sort();
    Ok(out)
}

fn crc32_of(path: &Path) -> Result<u32, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    Ok(crc32fast::hash(&bytes))
}

/// Writes `dir`'s manifest: the CRC-32 of every file in it.
fn write_manifest(dir: &Path) -> Result<(), CheckpointError> {
    let mut sums = std::collections::BTreeMap::new();
    for rel in files_under(dir)?.into_iter().filter(|f| f != MANIFEST) {
        sums.insert(rel.clone(), format!("{:08x}", crc32_of(&dir.join(&rel))?));
    }
    // The manifest's own entry: the CRC-32 of the other entries, so a
    // corrupt manifest is told apart from a missing or corrupt file.
    let own = self_sum(&sums);
    sums.insert(MANIFEST.to_string(), own);
    write_json(&dir.join(MANIFEST), &sums)
}

/// The CRC-32 of a manifest's entries (its own excluded), as JSON.
fn self_sum(sums: &std::collections::BTreeMap<String, String>) -> String {
    let mut h = crc32fast::Hasher::new();
    for (k, v) in sums.iter().filter(|(k, _)| *k != MANIFEST) {
        h.update(k.as_bytes());
        h.update(&[0]);
        h.update(v.as_bytes());
        h.update(&[0]);
    }
    format!("{:08x}", h.finalize())
}

/// Checks every file of a checkpoint against its manifest; a typed error
/// names the first file that is missing or whose bytes changed. A
/// checkpoint written before manifests existed (no manifest and no
/// [`FORMAT`] marker in `dir`) passes.
pub fn verify(dir: &Path) -> Result<(), CheckpointError> {
    let path = dir.join(MANIFEST);
    if !path.exists() {
        if dir.join(FORMAT).exists() {
            return Err(CheckpointError::Corrupt {
                path,
                what: "missing: this checkpoint was written with a manifest, and without it \
                       its files cannot be checked"
                    .into(),
            });
        }
        return Ok(());
    }
    let sums: std::collections::BTreeMap<String, String> =
        read_json(&path).map_err(|e| CheckpointError::Corrupt {
            path: path.clone(),
            what: format!(
                "MANIFEST.json is corrupt ({}): the checkpoint cannot be checked",
                match e {
                    CheckpointError::Json { what, .. } => what,
                    other => other.to_string(),
                }
            ),
        })?;
    // Manifests written before the own entry existed have none.
    if let Some(own) = sums.get(MANIFEST)
        && *own != self_sum(&sums)
    {
        return Err(CheckpointError::Corrupt {
            path,
            what: "MANIFEST.json is corrupt (its own CRC-32 differs): the checkpoint cannot be checked"
                .into(),
        });
    }
    for (rel, want) in sums.into_iter().filter(|(k, _)| k != MANIFEST) {
        let file = dir.join(&rel);
        if !file.is_file() {
            return Err(CheckpointError::Corrupt {
                path: file,
                what: "listed in the manifest but missing".into(),
            });
        }
        let found = format!("{:08x}", crc32_of(&file)?);
        if found != want {
            return Err(CheckpointError::Corrupt {
                path: file,
                what: format!("CRC-32 {found}, the manifest recorded {want}: the file is corrupt"),
            });
        }
    }
    Ok(())
}

/// Writes a checkpoint directory as a whole: `write` fills a fresh sibling
/// directory, which then replaces `dir` by renames. The previous checkpoint
/// in `dir` stays intact until the new one is complete, so a crash or a kill
/// at any point leaves one complete checkpoint.
pub fn write_dir_atomically(
    dir: &Path,
    write: impl FnOnce(&Path) -> Result<(), CheckpointError>,
) -> Result<(), CheckpointError> {
    let old = sibling(dir, "old");
    // A save that stopped between its renames left the last good checkpoint
    // as `.old`: put it back first, so nothing below can delete it.
    if !dir.exists() && old.is_dir() {
        std::fs::rename(&old, dir).map_err(|e| io_err(&old, e))?;
    }
    let tmp = sibling(dir, "partial");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| io_err(&tmp, e))?;
    write(&tmp)?;
    crate::io::write_atomic(&tmp.join(FORMAT), FORMAT_TEXT.as_bytes())
        .map_err(|e| io_err(&tmp.join(FORMAT), e))?;
    write_manifest(&tmp)?;
    // Swap directories: old → .old, new → dir, then drop .old.
    let _ = std::fs::remove_dir_all(&old);
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| io_err(dir, e))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| io_err(dir, e))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}
