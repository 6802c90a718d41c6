//! Networks on plain `f32` buffers with hand-written backward passes, every
//! product a `gemm` call: no per-operation framework cost (docs/benchmarks.md,
//! issue 13). burn stays the reference; each fused network has a test that
//! it computes what its burn counterpart computes.
//!
//! | file | what |
//! |---|---|
//! | [`dense`] | one linear layer, its gradients and Adam moments; the `gemm` call |
//! | [`stack`] | ReLU stacks of dense layers with a forward tape |
//! | [`adam`] | Adam with burn 0.22's exact arithmetic |
//! | [`encoder`] | the Gaussian-factor encoder (Eqs. 3–5), forward and backward |
//! | [`imitation`] | one joint step of E and π(s, z) with the BC loss and both Adams (Alg. 1 lines 5–10) |
//! | [`math`] | branch-free exp and softplus that vectorise |
//! | [`simd`] | the elementwise loops compiled for AVX-512F / AVX2 / baseline, chosen at run time, the same bits on each |
//! | [`shadow`] | the lockstep diagnostic: a fused copy of E and π following the burn learner (issue 24) |

pub mod adam;
pub mod dense;
pub mod encoder;
pub mod imitation;
pub mod math;
pub mod shadow;
pub mod simd;
pub mod stack;
