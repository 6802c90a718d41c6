//! Our hopper model against Gymnasium's own `hopper.xml` (a test fixture):
//! same reset seed, same actions → the same observations, rewards and
//! termination on the same MuJoCo. Only with `--features mujoco`.
#![cfg(feature = "mujoco")]

use onedemo_core::env::Env;
use onedemo_envs::hopper::Hopper;

fn gymnasium_hopper() -> Hopper {
    let path = onedemo_tests::assets_dir().join("../tests/fixtures/gymnasium/hopper.xml");
    let xml = std::fs::read_to_string(&path).expect("fixture");
    Hopper::from_mjcf(&xml, "gymnasium hopper.xml").expect("gymnasium's model compiles")
}

/// A smooth, seed-dependent open-loop gait-like action sequence in [-1, 1].
fn action(seed: u64, k: usize) -> [f32; 3] {
    let t = k as f32 * 0.05 + seed as f32;
    [
        (t * 3.0).sin(),
        (t * 2.3 + 1.0).sin(),
        (t * 4.1 + 2.0).cos(),
    ]
}

#[test]
fn our_model_steps_like_gymnasiums() {
    let (mut ours, mut theirs) = (Hopper::new().expect("ours"), gymnasium_hopper());
    let mut worst = 0.0f32;
    let mut compared = 0;
    for seed in 0..5 {
        let a = ours.reset(seed, None).expect("reset");
        let b = theirs.reset(seed, None).expect("reset");
        assert_eq!(a, b, "reset observations differ (seed {seed})");
        for k in 0..1000 {
            let act = action(seed, k);
            let x = ours.step(&act).expect("step");
            let y = theirs.step(&act).expect("step");
            for (p, q) in x.obs.iter().zip(&y.obs) {
                worst = worst.max((p - q).abs());
            }
            assert!(
                (x.reward - y.reward).abs() < 1e-3,
                "seed {seed} step {k}: reward {} vs {}",
                x.reward,
                y.reward
            );
            assert_eq!(x.terminated, y.terminated, "seed {seed} step {k}");
            compared += 1;
            if x.terminated {
                break;
            }
        }
    }
    eprintln!("{compared} steps compared, worst |Δobs| {worst:e}");
    assert!(compared >= 50, "only {compared} steps compared");
    assert!(worst < 1e-6, "largest observation difference {worst}");
}

/// The raw simulations over 8 s (1000 env steps = 4000 MuJoCo steps) of the same controls,
/// through falls and ground contact, without the env's termination.
#[test]
fn the_raw_simulations_agree_through_falls_and_contacts() {
    use onedemo_envs::mujoco::Sim;
    let path = onedemo_tests::assets_dir().join("../tests/fixtures/gymnasium/hopper.xml");
    let theirs_xml = std::fs::read_to_string(&path).expect("fixture");
    let mut ours = Sim::from_xml_str(onedemo_envs::hopper::HOPPER_MJCF, "ours").expect("ours");
    let mut theirs = Sim::from_xml_str(&theirs_xml, "gymnasium").expect("theirs");
    let mut worst = 0.0f64;
    for k in 0..4000 {
        let a = action(7, k / 4);
        let ctrl: Vec<f64> = a.iter().map(|x| f64::from(*x)).collect();
        ours.set_ctrl(&ctrl).expect("ctrl");
        theirs.set_ctrl(&ctrl).expect("ctrl");
        ours.step().expect("step");
        theirs.step().expect("step");
        for (p, q) in ours.qpos().iter().zip(theirs.qpos()) {
            worst = worst.max((p - q).abs());
        }
        // Both models describe the same bodies, but ours builds capsules
        // from `fromto` and Gymnasium's from pos + quat: last-bit differences
        // in the derived inertias, which contact dynamics amplify (measured:
        // 2e-15 after 250 steps, 9e-13 after 1000, 2e-5 after 4000).
        if k == 999 {
            assert!(worst < 1e-10, "qpos differs by {worst} within 2 s");
        }
    }
    eprintln!("worst |Δqpos| over 4000 steps {worst:e}");
    assert!(worst < 1e-3, "qpos differs by {worst} within 8 s");
}
