//! The pure-Rust backend: point-mass tasks on rapier3d.

mod world;

pub(crate) use world::{DiscShape, DiscSpec, PlanarWorld};
