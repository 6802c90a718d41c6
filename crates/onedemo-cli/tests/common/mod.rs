//! What the command-line tests share: running the binary, and the `--set`
//! flags of a run that takes seconds.
#![allow(dead_code)]

use std::process::Command;

/// `onedemo ARGS`: whether it succeeded, its stdout and its stderr.
pub fn onedemo(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_onedemo"))
        .args(args)
        .output()
        .expect("run onedemo");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `--set` flags of a run that takes seconds.
pub const TINY: [&str; 20] = [
    "--set",
    "eval_every=1",
    "--set",
    "checkpoint_every=1",
    "--set",
    "loop.trajectories_per_iteration=2",
    "--set",
    "loop.imitation_steps=2",
    "--set",
    "sac.batch_size=16",
    "--set",
    "sac.hidden=16",
    "--set",
    "encoder.hidden=16",
    "--set",
    "policy.hidden=16",
    "--set",
    "baselines.bc_steps=5",
    "--set",
    "encoder.latent=4",
];
