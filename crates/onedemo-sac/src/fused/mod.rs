//! The fused SAC engine (`sac.engine = "fused"`): actor, twin critics and
//! Adam on contiguous `f32` buffers with hand-derived backward passes, a
//! few `gemm` matrix products per layer. The burn engine stays the
//! reference: `tests/engines.rs` checks that both give the same parameters
//! after identical updates, and the learning tests run on both.

pub mod actor;
pub mod adam;
pub mod dense;
pub mod engine;
pub mod stack;

pub use engine::{FusedSac, OptimizerSteps};
