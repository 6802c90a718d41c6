//! SAC on the true reward through the one training layer: deterministic per
//! seed, resumable exactly, and writing its run directory.

use onedemo_sac::SacConfig;
use onedemo_train::rl_run::{RlConfig, RlRecord, RlRun};
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::{Start, Training, train};

fn tiny(seed: u64, steps: usize) -> RlConfig {
    RlConfig {
        env: "pendulum".into(),
        backend: None,
        seed,
        steps,
        eval_every: 200,
        eval_episodes: 2,
        task: None,
        sac: SacConfig {
            hidden: 16,
            layers: 2,
            batch_size: 16,
            random_steps: 50,
            ..SacConfig::default()
        },
    }
}

/// A record without its wall time.
fn learned(r: &RlRecord) -> String {
    let mut r = r.clone();
    r.wall_s = 0.0;
    format!("{r:?}")
}

fn fresh(config: RlConfig, dir: &std::path::Path) -> RlRun {
    train(
        &RunDir::new(dir),
        Start::Fresh(Box::new(config)),
        &mut |_: &RlRun, _| {},
    )
    .expect("train")
}

#[test]
fn an_rl_run_is_deterministic_resumable_and_writes_its_directory() {
    let tmp = tempfile::tempdir().expect("tmp");
    let a = fresh(tiny(2, 600), &tmp.path().join("a"));
    let b = fresh(tiny(2, 600), &tmp.path().join("b"));
    let ra: Vec<_> = a.records().iter().map(learned).collect();
    assert_eq!(ra.len(), 3, "an evaluation every 200 steps");
    assert_eq!(ra, b.records().iter().map(learned).collect::<Vec<_>>());
    let c = fresh(tiny(3, 600), &tmp.path().join("c"));
    assert_ne!(ra, c.records().iter().map(learned).collect::<Vec<_>>());

    // Stopped at 400 steps, resumed to 600: the same as uninterrupted.
    let dir = tmp.path().join("resumed");
    fresh(tiny(2, 400), &dir);
    let mut seen = vec![];
    let resumed: RlRun = train(
        &RunDir::new(&dir),
        Start::Resume { total: Some(600) },
        &mut |run: &RlRun, evaluated| {
            if evaluated {
                seen.push(run.progress().done);
            }
        },
    )
    .expect("resume");
    assert_eq!(seen, [600]);
    assert_eq!(
        resumed.records().iter().map(learned).collect::<Vec<_>>(),
        ra,
        "resumed run differs from the uninterrupted one"
    );
    for f in [
        "run.json",
        "metrics.jsonl",
        "metrics.csv",
        "curve.svg",
        "curve.png",
        "policy.json",
        "best_policy.json",
        "checkpoint/run_state.json",
    ] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    let csv = std::fs::read_to_string(dir.join("metrics.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 4, "{csv}");
    let run: RlConfig =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).expect("run.json"))
            .expect("run.json parses");
    assert_eq!(run.steps, 600);
    // A total below the steps taken is refused (and run.json kept).
    let shorter = train(
        &RunDir::new(&dir),
        Start::Resume { total: Some(100) },
        &mut |_: &RlRun, _| {},
    );
    assert!(
        shorter
            .err()
            .is_some_and(|e| e.to_string().contains("can only be extended")),
        "a shorter resume was accepted"
    );
    // A second fresh run into the same directory is refused.
    let again = train(
        &RunDir::new(&dir),
        Start::Fresh(Box::new(tiny(2, 600))),
        &mut |_: &RlRun, _| {},
    );
    assert!(again.is_err());
}

#[test]
fn bad_rl_settings_are_one_line_errors() {
    let tmp = tempfile::tempdir().expect("tmp");
    for (config, key) in [
        (
            RlConfig {
                eval_every: 0,
                ..tiny(0, 10)
            },
            "eval_every",
        ),
        (
            RlConfig {
                env: "no-such-env".into(),
                ..tiny(0, 10)
            },
            "no-such-env",
        ),
    ] {
        let e = train(
            &RunDir::new(tmp.path().join(key)),
            Start::Fresh(Box::new(config)),
            &mut |_: &RlRun, _| {},
        )
        .err()
        .expect(key);
        assert!(e.to_string().contains(key), "{e}");
        assert!(!tmp.path().join(key).join("run.json").exists());
    }
}
