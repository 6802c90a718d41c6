//! A fuzz smoke on stable Rust: thousands of seeded mutations (byte flips,
//! truncations, duplications, digit runs) of valid inputs to every loader —
//! demo files, configs and `--set` overrides, replay-buffer snapshots,
//! policy files — must each give a value or a typed error, never a panic or
//! an abort. (`cargo fuzz` targets for the same entry points are the next
//! step: docs/reliability.md.)

use onedemo_core::buffer::{BufferSnapshot, TrajectoryBuffer};
use onedemo_core::demo::Demonstration;
use onedemo_core::mlp_policy::MlpPolicy;
use onedemo_core::seed::{Rng, Seeds};
use onedemo_train::config::{TrainConfig, default_demo_dir};
use rand::Rng as _;

/// One random edit of `text`.
fn mutate(text: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut t = text.to_vec();
    if t.is_empty() {
        return t;
    }
    for _ in 0..rng.random_range(1..4) {
        let k = rng.random_range(0..t.len());
        match rng.random_range(0..6) {
            0 => t[k] ^= 1 << rng.random_range(0..8),
            1 => t.truncate(k),
            2 => {
                let end = (k + rng.random_range(1..64)).min(t.len());
                let chunk = t[k..end].to_vec();
                t.splice(k..k, chunk);
            }
            3 => {
                // A long run of digits: huge sizes and numbers.
                let digits = b"99999999999999999999".to_vec();
                t.splice(k..k, digits);
            }
            4 => t[k] = b"-.e{}[],:\"0n"[rng.random_range(0..12)],
            _ => {
                let end = (k + rng.random_range(1..32)).min(t.len());
                t.drain(k..end);
            }
        }
        if t.is_empty() {
            break;
        }
    }
    t
}

/// `check` on `cases` mutations of `seed_text`; a panic fails the test with
/// the input that caused it.
fn smoke(name: &str, seed_text: &str, cases: usize, check: impl Fn(&str)) {
    let mut rng = Seeds::new(11).rng(name);
    for i in 0..cases {
        let bytes = mutate(seed_text.as_bytes(), &mut rng);
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| check(&text)));
        assert!(
            r.is_ok(),
            "{name} case {i} panicked on:\n{}",
            &text[..text.len().min(400)]
        );
    }
}

#[test]
fn mutated_demo_files_never_panic() {
    let path = default_demo_dir("point-multi-goal").join("demo_000.json");
    let text = std::fs::read_to_string(path).expect("demo");
    let spec = onedemo_envs::entry("point-multi-goal").expect("env").spec;
    smoke("demo", &text, 1500, |t| {
        let _ = Demonstration::from_json(t, Some(&spec));
        let _ = Demonstration::from_json(t, None);
    });
}

#[test]
fn mutated_configs_and_overrides_never_panic() {
    let text = TrainConfig::default().to_toml();
    smoke("config", &text, 3000, |t| {
        if let Ok(c) = TrainConfig::from_toml(t, "fuzz") {
            c.validate().expect("from_toml returns validated configs");
        }
    });
    smoke("override", "sac.hidden=64", 3000, |t| {
        let _ = TrainConfig::default().with_overrides(&[t.to_string()]);
    });
}

#[test]
fn mutated_buffer_snapshots_and_policies_never_panic() {
    let demos =
        onedemo_core::demo::load_demo_dir(&default_demo_dir("pendulum"), None).expect("demos");
    let mut b = TrajectoryBuffer::new(10_000);
    for d in demos.into_iter().take(2) {
        b.push(d.trajectory).expect("push");
    }
    let text = serde_json::to_string(&b.snapshot()).expect("json");
    smoke("buffer", &text, 300, |t| {
        if let Ok(s) = serde_json::from_str::<BufferSnapshot>(t) {
            let _ = TrajectoryBuffer::restore(s);
        }
    });
    let policy = r#"{"source":"test","layers":[{"input":2,"output":2,"weights":[0.5,-0.25,0.1,0.2],"bias":[0.0,0.1]},{"input":2,"output":1,"weights":[1.0,-1.0],"bias":[0.0]}]}"#;
    assert!(
        MlpPolicy::from_json(policy).is_ok(),
        "the seed input is valid"
    );
    smoke("policy", policy, 3000, |t| {
        if let Ok(p) = MlpPolicy::from_json(t) {
            let mut out = vec![0.0; p.output()];
            let input = vec![0.3; p.input()];
            onedemo_core::policy::Policy::act(&mut p.clone(), &input, &mut out);
        }
    });
}
