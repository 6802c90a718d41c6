//! SAC's checkpoint files and directories: the machinery is core's
//! ([`onedemo_core::checkpoint`], shared by every crate that saves a
//! checkpoint), re-exported here under the path SAC's users know.

pub use onedemo_core::checkpoint::*;
