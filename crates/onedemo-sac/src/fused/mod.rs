//! The fused SAC engine (`sac.engine = "fused"`): actor, twin critics and
//! Adam on contiguous `f32` buffers with hand-derived backward passes, a
//! few `gemm` matrix products per layer. The burn engine stays the
//! reference: `tests/engines.rs` checks that both give the same parameters
//! after identical updates, and the learning tests run on both. The layers,
//! stacks and Adam are `onedemo_nn::fused`'s, shared with the fused encoder.

pub mod actor;
pub mod engine;
pub use onedemo_nn::fused::{adam, dense, stack};

pub use engine::{FusedSac, OptimizerSteps};
