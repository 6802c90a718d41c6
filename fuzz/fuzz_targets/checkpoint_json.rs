//! The checkpoint loaders for plain data on arbitrary bytes: replay-buffer
//! snapshots and policy files.
#![no_main]

use libfuzzer_sys::fuzz_target;
use onedemo_core::buffer::{BufferSnapshot, TrajectoryBuffer};
use onedemo_core::mlp_policy::MlpPolicy;
use onedemo_core::policy::Policy as _;

fuzz_target!(|data: &[u8]| {
    if let Ok(s) = serde_json::from_slice::<BufferSnapshot>(data) {
        let _ = TrajectoryBuffer::restore(s);
    }
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(mut p) = MlpPolicy::from_json(text) {
            let input = vec![0.5; p.input()];
            let mut out = vec![0.0; p.output()];
            p.act(&input, &mut out);
        }
    }
});
