//! The config parser and `--set` overrides on arbitrary text: a validated
//! config or a typed error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use onedemo_train::config::TrainConfig;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(c) = TrainConfig::from_toml(text, "fuzz") {
            assert!(c.validate().is_ok());
        }
        let _ = TrainConfig::default().with_overrides(&[text.to_string()]);
    }
});
