//! Reliability, second round (issue 29), from the command line: the cases
//! the CLI decides, the signals, and the property test over `--out`
//! directories. The library's cases are in
//! `crates/onedemo-train/tests/hostile.rs`.

use proptest::prelude::*;
use std::io::BufRead as _;
use std::path::Path;
use std::process::{Command, Stdio};

mod common;
use common::{TINY, onedemo};

/// Refused, in one line, naming `want`.
fn refused(args: &[&str], want: &str) -> String {
    let (ok, _, err) = onedemo(args);
    assert!(!ok, "{args:?} succeeded");
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    assert!(
        err.starts_with("error: ") && !err.contains("panicked"),
        "{err}"
    );
    assert!(err.contains(want), "{args:?}: wanted `{want}`: {err}");
    err
}

/// Every file under `dir` (recursively) with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("dir").filter_map(|e| e.ok()) {
            let p = e.path();
            let rel = p.strip_prefix(dir).expect("under").display().to_string();
            if p.is_dir() {
                out.push((rel + "/", vec![]));
                stack.push(p);
            } else {
                out.push((rel, std::fs::read(&p).expect("read")));
            }
        }
    }
    out.sort();
    out
}

/// Case 3: seeds past what a config can hold, and an experiment directory
/// that must not be overwritten with empty tables.
#[test]
fn experiment_seeds_past_the_toml_range_are_refused_and_nothing_is_written() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("exw");
    std::fs::create_dir_all(&out).expect("mkdir");
    std::fs::write(out.join("results.md"), "an earlier experiment's table").expect("write");
    let before = snapshot(&out);
    let o = out.to_str().expect("utf-8");
    for (first, n) in [("18446744073709551615", "1"), ("9223372036854775807", "2")] {
        refused(
            &[
                "experiment",
                "--seeds",
                n,
                "--first-seed",
                first,
                "--out",
                o,
            ],
            "--first-seed",
        );
        assert_eq!(snapshot(&out), before);
    }
}

/// Case 4: `demo --force` replaces the set; it never leaves a mixed one,
/// and it refuses a directory that is not a demo set.
#[test]
fn demo_force_replaces_the_whole_set() {
    let tmp = tempfile::tempdir().expect("tmp");
    let d = tmp.path().join("d");
    let ds = d.to_str().expect("utf-8");
    let (ok, _, err) = onedemo(&["demo", "--env", "point-chase", "--n", "3", "--out", ds]);
    assert!(ok, "{err}");
    let (ok, _, err) = onedemo(&[
        "demo",
        "--env",
        "point-chase",
        "--n",
        "2",
        "--seed-base",
        "5000",
        "--out",
        ds,
        "--force",
    ]);
    assert!(ok, "{err}");
    let names: Vec<String> = snapshot(&d).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, vec!["demo_000.json", "demo_001.json"]);
    let set = onedemo_core::demo::load_demo_dir(&d, None).expect("a set");
    assert!(set.iter().all(|x| x.meta.seed >= 5000), "a mixed set");
    std::fs::write(d.join("notes.txt"), "mine").expect("write");
    let before = snapshot(&d);
    refused(
        &[
            "demo",
            "--env",
            "point-chase",
            "--n",
            "1",
            "--out",
            ds,
            "--force",
        ],
        "notes.txt",
    );
    assert_eq!(snapshot(&d), before);
}

/// Case 5: `imitate --out` never writes into a non-empty directory without
/// --force, nor over the demonstration it imitates.
#[test]
fn imitate_refuses_a_non_empty_out_and_its_own_demo() {
    let tmp = tempfile::tempdir().expect("tmp");
    let d = tmp.path().join("d");
    let ds = d.to_str().expect("utf-8");
    let (ok, _, err) = onedemo(&["demo", "--env", "point-chase", "--n", "1", "--out", ds]);
    assert!(ok, "{err}");
    let before = snapshot(&d);
    let demo = d.join("demo_000.json");
    let demo = demo.to_str().expect("utf-8");
    refused(
        &["imitate", "--run", "nowhere", "--demo", demo, "--out", ds],
        "not empty",
    );
    refused(
        &[
            "imitate", "--run", "nowhere", "--demo", demo, "--out", ds, "--force",
        ],
        "holds the --demo",
    );
    assert_eq!(snapshot(&d), before);
}

/// Case 13: One-Demo commands on an `onedemo rl` run say what it is.
#[test]
fn eval_and_train_resume_on_an_rl_run_say_it_is_one() {
    let tmp = tempfile::tempdir().expect("tmp");
    let r = tmp.path().join("rl");
    let rs = r.to_str().expect("utf-8");
    let (ok, _, err) = onedemo(&[
        "rl",
        "--env",
        "pendulum",
        "--steps",
        "400",
        "--eval-every",
        "400",
        "--out",
        rs,
    ]);
    assert!(ok, "{err}");
    refused(&["eval", "--run", rs], "onedemo rl --resume");
    refused(&["train", "--resume", rs], "onedemo rl --resume");
    refused(
        &["imitate", "--run", rs, "--demo", rs],
        "onedemo rl --resume",
    );
}

/// Beyond the cases: counts far above any use are refused before any work
/// (they exhausted memory or threads), and a refused config writes nothing.
#[test]
fn absurd_counts_are_refused_and_a_bad_config_writes_nothing() {
    for (args, flag) in [
        (
            &[
                "experiment",
                "--seeds",
                "1000000000000",
                "--out",
                "/tmp/onedemo-x",
            ][..],
            "--seeds",
        ),
        (
            &[
                "experiment",
                "--seeds",
                "3",
                "--threads",
                "100000",
                "--out",
                "/tmp/onedemo-x",
            ][..],
            "--threads",
        ),
        (
            &["rollout", "--env", "pendulum", "--episodes", "100000000000"][..],
            "--episodes",
        ),
        (
            &[
                "demo",
                "--env",
                "pendulum",
                "--n",
                "100000000000",
                "--out",
                "/tmp/onedemo-x",
            ][..],
            "--n",
        ),
    ] {
        refused(args, flag);
    }
    let tmp = tempfile::tempdir().expect("tmp");
    for (i, args) in [
        &[
            "rl",
            "--env",
            "pendulum",
            "--steps",
            "100",
            "--eval-every",
            "0",
        ][..],
        &["train", "--set", "eval.demos=0"][..],
    ]
    .into_iter()
    .enumerate()
    {
        let out = tmp.path().join(format!("o{i}"));
        let mut a = args.to_vec();
        a.extend(["--out", out.to_str().expect("utf-8")]);
        let (ok, _, err) = onedemo(&a);
        assert!(!ok, "{a:?}");
        assert!(!out.exists(), "{a:?} created {}: {err}", out.display());
    }
}

/// Case 16: a report of a directory that does not exist says so.
#[test]
fn report_of_a_missing_directory_says_it_is_missing() {
    refused(
        &["report", "/nonexistent/onedemo-report"],
        "no such directory",
    );
}

/// Case 9 from the command line: the `--set` is named, in one line.
#[test]
fn set_errors_name_the_set() {
    refused(
        &["train", "--set", "sac.batch_size=-1"],
        "--set sac.batch_size=-1",
    );
    refused(&["train", "--set", "sac.lr=0.001\nseed=77"], "one key");
    refused(&["train", "--set", "sac.hidden=65536"], "sac.hidden");
}

/// `onedemo ARGS` running, and the lines of its stdout as they come.
fn spawn(
    args: &[&str],
) -> (
    std::process::Child,
    std::io::Lines<std::io::BufReader<std::process::ChildStdout>>,
) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_onedemo"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let stdout = child.stdout.take().expect("stdout");
    (child, std::io::BufReader::new(stdout).lines())
}

/// `onedemo` with `args`, stopped by `signal` once its first evaluation
/// line is printed; its exit status and stderr.
fn stopped(args: &[&str], signal: &str) -> (Option<i32>, String) {
    let (child, mut lines) = spawn(args);
    // "run directory: …", then a line per evaluation.
    let first = lines.by_ref().map_while(Result::ok).find(|l| {
        l.starts_with("iteration") || l.contains(" steps: ") || l.contains(": iteration ")
    });
    assert!(first.is_some(), "{args:?} printed no evaluation");
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    for _ in lines {}
    let out = child.wait_with_output().expect("wait");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A second signal ends the process at once (the default action), so a
/// stuck run can still be stopped.
#[test]
fn a_second_sigterm_ends_the_process_at_once() {
    use std::os::unix::process::ExitStatusExt as _;
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("run");
    // The default sizes: an iteration takes long enough (about a second)
    // for the second signal to arrive while the first waits for it.
    let args = vec![
        "train",
        "--iterations",
        "200",
        "--set",
        "eval_every=1",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    let (mut child, mut lines) = spawn(&args);
    assert!(
        lines
            .by_ref()
            .map_while(Result::ok)
            .any(|l| l.starts_with("iteration")),
        "no evaluation line"
    );
    // The second 0.2 s after the first (a signal sent while the same one is
    // still pending merges with it): it arrives while the first still
    // waits for the unit to end.
    let pid = child.id();
    let status = Command::new("sh")
        .args([
            "-c",
            &format!("kill -TERM {pid}; sleep 0.2; kill -TERM {pid}"),
        ])
        .status()
        .expect("kill");
    assert!(status.success());
    for _ in lines {}
    let status = child.wait().expect("wait");
    assert_eq!(status.signal(), Some(15), "{status:?}");
}

/// The learned numbers of a metrics file (wall time dropped).
fn learned(path: &Path) -> Vec<serde_json::Value> {
    fn strip(v: &mut serde_json::Value) {
        if let Some(m) = v.as_object_mut() {
            m.retain(|k, _| !k.contains("wall") && !k.contains("time"));
            m.values_mut().for_each(strip);
        }
    }
    std::fs::read_to_string(path)
        .expect("metrics")
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).expect("json");
            strip(&mut v);
            v
        })
        .collect()
}

/// Signals: SIGTERM stops `train` after its iteration with a checkpoint
/// and exit status 143, and the resumed run equals the uninterrupted one;
/// SIGINT stops `rl` with 130 and says how to resume.
#[test]
fn sigterm_and_sigint_checkpoint_and_say_how_to_resume() {
    let tmp = tempfile::tempdir().expect("tmp");
    let run = |name: &str| tmp.path().join(name).to_str().expect("utf-8").to_string();
    let (full, stop) = (run("full"), run("stopped"));
    let mut args: Vec<&str> = vec!["train", "--iterations", "8", "--set", "eval_every=1"];
    args.extend(TINY);
    let mut a = args.clone();
    a.extend(["--out", &full]);
    let (ok, _, err) = onedemo(&a);
    assert!(ok, "{err}");
    let mut a = args.clone();
    a.extend(["--out", &stop]);
    let (code, err) = stopped(&a, "-TERM");
    assert_eq!(code, Some(143), "{err}");
    assert!(err.starts_with("stopped: "), "{err}");
    assert!(
        err.contains(&format!("onedemo train --resume {stop}")),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let (ok, _, err) = onedemo(&["train", "--resume", &stop]);
    assert!(ok, "{err}");
    assert_eq!(
        learned(&Path::new(&full).join("metrics.jsonl")),
        learned(&Path::new(&stop).join("metrics.jsonl")),
        "stopped by SIGTERM and resumed differs from uninterrupted"
    );

    // An experiment: every seed stops after its unit; the same command resumes.
    let ex = run("experiment");
    let mut a: Vec<&str> = vec![
        "experiment",
        "--seeds",
        "2",
        "--threads",
        "1",
        "--iterations",
        "6",
        "--set",
        "eval_every=1",
        "--out",
        &ex,
    ];
    a.extend(TINY);
    let (code, err) = stopped(&a, "-TERM");
    assert_eq!(code, Some(143), "{err}");
    assert!(err.contains("run the same command again"), "{err}");
    assert!(!Path::new(&ex).join("results.json").exists());
    let (ok, _, err) = onedemo(&a);
    assert!(ok, "{err}");
    assert!(Path::new(&ex).join("results.json").exists());

    let rl = run("rl");
    let (code, err) = stopped(
        &[
            "rl",
            "--env",
            "pendulum",
            "--steps",
            "40000",
            "--eval-every",
            "400",
            "--out",
            &rl,
        ],
        "-INT",
    );
    assert_eq!(code, Some(130), "{err}");
    assert!(
        err.contains(&format!("onedemo rl --resume --out {rl}")),
        "{err}"
    );
    let (ok, _, err) = onedemo(&["rl", "--resume", "--out", &rl, "--steps", "4000"]);
    assert!(ok, "{err}");
}

/// What a `--out` directory may be filled with: foreign names, and some of
/// the command's own names with foreign content.
fn entries() -> impl Strategy<Value = Vec<(String, Vec<u8>, bool)>> {
    let name = prop_oneof![
        "[A-Za-z0-9_-]{1,10}(\\.[a-z]{1,4})?",
        prop::sample::select(vec![
            "config.toml",
            "summary.md",
            "metrics.csv",
            "run.json",
            "results.md",
            "results.json",
            "demo_000.json",
            "paths.svg",
            "seed-0",
            "checkpoint",
        ])
        .prop_map(String::from),
    ];
    prop::collection::vec(
        (
            name,
            prop::collection::vec(any::<u8>(), 0..40),
            any::<bool>(),
        ),
        1..4,
    )
}

/// The commands that write into `--out`, each with its quickest settings.
fn commands(out: &str) -> Vec<Vec<String>> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mut train = s(&["train", "--iterations", "1", "--out", out]);
    train.extend(TINY.iter().map(|x| x.to_string()));
    let mut experiment = s(&[
        "experiment",
        "--seeds",
        "1",
        "--iterations",
        "1",
        "--out",
        out,
    ]);
    experiment.extend(TINY.iter().map(|x| x.to_string()));
    vec![
        train,
        s(&["rl", "--env", "pendulum", "--steps", "200", "--out", out]),
        experiment,
        s(&[
            "demo",
            "--env",
            "point-chase",
            "--n",
            "1",
            "--out",
            out,
            "--force",
        ]),
        s(&["demo", "--env", "point-chase", "--n", "1", "--out", out]),
        s(&[
            "imitate",
            "--run",
            "nowhere",
            "--demo",
            "nowhere.json",
            "--out",
            out,
            "--force",
        ]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// A non-empty directory that is not of a command's kind is refused by
    /// train, rl, experiment, demo and imitate before anything is written.
    #[test]
    fn a_foreign_out_directory_is_refused_before_anything_is_written(entries in entries()) {
        let tmp = tempfile::tempdir().expect("tmp");
        let out = tmp.path().join("out");
        std::fs::create_dir_all(&out).expect("mkdir");
        for (name, bytes, is_dir) in &entries {
            let p = out.join(name);
            if p.exists() {
                continue;
            }
            if *is_dir {
                std::fs::create_dir_all(&p).expect("mkdir");
                std::fs::write(p.join("x"), bytes).expect("write");
            } else {
                std::fs::write(&p, bytes).expect("write");
            }
        }
        let before = snapshot(&out);
        for args in commands(out.to_str().expect("utf-8")) {
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let (ok, _, err) = onedemo(&args);
            prop_assert!(!ok, "{args:?} wrote into {before:?}");
            prop_assert_eq!(err.trim().lines().count(), 1, "{:?}: {}", args, err);
            prop_assert!(!err.contains("panicked"), "{}", err);
            prop_assert_eq!(&snapshot(&out), &before, "{:?} changed the directory: {}", args, err);
        }
    }
}
