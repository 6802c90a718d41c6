//! MJCF through the safe wrapper (feature `mujoco`): a model that compiles,
//! resolves and steps, or a typed error — never a crash on our side.
#![no_main]

use libfuzzer_sys::fuzz_target;
use onedemo_envs::mujoco::Sim;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(mut sim) = Sim::from_xml_str(text, "fuzz") {
            let _ = sim.joint_address("agent_x");
            let _ = sim.step();
        }
    }
});
