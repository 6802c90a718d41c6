//! `onedemo experiment --manifest` and `onedemo report` as separate
//! processes: three shards report exactly what one unsharded process
//! reports; and the cluster files (SLURM, Kubernetes) are well formed and
//! run what the README says.

use std::path::Path;
use std::process::Command;

fn onedemo(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_onedemo"))
        .args(args)
        .output()
        .expect("run onedemo");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "onedemo {args:?}: {err}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn experiment(manifest: &Path, out: &Path, shard: Option<&str>) {
    let (m, o) = (
        manifest.to_str().expect("utf-8"),
        out.to_str().expect("utf-8"),
    );
    let mut args = vec!["experiment", "--manifest", m, "--smoke", "--out", o];
    if let Some(s) = shard {
        args.extend(["--shard", s]);
    }
    onedemo(&args);
}

#[test]
fn three_shard_processes_report_what_one_process_reports() {
    let tmp = tempfile::tempdir().expect("tmp");
    // Entries `a` (2 settings × 2 seeds) and `b` (One-Demo and the RL line, seed 7).
    let manifest =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/examples/small.toml");
    let whole = tmp.path().join("whole");
    experiment(&manifest, &whole, None);
    let shards: Vec<_> = (0..3)
        .map(|i| tmp.path().join(format!("shard-{i}")))
        .collect();
    for (i, dir) in shards.iter().enumerate() {
        experiment(&manifest, dir, Some(&format!("{i}/3")));
    }
    // Each shard holds only its runs: run k goes to shard k mod 3.
    assert!(shards[0].join("a/paper/point-multi-goal/seed-0").exists());
    assert!(!shards[0].join("a/paper/point-multi-goal/seed-1").exists());
    assert!(shards[2].join("a/cbn/point-multi-goal/seed-0").exists());
    assert!(shards[0].join("a/cbn/point-multi-goal/seed-1").exists());
    assert!(shards[1].join("b/default/point-chase/seed-7").exists());
    assert!(
        shards[2]
            .join("b/rl/point-chase/seed-7/rl_baseline.json")
            .exists()
    );
    let m = manifest.to_str().expect("utf-8");
    let (r1, r2) = (tmp.path().join("r1"), tmp.path().join("r2"));
    onedemo(&[
        "report",
        "--manifest",
        m,
        "--out",
        r1.to_str().expect("utf-8"),
        whole.to_str().expect("utf-8"),
    ]);
    let mut merged = vec![
        "report",
        "--manifest",
        m,
        "--out",
        r2.to_str().expect("utf-8"),
    ];
    merged.extend(shards.iter().map(|p| p.to_str().expect("utf-8")));
    onedemo(&merged);
    let read = |d: &Path| std::fs::read_to_string(d.join("report.md")).expect("report.md");
    assert_eq!(read(&r1), read(&r2));
    assert!(
        read(&r1).starts_with("# Report: 6 runs in 4 cells"),
        "{}",
        read(&r1)
    );
    assert!(r2.join("a/cbn--point-multi-goal.svg").exists());
}

#[test]
fn only_and_only_env_pick_settings_and_envs_of_the_plan() {
    let tmp = tempfile::tempdir().expect("tmp");
    let manifest =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/examples/small.toml");
    let m = manifest.to_str().expect("utf-8");
    let out = tmp.path().join("picked");
    let o = out.to_str().expect("utf-8");
    let text = onedemo(&[
        "experiment",
        "--manifest",
        m,
        "--smoke",
        "--only",
        "a/cbn,b",
        "--only-env",
        "point-chase",
        "--out",
        o,
    ]);
    // a runs on point-multi-goal only: just b's two runs are left.
    assert!(text.contains("2 of 2 runs"), "{text}");
    assert!(out.join("b/default/point-chase/seed-7").exists());
    assert!(out.join("b/rl/point-chase/seed-7").exists());
    assert!(!out.join("a").exists());
    let bad = Command::new(env!("CARGO_BIN_EXE_onedemo"))
        .args(["experiment", "--manifest", m, "--smoke", "--only", "a/cbn"])
        .args(["--only-env", "point-chase", "--out", o])
        .output()
        .expect("run onedemo");
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("--only-env point-chase"),
        "{err}"
    );
}

#[test]
fn a_run_identical_to_a_finished_one_is_copied_not_retrained() {
    let tmp = tempfile::tempdir().expect("tmp");
    let manifest = tmp.path().join("m.toml");
    let entry = |name: &str, overrides: &str| {
        format!(
            "[[entry]]\nname = \"{name}\"\ntitle = \"{name}\"\nenvs = [\"point-multi-goal\"]\n\
             seeds = 1\n[[entry.setting]]\nlabel = \"s\"\npreset = \"paper\"\noverrides = [{overrides}]\n"
        )
    };
    let text = [
        entry("x", ""),
        entry("y", ""),
        entry("z", "'policy.conditioning = \"cbn\"'"),
    ]
    .concat();
    std::fs::write(&manifest, text).expect("manifest");
    let (m, out) = (manifest.to_str().expect("utf-8"), tmp.path().join("out"));
    let o = out.to_str().expect("utf-8");
    let run = |only: &str| {
        onedemo(&[
            "experiment",
            "--manifest",
            m,
            "--smoke",
            "--only",
            only,
            "--out",
            o,
        ])
    };
    assert!(!run("x").contains("copied"));
    let text = run("y,z");
    assert!(
        text.contains("y/s/point-multi-goal seed 0: identical to the finished"),
        "{text}"
    );
    // z differs (cbn): trained, not copied.
    assert!(
        !text.contains("z/s/point-multi-goal seed 0: identical"),
        "{text}"
    );
    let metrics = |e: &str| {
        std::fs::read_to_string(out.join(e).join("s/point-multi-goal/seed-0/metrics.jsonl"))
            .expect("metrics")
    };
    assert_eq!(metrics("x"), metrics("y"));
    assert_ne!(metrics("x"), metrics("z"));
    // Nothing half-copied is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(out.join("y/s/point-multi-goal"))
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("copying"))
        .collect();
    assert!(leftovers.is_empty());
}

fn repo(path: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_slurm_array_script_is_valid_bash_and_runs_one_shard_per_task() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../deploy/slurm/paper.sbatch");
    let check = Command::new("bash")
        .arg("-n")
        .arg(&path)
        .output()
        .expect("bash");
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let text = repo("deploy/slurm/paper.sbatch");
    for needed in [
        "#SBATCH --cpus-per-task=2",
        "--manifest experiments/paper.toml",
        "--shard \"$INDEX/$COUNT\"",
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "onedemo report",
    ] {
        assert!(text.contains(needed), "paper.sbatch lacks {needed}");
    }
}

#[test]
fn the_kubernetes_indexed_job_runs_shard_index_of_completions() {
    let job: serde_yaml::Value =
        serde_yaml::from_str(&repo("deploy/k8s/paper-job.yaml")).expect("valid YAML");
    assert_eq!(job["kind"], "Job");
    assert_eq!(job["apiVersion"], "batch/v1");
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"], "Indexed");
    let n = spec["completions"].as_u64().expect("completions");
    let c = &spec["template"]["spec"]["containers"][0];
    let args = c["args"][0].as_str().expect("args");
    assert!(
        args.contains(&format!("--shard \"${{JOB_COMPLETION_INDEX}}/{n}\"")),
        "{args}"
    );
    assert!(args.contains("--manifest experiments/paper.toml"), "{args}");
    assert_eq!(c["resources"]["requests"]["cpu"], "2");
    let mount = c["volumeMounts"][0]["mountPath"].as_str().expect("mount");
    assert!(args.contains(&format!("--out \"{mount}/shard-")), "{args}");
}
