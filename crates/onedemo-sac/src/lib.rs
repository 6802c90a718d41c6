//! # onedemo-sac
//!
//! The Soft Actor-Critic explorer of One-Demo. Not implemented yet: tracked
//! by issue 4. The crate exists so the workspace has its final shape and
//! dependency direction (sac → nn → core) from the start.
