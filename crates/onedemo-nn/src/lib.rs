//! # onedemo-nn
//!
//! The burn networks of One-Demo (trajectory encoders, context policy,
//! imitation learner, baselines). Not implemented yet: tracked by issue 3.
//! The crate exists so the workspace has its final shape and dependency
//! direction (nn → core) from the start.
