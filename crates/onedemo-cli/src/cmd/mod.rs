//! One file per subcommand.

pub mod demo;
pub mod envs;
pub mod rl;
pub mod rollout;

use onedemo_core::env::Backend;

/// Parses a `--backend` value.
pub fn parse_backend(s: &str) -> Result<Backend, String> {
    Backend::from_name(s).ok_or_else(|| format!("unknown backend `{s}` (rapier, analytic, mujoco)"))
}
