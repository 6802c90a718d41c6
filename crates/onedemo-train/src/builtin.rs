//! The demo sets and configs compiled into the library (build.rs), so a
//! binary installed with `cargo install --path crates/onedemo-cli` trains
//! and evaluates from any directory without the source tree.
//!
//! ```
//! let toml = onedemo_train::builtin::config("point-multi-goal.toml").expect("built in");
//! assert!(toml.contains("goal_sac"));
//! let files = onedemo_train::builtin::demo_files("point-multi-goal");
//! assert_eq!(files.len(), 10);
//! ```

use onedemo_core::demo::{DemoError, DemoErrorKind, Demonstration};
use onedemo_core::env::EnvSpec;
use std::path::PathBuf;

include!(concat!(env!("OUT_DIR"), "/builtin_assets.rs"));

/// How built-in files are named in messages.
pub const PREFIX: &str = "<built-in>";

/// The built-in `configs/<name>` (e.g. `point-multi-goal.toml`,
/// `paper/hopper.toml`).
pub fn config(name: &str) -> Option<&'static str> {
    CONFIGS.iter().find(|(k, _)| *k == name).map(|(_, v)| *v)
}

/// The built-in demo set `set` (`<env>` or `mujoco/<env>`): (file name, JSON)
/// in name order; empty when there is none.
pub fn demo_files(set: &str) -> Vec<(&'static str, &'static str)> {
    let prefix = format!("{set}/");
    DEMOS
        .iter()
        .filter_map(|(k, v)| {
            let name = k.strip_prefix(&prefix)?;
            (name.starts_with("demo_") && !name.contains('/')).then_some((name, *v))
        })
        .collect()
}

/// Loads and validates the built-in demo set `set` against `spec`.
pub fn demos(set: &str, spec: Option<&EnvSpec>) -> Result<Vec<Demonstration>, DemoError> {
    let path = |name: &str| PathBuf::from(format!("{PREFIX}/assets/demos/{set}/{name}"));
    let files = demo_files(set);
    if files.is_empty() {
        return Err(DemoError {
            path: path(""),
            kind: DemoErrorKind::EmptyDir,
        });
    }
    files
        .into_iter()
        .map(|(name, text)| {
            Demonstration::from_json(text, spec).map_err(|kind| DemoError {
                path: path(name),
                kind,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_default_set_and_config_is_built_in_and_loads() {
        for e in onedemo_envs::list() {
            let demos = demos(&e.spec.id, Some(&e.spec)).expect("built-in demos");
            assert_eq!(demos.len(), 10, "{}", e.spec.id);
        }
        assert!(demo_files("validation/point-multi-goal").is_empty());
        assert!(demos("no-such-env", None).is_err());
        for name in [
            "point-multi-goal.toml",
            "paper/point-multi-goal.toml",
            "sac/hopper-expert.toml",
        ] {
            assert!(config(name).is_some(), "{name}");
        }
    }
}
