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

#[test]
fn rl_runs_and_resumes_exactly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = |n: &str| dir.path().join(n).to_str().expect("utf8").to_string();
    let (straight, split) = (path("straight"), path("split"));
    let common = [
        "--env",
        "pendulum",
        "--seed",
        "3",
        "--eval-every",
        "400",
        "--eval-episodes",
        "2",
    ];
    let run = |out: &str, steps: &str, resume: bool| {
        let mut args = vec!["rl", "--out", out, "--steps", steps];
        if resume {
            args.push("--resume");
        } else {
            args.extend(common);
        }
        let (ok, stdout, err) = onedemo(&args);
        assert!(ok, "{err}");
        stdout
    };
    let out = run(&straight, "1200", false);
    assert!(out.contains("final evaluation return"), "{out}");
    run(&split, "800", false);
    run(&split, "1200", true);
    let read = |d: &str| {
        std::fs::read_to_string(std::path::Path::new(d).join("metrics.jsonl")).expect("metrics")
    };
    let scores = |text: String| -> Vec<String> {
        text.lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).expect("json");
                format!(
                    "{} {} {}",
                    v["env_steps"], v["eval_score"], v["critic_loss"]
                )
            })
            .collect()
    };
    let (a, b) = (scores(read(&straight)), scores(read(&split)));
    assert_eq!(a.len(), 3, "{a:?}");
    assert_eq!(a, b, "resumed run differs from the uninterrupted one");
    let csv =
        std::fs::read_to_string(std::path::Path::new(&straight).join("metrics.csv")).expect("csv");
    assert!(csv.starts_with("env_steps,episodes,wall_s,eval_score"));
    // Starting a new run over an existing one is refused with one line.
    let (ok, _, err) = onedemo(&["rl", "--env", "pendulum", "--out", &straight]);
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
}
