//! The pure-Rust backend: point-mass tasks on rapier3d.

mod agent;
mod world;

pub(crate) use agent::RapierAgent;
