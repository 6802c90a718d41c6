//! Helpers shared by the integration tests in `tests/tests/`.

use onedemo_core::prelude::*;
use std::path::PathBuf;

/// The workspace's `assets/` directory.
pub fn assets_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

/// Every registered (id, backend) pair.
pub fn all_envs() -> Vec<(String, Backend)> {
    onedemo_envs::list()
        .into_iter()
        .flat_map(|e| {
            let id = e.spec.id.clone();
            e.backends.into_iter().map(move |b| (id.clone(), b))
        })
        .collect()
}

/// Makes an env, panicking with its id if the registry cannot.
pub fn make(id: &str, backend: Backend) -> Box<dyn Env> {
    onedemo_envs::make(id, Some(backend)).unwrap_or_else(|e| panic!("make {id}: {e}"))
}

/// Mean of a slice.
pub fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}
