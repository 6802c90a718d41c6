//! Every MJCF under `crates/onedemo-envs/assets/mjcf/` compiles and survives 1 s of quasi-random
//! control without a MuJoCo warning. Only with `--features mujoco`.
#![cfg(feature = "mujoco")]

use onedemo_envs::mujoco::Sim;

#[test]
fn every_model_loads_and_steps_one_second_without_warnings() {
    let root = onedemo_tests::assets_dir().join("../crates/onedemo-envs/assets/mjcf");
    let mut n = 0;
    for model in std::fs::read_dir(&root).expect("crates/onedemo-envs/assets/mjcf") {
        let dir = model.expect("entry").path();
        for file in std::fs::read_dir(&dir).expect("model dir") {
            let path = file.expect("entry").path();
            if path.extension().is_none_or(|e| e != "xml") {
                continue;
            }
            let mut sim = Sim::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            let steps = (1.0 / sim.timestep()).round() as usize;
            let nu = sim.nu();
            for k in 0..steps {
                // Quasi-random (golden-ratio sequence) controls in [-1, 1].
                let ctrl: Vec<f64> = (0..nu)
                    .map(|j| (((k * nu + j) as f64 * 0.618_033_988_75).fract() * 2.0) - 1.0)
                    .collect();
                sim.set_ctrl(&ctrl).expect("ctrl");
                sim.step()
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            }
            n += 1;
        }
    }
    assert!(n >= 1, "no MJCF found under {}", root.display());
}
