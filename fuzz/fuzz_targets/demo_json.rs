//! The demonstration loader on arbitrary bytes: a value or a typed error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use onedemo_core::demo::Demonstration;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let spec = onedemo_envs::entry("point-multi-goal").map(|e| e.spec).ok();
        let _ = Demonstration::from_json(text, spec.as_ref());
        let _ = Demonstration::from_json(text, None);
    }
});
