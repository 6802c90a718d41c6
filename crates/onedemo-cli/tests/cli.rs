//! The `onedemo` binary end to end: output, files, and one-line errors.

mod common;
use common::{TINY, onedemo};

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
    // An existing set (here: of another env) is not overwritten without --force.
    let o = out.to_str().expect("utf8");
    let again = ["demo", "--env", "point-chase", "--n", "1", "--out", o];
    let (ok, _, err) = onedemo(&again);
    assert!(
        !ok && err.contains("not empty") && err.contains("--force"),
        "{err}"
    );
    let cylinder = std::fs::read_to_string(out.join("demo_000.json")).expect("kept");
    assert!(cylinder.contains("\"cylinder\""));
    let (ok, _, err) = onedemo(&[&again[..], &["--force"]].concat());
    assert!(ok, "{err}");
}

#[test]
fn errors_are_one_line_with_a_failing_status() {
    for args in [
        &["rollout", "--env", "no-such-env"][..],
        &["rollout", "--env", "hopper"][..],
        &["rollout", "--env", "pendulum", "--backend", "rapier"][..],
        &["demo", "--env", "cylinder", "--n", "0", "--out", "/tmp/x"][..],
        &[
            "rl",
            "--env",
            "pendulum",
            "--steps",
            "0",
            "--out",
            "/tmp/onedemo-rl-0",
        ][..],
        &[
            "experiment",
            "--threads",
            "0",
            "--out",
            "/tmp/onedemo-exp-0",
        ][..],
        &["train", "--set", "sac.tau=5"][..],
        &[
            "rollout",
            "--env",
            "pendulum",
            "--seed",
            "18446744073709551615",
            "--episodes",
            "2",
        ][..],
    ] {
        let (ok, _, err) = onedemo(args);
        assert!(!ok, "{args:?} succeeded");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // A cause is printed once, not again after its parent's text.
    let (ok, _, err) = onedemo(&["train", "--config", "/nonexistent/config.toml"]);
    assert!(!ok && err.matches("No such file").count() == 1, "{err}");
    // clap's own usage error (a line of help follows it).
    let (ok, _, err) = onedemo(&["train", "--seed", "18446744073709551615"]);
    assert!(
        !ok && err.contains("--seed") && !err.contains("--set"),
        "{err}"
    );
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

#[test]
fn train_writes_a_run_directory_resumes_and_evaluates() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("run");
    let d = dir.to_str().expect("utf-8");
    let mut args = vec!["train", "--iterations", "1", "--out", d];
    args.extend(TINY);
    let (ok, out, err) = onedemo(&args);
    assert!(ok, "{err}");
    assert!(
        out.contains("| One-Demo |") && out.contains("| BC (1 demo) |"),
        "{out}"
    );
    for f in [
        "config.toml",
        "metrics.jsonl",
        "metrics.csv",
        "curve.png",
        "curve.svg",
        "summary.md",
        "checkpoint/state.json",
    ] {
        assert!(dir.join(f).exists(), "missing {f}");
    }
    let (ok, _, err) = onedemo(&["train", "--resume", d, "--iterations", "2"]);
    assert!(ok, "{err}");
    let metrics = std::fs::read_to_string(dir.join("metrics.jsonl")).expect("metrics");
    assert_eq!(metrics.lines().count(), 2);
    // Several demos per episode: point-multi-goal has ≥ 2 demos per goal.
    let (ok, out, err) = onedemo(&["eval", "--run", d, "--demos", "2", "--combine", "action"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("2 demo(s) per episode") && out.contains("| One-Demo |"),
        "{out}"
    );
    // No best checkpoint without keep_best: refused in one line naming the key.
    let (ok, _, err) = onedemo(&["eval", "--run", d, "--best"]);
    assert!(
        !ok && err.trim().lines().count() == 1 && err.contains("keep_best"),
        "{err}"
    );
    let (ok, _, err) = onedemo(&["eval", "--run", d, "--demos", "9"]);
    assert!(
        !ok && err.lines().count() == 1 && err.contains("share demo"),
        "{err}"
    );
    // Another demo set (the held-out one: 20 demos, other reset seeds).
    let heldout = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/demos/heldout/point-multi-goal"
    );
    let (ok, out, err) = onedemo(&["eval", "--run", d, "--demo-dir", heldout]);
    assert!(ok, "{err}");
    assert_eq!(out.matches("  demo ").count(), 20, "{out}");
    assert!(out.contains("seed 1009019"), "{out}");
    let (ok, _, err) = onedemo(&["eval", "--run", d, "--demo-dir", "/nonexistent/demos"]);
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
    imitate_a_committed_and_a_recorded_demo(d, tmp.path());
    film_an_imitation(d, tmp.path());
    // The same directory again is refused.
    let (ok, _, err) = onedemo(&args);
    assert!(!ok && err.contains("already holds a run"), "{err}");
}

/// `onedemo imitate` on the run `run`: a committed demo, a demo the user
/// recorded, a directory of one task, and the errors.
fn imitate_a_committed_and_a_recorded_demo(run: &str, tmp: &std::path::Path) {
    let committed = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/demos/point-multi-goal/demo_002.json"
    );
    let out = tmp.join("imitation");
    let o = out.to_str().expect("utf-8");
    let (ok, stdout, err) = onedemo(&[
        "imitate",
        "--run",
        run,
        "--demo",
        committed,
        "--episodes",
        "2",
        "--seed",
        "7",
        "--out",
        o,
    ]);
    assert!(ok, "{err}");
    assert!(stdout.contains("episode seed 8: final_reward"), "{stdout}");
    assert!(stdout.contains("mean final_reward"), "{stdout}");
    for f in ["demo_000.json", "demo_001.json", "paths.svg", "paths.png"] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    // The rollouts are demonstrations of the same task: imitate them too.
    let (ok, stdout, err) = onedemo(&["imitate", "--run", run, "--demo", o, "--episodes", "1"]);
    assert!(
        ok && stdout.contains("2 demonstration(s) of task Goal { index: 2 }"),
        "{stdout}{err}"
    );
    // A demo the user recorded.
    let mine = tmp.join("mine");
    let m = mine.to_str().expect("utf-8");
    let (ok, _, err) = onedemo(&[
        "demo",
        "--env",
        "point-multi-goal",
        "--n",
        "1",
        "--seed-base",
        "4242",
        "--out",
        m,
    ]);
    assert!(ok, "{err}");
    let file = mine.join("demo_000.json");
    let (ok, stdout, err) = onedemo(&[
        "imitate",
        "--run",
        run,
        "--demo",
        file.to_str().expect("utf-8"),
        "--episodes",
        "1",
    ]);
    assert!(
        ok && stdout.contains("imitation: mean final_reward"),
        "{stdout}{err}"
    );
    // A demo of another env names both ids; a broken file is one line.
    let chase = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/demos/point-chase/demo_000.json"
    );
    let (ok, _, err) = onedemo(&["imitate", "--run", run, "--demo", chase]);
    assert!(
        !ok && err.trim().lines().count() == 1
            && err.contains("point-chase")
            && err.contains("point-multi-goal"),
        "{err}"
    );
    let broken = tmp.join("broken.json");
    std::fs::write(&broken, "{\"meta\": 3}").expect("write");
    let (ok, _, err) = onedemo(&[
        "imitate",
        "--run",
        run,
        "--demo",
        broken.to_str().expect("utf-8"),
    ]);
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
    // Demos of several tasks cannot be combined.
    let all = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/demos/point-multi-goal"
    );
    let (ok, _, err) = onedemo(&["imitate", "--run", run, "--demo", all]);
    assert!(!ok && err.contains("different tasks"), "{err}");
}

/// `onedemo imitate --video --strip` (issue 30): the GIF decodes to one
/// frame per 4 steps of the demo (200 steps → 51 frames), its first frame is
/// `render` at the demo's reset, the strip is written beside it; an MP4 (when
/// ffmpeg is installed) has the same frame count; a bad path fails in one line
/// before anything runs and leaves the run directory untouched.
fn film_an_imitation(run: &str, tmp: &std::path::Path) {
    use onedemo_core::render::{Frame, RenderSpec};
    use onedemo_train::video::{mean_abs_diff, read_gif};
    let committed = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/demos/point-multi-goal/demo_002.json"
    );
    let listing = |dir: &str| -> Vec<(std::path::PathBuf, std::time::SystemTime)> {
        let mut out: Vec<_> = walk(std::path::Path::new(dir))
            .into_iter()
            .map(|p| {
                let m = std::fs::metadata(&p)
                    .and_then(|m| m.modified())
                    .expect("mtime");
                (p, m)
            })
            .collect();
        out.sort();
        out
    };
    let before = listing(run);
    let gif = tmp.join("film.gif");
    let g = gif.to_str().expect("utf-8");
    let (ok, stdout, err) = onedemo(&[
        "imitate",
        "--run",
        run,
        "--demo",
        committed,
        "--episodes",
        "1",
        "--video",
        g,
        "--strip",
        "4",
    ]);
    assert!(ok, "{err}");
    assert!(
        stdout.contains("film.gif") && stdout.contains("film_strip.png"),
        "{stdout}"
    );
    let (frames, delays) = read_gif(&gif).expect("a decodable GIF");
    assert_eq!(frames.len(), 200 / 4 + 1, "one frame per stride of 4 steps");
    assert!(
        delays.iter().all(|d| (d - 0.04).abs() < 1e-9),
        "25 fps: {delays:?}"
    );
    // The first frame's left panel is the demo's reset (below the label).
    let demo = onedemo_core::demo::Demonstration::load(std::path::Path::new(committed), None)
        .expect("demo");
    let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
    env.reset(demo.meta.seed, Some(demo.trajectory.task()))
        .expect("reset");
    let at_reset = env.render(&RenderSpec::new(320, 240)).expect("render");
    let first = &frames[0];
    assert_eq!((first.width, first.height), (2 * 320 + Frame::GUTTER, 240));
    let mut left = Frame::filled(320, 240, [0, 0, 0]);
    for y in 0..240 {
        for x in 0..320 {
            left.put(x, y, first.pixel(x, y));
        }
    }
    let err = mean_abs_diff(&left, &at_reset, 60..240).expect("same size");
    assert!(
        err < 2.0,
        "first frame vs render at reset: mean error {err}"
    );
    let strip = tmp.join("film_strip.png");
    assert!(strip.is_file(), "the strip beside the video");
    // MP4 through ffmpeg where it is installed (CI installs it).
    if onedemo_train::video::ffmpeg_available() {
        let mp4 = tmp.join("film.mp4");
        let (ok, _, err) = onedemo(&[
            "imitate",
            "--run",
            run,
            "--demo",
            committed,
            "--episodes",
            "1",
            "--video",
            mp4.to_str().expect("utf-8"),
        ]);
        assert!(ok, "{err}");
        let probe = std::process::Command::new("ffprobe")
            .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
            .args([
                "-show_entries",
                "stream=nb_read_frames,width,height",
                "-of",
                "csv=p=0",
            ])
            .arg(&mp4)
            .output()
            .expect("ffprobe");
        let text = String::from_utf8_lossy(&probe.stdout);
        assert_eq!(text.trim(), "644,240,51", "ffprobe: {text}");
    }
    // Unwritable or unusable paths: one line, nothing run, nothing written.
    for bad in ["/nonexistent/dir/v.gif", "/proc/version/v.gif"] {
        let (ok, _, err) = onedemo(&["imitate", "--run", run, "--demo", committed, "--video", bad]);
        assert!(!ok && err.trim().lines().count() == 1, "{bad}: {err}");
        assert!(err.contains("cannot write"), "{err}");
    }
    let (ok, _, err) = onedemo(&[
        "imitate", "--run", run, "--demo", committed, "--video", "x.avi",
    ]);
    assert!(!ok && err.contains(".avi"), "{err}");
    assert!(!std::path::Path::new("x.avi").exists());
    let (ok, _, err) = onedemo(&["imitate", "--run", run, "--demo", committed, "--strip", "0"]);
    assert!(!ok && err.contains("--strip 0"), "{err}");
    assert_eq!(listing(run), before, "the run directory is untouched");
}

/// Every file under `dir`.
fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = vec![];
    for e in std::fs::read_dir(dir).expect("read_dir").flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn train_rejects_unknown_config_keys_in_one_line() {
    let (ok, _, err) = onedemo(&[
        "train",
        "--set",
        "sac.learning_rate=1",
        "--out",
        "/nonexistent/x",
    ]);
    assert!(!ok);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("learning_rate"), "{err}");
    let tmp = tempfile::tempdir().expect("tmp");
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "iterations = 3\n[sac]\ngamma = 2.0\n").expect("write");
    let (ok, _, err) = onedemo(&["train", "--config", bad.to_str().expect("utf-8")]);
    assert!(!ok && err.contains("gamma"), "{err}");
}

#[test]
fn experiment_aggregates_seeds_into_a_table() {
    let tmp = tempfile::tempdir().expect("tmp");
    let d = tmp.path().to_str().expect("utf-8");
    let mut args = vec![
        "experiment",
        "--seeds",
        "2",
        "--iterations",
        "1",
        "--out",
        d,
    ];
    args.extend(TINY);
    let (ok, out, err) = onedemo(&args);
    assert!(ok, "{err}");
    assert!(out.contains("| One-Demo |") && out.contains(" ± "), "{out}");
    for f in [
        "results.md",
        "results.json",
        "curves.svg",
        "curves.png",
        "seed-0/metrics.csv",
        "seed-1/metrics.csv",
    ] {
        assert!(tmp.path().join(f).exists(), "missing {f}");
    }
}

/// `experiment --plan` (issue 28: sizing a job array) lists the shard's runs with their
/// plan index and runs nothing; without --plan, --out is required.
#[test]
fn experiment_plan_lists_a_shards_runs_and_runs_nothing() {
    let manifest = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../experiments/examples/small.toml"
    );
    let (ok, out, err) = onedemo(&[
        "experiment",
        "--manifest",
        manifest,
        "--plan",
        "--shard",
        "1/3",
    ]);
    assert!(ok, "{err}");
    let runs: Vec<&str> = out.lines().filter(|l| l.contains(" seed ")).collect();
    assert_eq!(runs.len(), 2, "{out}");
    assert!(
        runs[0]
            .trim_start()
            .starts_with("1  shard   1/3  a/paper/point-multi-goal seed 1"),
        "{out}"
    );
    assert!(
        runs[1]
            .trim_start()
            .starts_with("4  shard   1/3  b/default/point-chase seed 7"),
        "{out}"
    );
    assert!(
        out.contains("2 of 6 runs (2 OneDemo) in shard 1/3"),
        "{out}"
    );
    let (ok, out, _) = onedemo(&["experiment", "--manifest", manifest, "--plan"]);
    assert!(ok && out.contains("6 of 6 runs (5 OneDemo, 1 Rl)"), "{out}");
    let (ok, _, err) = onedemo(&["experiment", "--manifest", manifest]);
    assert!(!ok && err.contains("--out"), "{err}");
}

/// `keep_best = true`: best/ holds the state of the best record, which
/// `eval --best` and `imitate --best` read.
#[test]
fn eval_and_imitate_read_the_best_checkpoint_of_a_keep_best_run() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("run");
    let d = dir.to_str().expect("utf-8");
    let mut args = vec![
        "train",
        "--iterations",
        "3",
        "--out",
        d,
        "--set",
        "keep_best=true",
    ];
    args.extend(TINY);
    let (ok, _, err) = onedemo(&args);
    assert!(ok, "{err}");
    assert!(dir.join("best/state.json").exists());
    let (ok, out, err) = onedemo(&["eval", "--run", d, "--best"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("best checkpoint after") && out.contains("| One-Demo |"),
        "{out}"
    );
    let demo = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/demos/point-multi-goal/demo_000.json"
    );
    let (ok, _, err) = onedemo(&[
        "imitate",
        "--run",
        d,
        "--best",
        "--demo",
        demo,
        "--episodes",
        "1",
    ]);
    assert!(ok, "{err}");
}
