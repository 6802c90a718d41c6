//! Nothing silently wrong, nothing lost (issue 15): each test here failed
//! before its fix.

use onedemo_core::demo::{Demonstration, demo_file_name, load_demo_dir};
use onedemo_train::config::{TrainConfig, default_demo_dir};
use onedemo_train::lock::RunLock;
use onedemo_train::run::{Run, RunError};
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::{Start, train};
use std::path::Path;

mod common;
use common::{learned, tiny, train_fresh};

fn resume(dir: &Path, total: u64) -> Result<Run, RunError> {
    train(
        &RunDir::new(dir),
        Start::Resume { total: Some(total) },
        &mut |_: &Run, _| {},
    )
}

/// Item 2: every intermediate state of a checkpoint swap resumes to the
/// uninterrupted result, and nothing deletes the last good checkpoint.
#[test]
fn every_state_of_an_interrupted_checkpoint_swap_resumes_exactly() {
    let tmp = tempfile::tempdir().expect("tmp");
    let reference = train_fresh(tiny(3), &tmp.path().join("ref"));
    let want: Vec<_> = reference.records().iter().map(learned).collect();
    type Break = fn(&Path);
    let states: [(&str, Break); 4] = [
        // Stopped while writing the new one: a partial directory beside it.
        ("partial beside", |d| {
            std::fs::create_dir_all(d.join(".checkpoint.partial/sac")).expect("partial");
            std::fs::write(d.join(".checkpoint.partial/state.json"), "{trunc").expect("w");
        }),
        // Stopped between the two renames: only `.old` (and the new, complete
        // but unconfirmed, partial).
        ("between renames", |d| {
            std::fs::rename(d.join("checkpoint"), d.join(".checkpoint.old")).expect("mv");
            copy_dir(&d.join(".checkpoint.old"), &d.join(".checkpoint.partial"));
        }),
        // Stopped before dropping `.old`.
        ("old beside", |d| {
            copy_dir(&d.join("checkpoint"), &d.join(".checkpoint.old"))
        }),
        ("untouched", |_| {}),
    ];
    for (name, break_it) in states {
        let dir = tmp.path().join(name.replace(' ', "-"));
        let mut c = tiny(3);
        c.iterations = 2;
        train_fresh(c, &dir);
        break_it(&dir);
        // A fresh run into it is refused, whatever state the swap is in.
        let fresh = train(
            &RunDir::new(&dir),
            Start::Fresh(Box::new(tiny(3))),
            &mut |_: &Run, _| {},
        );
        assert!(
            fresh.is_err(),
            "{name}: a fresh run replaced the checkpoint"
        );
        let got = resume(&dir, 4).unwrap_or_else(|e| panic!("{name}: {e}"));
        let got: Vec<_> = got.records().iter().map(learned).collect();
        assert_eq!(got, want, "{name}: resumed differs from uninterrupted");
        assert!(dir.join("checkpoint/state.json").is_file(), "{name}");
        assert!(
            !dir.join(".checkpoint.old").exists(),
            "{name}: .old left behind"
        );
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read") {
        let p = e.expect("entry").path();
        let target = to.join(p.file_name().expect("name"));
        if p.is_dir() {
            copy_dir(&p, &target);
        } else {
            std::fs::copy(&p, &target).expect("copy");
        }
    }
}

/// Item 4: a flipped byte in any weight file is a typed error naming it.
#[test]
fn corrupted_checkpoint_files_are_typed_errors_naming_the_file() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("run");
    let mut c = tiny(1);
    c.iterations = 2;
    train_fresh(c, &dir);
    for file in ["policy.bpk", "sac/critic.bpk", "buffer.json"] {
        let path = dir.join("checkpoint").join(file);
        let good = std::fs::read(&path).expect("read");
        let mut bad = good.clone();
        let k = bad.len() / 2;
        for b in &mut bad[k..(k + 100).min(good.len())] {
            *b ^= 0x5a;
        }
        std::fs::write(&path, &bad).expect("corrupt");
        let e = Run::load(&dir.join("checkpoint")).err().expect(file);
        let m = e.to_string();
        assert!(m.contains(file) && m.contains("corrupt"), "{file}: {m}");
        assert!(
            resume(&dir, 4).is_err(),
            "{file}: resumed from a corrupt checkpoint"
        );
        std::fs::write(&path, &good).expect("restore");
    }
    assert!(Run::load(&dir.join("checkpoint")).is_ok());
}

/// Item 5: a second process (here: a held lock) cannot train into a run
/// directory in use.
#[test]
fn a_run_directory_in_use_is_refused() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("run");
    let held = RunLock::acquire(&dir).expect("lock");
    let e = train(
        &RunDir::new(&dir),
        Start::Fresh(Box::new(tiny(1))),
        &mut |_: &Run, _| {},
    )
    .err()
    .expect("locked");
    assert!(matches!(e, RunError::Locked { .. }), "{e}");
    assert!(
        e.to_string().contains(&std::process::id().to_string()),
        "{e}"
    );
    drop(held);
}

/// A fresh start that fails in the run's construction (here its demo set)
/// leaves no directory it made, and nothing in one that was there: the retry
/// starts as if it were the first try.
#[test]
fn a_start_that_fails_leaves_the_directory_as_it_was() {
    let tmp = tempfile::tempdir().expect("tmp");
    let mut bad = tiny(1);
    bad.demos = Some("/nonexistent/demos".into());
    let start = |dir: &Path, c: &TrainConfig| {
        train(
            &RunDir::new(dir),
            Start::Fresh(Box::new(c.clone())),
            &mut |_: &Run, _| {},
        )
    };
    let new = tmp.path().join("new");
    assert!(start(&new, &bad).is_err());
    assert!(!new.exists(), "the directory the failed start made is gone");
    let there = tmp.path().join("there");
    std::fs::create_dir(&there).expect("mkdir");
    assert!(start(&there, &bad).is_err());
    let left: Vec<_> = std::fs::read_dir(&there)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .filter(|n| n != onedemo_train::lock::LOCK_FILE)
        .collect();
    assert!(left.is_empty(), "written by a failed start: {left:?}");
    let run = start(&there, &tiny(1)).expect("the retry starts");
    assert!(run.finished());
}

/// Item 7: resume checks its inputs — the demo set it started with, and a
/// total that does not undo work done.
#[test]
fn resume_refuses_a_changed_demo_set_and_fewer_iterations_than_done() {
    let tmp = tempfile::tempdir().expect("tmp");
    let demos = tmp.path().join("demos");
    let spec = onedemo_envs::entry("point-multi-goal").expect("env").spec;
    let set = load_demo_dir(&default_demo_dir("point-multi-goal"), Some(&spec)).expect("demos");
    std::fs::create_dir_all(&demos).expect("mkdir");
    for (i, d) in set.iter().enumerate() {
        d.save(&demos.join(demo_file_name(i))).expect("save");
    }
    let dir = tmp.path().join("run");
    let mut c = tiny(2);
    c.iterations = 2;
    c.demos = Some(demos.clone());
    train_fresh(c, &dir);
    let e = resume(&dir, 1).err().expect("fewer iterations");
    assert!(e.to_string().contains("can only be extended"), "{e}");
    let config = TrainConfig::load(&RunDir::new(&dir).config()).expect("config");
    assert_eq!(
        config.iterations, 2,
        "config.toml rewritten by a refused resume"
    );
    // Regenerate the set with other demos under the same path.
    let other: Vec<Demonstration> = set.iter().rev().cloned().collect();
    for (i, d) in other.iter().enumerate() {
        d.save(&demos.join(demo_file_name(i))).expect("save");
    }
    let e = resume(&dir, 4).err().expect("changed demos");
    assert!(e.to_string().contains("demo set changed"), "{e}");
    // Issue 29, case 12: the demo set is named as one, not as a checkpoint.
    assert!(
        matches!(e, RunError::DemoSetChanged { .. }) && e.to_string().starts_with("demo set "),
        "{e}"
    );
}

/// Item 3: sizes in a file are checked against the data before anything is
/// allocated (was: "memory allocation of 804000000000 bytes failed").
#[test]
fn a_demo_declaring_a_huge_size_is_a_typed_error() {
    let path = default_demo_dir("point-multi-goal").join("demo_000.json");
    let text = std::fs::read_to_string(path).expect("demo");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["obs_dim"] = serde_json::json!(1_000_000_000u64);
    let e = Demonstration::from_json(&v.to_string(), None).expect_err("huge obs_dim");
    assert!(e.to_string().contains("expected 1000000000"), "{e}");
}

/// Item 8: every numeric key is range-checked at config time.
#[test]
fn every_numeric_key_rejects_nan_infinities_zero_negative_and_huge_values() {
    let floats = [
        "sac.lr",
        "sac.gamma",
        "sac.tau",
        "sac.temperature.initial",
        "loop.reward_scale",
        "imitation.lr_policy",
        "imitation.lr_encoder",
        "baselines.bc_lr",
        "goal.bandwidth",
        "latent.var_floor",
    ];
    for key in floats {
        for bad in ["nan", "inf", "-inf", "0.0", "-1.0", "1e300"] {
            // gamma and tau accept some of these; the others must all fail.
            let ok_here = matches!(
                (key, bad),
                ("sac.gamma", "0.0") | ("loop.reward_scale", "1e300")
            ) || (bad == "1e300" && key != "sac.gamma" && key != "sac.tau");
            if ok_here {
                continue;
            }
            let r = TrainConfig::default().with_overrides(&[format!("{key}={bad}")]);
            assert!(r.is_err(), "{key}={bad} accepted");
            assert!(
                r.err().is_some_and(|e| e.to_string().contains(key)),
                "{key}={bad}"
            );
        }
    }
    let counts = [
        "iterations",
        "eval_every",
        "checkpoint_every",
        "loop.trajectories_per_iteration",
        "loop.imitation_steps",
        "loop.imitation_batch",
        "loop.reward_steps",
        "sac.buffer_capacity",
        "sac.layers",
        "sac.hidden",
        "sac.batch_size",
        "sac.updates_per_step",
        "encoder.latent",
        "encoder.hidden",
        "encoder.layers",
        "policy.hidden",
        "policy.layers",
        "baselines.bc_steps",
        "eval.demos",
    ];
    for key in counts {
        for bad in ["0", "-1", "1.5", "nan"] {
            let r = TrainConfig::default().with_overrides(&[format!("{key}={bad}")]);
            assert!(r.is_err(), "{key}={bad} accepted");
        }
    }
    // Huge widths would exhaust memory at the first allocation.
    for key in [
        "sac.hidden",
        "sac.layers",
        "encoder.hidden",
        "encoder.latent",
        "policy.hidden",
    ] {
        let r = TrainConfig::default().with_overrides(&[format!("{key}=1000000000000")]);
        assert!(r.is_err(), "{key} huge accepted");
    }
    // eval.demos beyond the demos sharing a task: refused before training.
    let c = TrainConfig::default()
        .with_overrides(&["eval.demos=9".into()])
        .expect("parses");
    let e = Run::new(c).err().expect("too many demos per episode");
    assert!(e.to_string().contains("share demo"), "{e}");
}

/// Numerics guard: a diverging critic stops the run with a typed error
/// naming the quantity, before anything non-finite is written.
#[test]
fn a_diverging_run_stops_before_writing_non_finite_numbers() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("run");
    let mut c = tiny(1);
    // Rewards of ~1e31: the critic's squared error overflows f32.
    c.algorithm.reward_scale = 1e30;
    c.algorithm.normalisation = onedemo_core::diversity::RewardNormalisation::None;
    let e = train(
        &RunDir::new(&dir),
        Start::Fresh(Box::new(c)),
        &mut |_: &Run, _| {},
    )
    .err()
    .expect("diverges");
    // The driver says whether a checkpoint is kept (issue 29, case 11).
    assert!(
        matches!(&e, RunError::Diverged { source, .. } if matches!(**source, RunError::NonFinite { .. })),
        "{e}"
    );
    assert!(e.to_string().contains("SAC"), "{e}");
    assert!(
        !dir.join("checkpoint").exists(),
        "a diverged state was checkpointed"
    );
    assert!(
        !dir.join("metrics.jsonl").exists(),
        "a diverged state reached the metrics"
    );
}

/// A checkpoint written before the hindsight baseline existed (no
/// hindsight.bpk) resumes exactly for everything else; the baseline is then
/// absent (NaN) rather than a policy trained on part of the run.
#[test]
fn a_checkpoint_from_before_the_hindsight_baseline_resumes_without_it() {
    let tmp = tempfile::tempdir().expect("tmp");
    let mut config = tiny(3);
    config.iterations = 4;
    let full = train_fresh(config.clone(), &tmp.path().join("full"));
    let dir = tmp.path().join("old");
    config.iterations = 2;
    train_fresh(config, &dir);
    // Make the checkpoint look like an older one: no hindsight files, and
    // its manifest not listing them.
    let ckpt = onedemo_core::checkpoint::last_complete(&dir.join("checkpoint")).expect("ckpt");
    for f in ["hindsight.bpk", "hindsight_optim.bpk"] {
        std::fs::remove_file(ckpt.join(f)).expect("remove");
    }
    let manifest = ckpt.join(onedemo_core::checkpoint::MANIFEST);
    let mut sums: std::collections::BTreeMap<String, String> =
        serde_json::from_str(&std::fs::read_to_string(&manifest).expect("read")).expect("json");
    // An older manifest has no entry of its own either.
    sums.retain(|k, _| !k.starts_with("hindsight") && k != onedemo_core::checkpoint::MANIFEST);
    std::fs::write(&manifest, serde_json::to_string(&sums).expect("json")).expect("write");
    let resumed = resume(&dir, 4).expect("an older checkpoint resumes");
    let (a, b) = (full.records(), resumed.records());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!((x.one_demo, x.no_encoder), (y.one_demo, y.no_encoder));
        assert_eq!(x.per_demo, y.per_demo);
    }
    let last = b.last().expect("record");
    assert!(last.hindsight.is_nan() && a.last().expect("record").hindsight.is_finite());
}
