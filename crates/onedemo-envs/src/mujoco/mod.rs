//! The MuJoCo backend's safe layer over `onedemo-mujoco-sys` (feature
//! `mujoco`; the system library is Debian's libmujoco-dev, MuJoCo 2.2.2).
//!
//! [`Sim`] owns a model and its data and frees both on drop. Every failure
//! MuJoCo can report comes back as a typed [`MjError`]: the XML compiler's
//! own message, names resolved once at load (an unknown name is an error,
//! never a silent −1), warnings raised during a step (instability, bad
//! numbers), and divergence (non-finite accelerations) with the step at which
//! it happened. No Rust callback is registered with MuJoCo, so no panic can
//! cross the FFI boundary.

#![allow(unsafe_code)]

pub mod point;
mod render;
mod sim;

pub(crate) use render::{Marker, Viewpoint, render};

pub use sim::{MjError, ObjKind, Sim, check_version, version};

use onedemo_core::env::{EnvError, EnvSpec};

/// A MuJoCo failure during step `step` of `spec`'s env, as the env's typed
/// error (for `map_err` on every `Sim` call of a MuJoCo task).
pub(crate) fn env_error(spec: &EnvSpec, step: usize) -> impl Fn(MjError) -> EnvError + '_ {
    move |e| EnvError::Diverged {
        env: spec.id.clone(),
        step,
        what: e.to_string(),
    }
}
