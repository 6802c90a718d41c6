//! The `onedemo` binary end to end: output, files, and one-line errors.

use std::process::Command;

fn onedemo(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_onedemo"))
        .args(args)
        .output()
        .expect("run onedemo");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn envs_lists_the_four_pure_rust_tasks() {
    let (ok, out, _) = onedemo(&["envs"]);
    assert!(ok);
    for id in ["point-chase", "point-multi-goal", "cylinder", "pendulum"] {
        assert!(
            out.lines().any(|l| l.starts_with(id)),
            "{id} missing from:\n{out}"
        );
    }
}

#[test]
fn rollout_shows_the_expert_random_gap() {
    let mean = |policy: &str| -> f64 {
        let (ok, out, err) = onedemo(&[
            "rollout",
            "--env",
            "point-multi-goal",
            "--policy",
            policy,
            "--episodes",
            "10",
        ]);
        assert!(ok, "{err}");
        let m = out
            .split("mean ")
            .nth(1)
            .and_then(|s| s.split_whitespace().next());
        m.and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("no mean in: {out}"))
    };
    assert!(mean("expert") > -0.05);
    assert!(mean("random") < -0.5);
}

#[test]
fn demo_writes_loadable_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("demos");
    let (ok, _, err) = onedemo(&[
        "demo",
        "--env",
        "cylinder",
        "--n",
        "2",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(ok, "{err}");
    let spec = onedemo_envs::entry("cylinder").expect("entry").spec;
    let demos = onedemo_core::demo::load_demo_dir(&out, Some(&spec)).expect("load");
    assert_eq!(demos.len(), 2);
}

#[test]
fn errors_are_one_line_with_a_failing_status() {
    for args in [
        &["rollout", "--env", "no-such-env"][..],
        &["rollout", "--env", "hopper"][..],
        &["rollout", "--env", "pendulum", "--backend", "rapier"][..],
        &["demo", "--env", "cylinder", "--n", "0", "--out", "/tmp/x"][..],
    ] {
        let (ok, _, err) = onedemo(args);
        assert!(!ok, "{args:?} succeeded");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
