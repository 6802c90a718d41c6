//! The committed demonstration sets, and the errors bad files give.

use onedemo_core::demo::{DemoErrorKind, Demonstration, load_demo_dir};
use onedemo_core::prelude::*;
use onedemo_tests::{assets_dir, mean};

/// Every committed demo set: each env's own (recorded on its default
/// backend) under `assets/demos/<id>/`, and for the point tasks that also
/// run on MuJoCo, the MuJoCo-recorded set under `assets/demos/mujoco/<id>/`.
fn demo_sets() -> Vec<(EnvSpec, std::path::PathBuf)> {
    let mut sets = vec![];
    for e in onedemo_envs::list() {
        sets.push((e.spec.clone(), assets_dir().join("demos").join(&e.spec.id)));
        if e.backends[0] != Backend::Mujoco && e.backends.contains(&Backend::Mujoco) {
            let mut spec = e.spec.clone();
            spec.backend = Backend::Mujoco;
            let dir = assets_dir().join("demos/mujoco").join(&spec.id);
            sets.push((spec, dir));
        }
    }
    sets
}

#[test]
fn every_env_has_ten_valid_expert_demos() {
    for (spec, dir) in demo_sets() {
        let demos = load_demo_dir(&dir, Some(&spec)).unwrap_or_else(|err| panic!("{err}"));
        assert!(
            demos.iter().all(|d| d.meta.backend == spec.backend),
            "{}: recorded on another backend",
            dir.display()
        );
        assert_eq!(demos.len(), 10, "{}", spec.id);
        let mut seeds: Vec<u64> = demos.iter().map(|d| d.meta.seed).collect();
        seeds.dedup();
        assert_eq!(seeds.len(), 10, "{}: demo seeds must be distinct", spec.id);
        // Demo seeds stay clear of the seeds tests and evaluation use (0..1000).
        assert!(seeds.iter().all(|s| *s >= 1000), "{}", spec.id);
        let scores: Vec<f64> = demos.iter().map(|d| d.meta.score).collect();
        let random = match spec.metric {
            Metric::FinalReward => -0.4,
            Metric::Return => -900.0,
        };
        assert!(
            mean(&scores) > random,
            "{}: demo scores {scores:?}",
            spec.id
        );
        if spec.num_tasks > 1 {
            let mut tasks: Vec<Task> = demos.iter().map(|d| d.trajectory.task()).collect();
            tasks.sort_by_key(|t| format!("{t:?}"));
            tasks.dedup();
            assert_eq!(
                tasks.len(),
                spec.num_tasks,
                "{}: every task is demonstrated",
                spec.id
            );
        }
    }
}

#[test]
fn demos_replay_bit_for_bit_from_their_seed_and_task() {
    for (spec, dir) in demo_sets() {
        let demos = load_demo_dir(&dir, Some(&spec)).expect("load");
        let mut env = onedemo_envs::make(&spec.id, Some(spec.backend)).expect("make");
        for d in demos.iter().take(3) {
            let tr = &d.trajectory;
            let first = env.reset(d.meta.seed, Some(tr.task())).expect("reset");
            assert_eq!(first, tr.obs(0), "{}", spec.id);
            for k in 0..tr.len() {
                let s = env.step(tr.action(k)).expect("step");
                assert_eq!(
                    s.obs,
                    tr.obs(k + 1),
                    "{} seed {} step {k}",
                    spec.id,
                    d.meta.seed
                );
                assert_eq!(s.reward, tr.rewards()[k]);
            }
        }
    }
}

fn corrupt(text: &str, what: &str) -> String {
    let tmp = tempfile::tempdir().expect("tempdir");
    let p = tmp.path().join("demo_000.json");
    std::fs::write(&p, text).expect("write");
    let spec = onedemo_envs::entry("point-multi-goal").expect("entry").spec;
    let err = Demonstration::load(&p, Some(&spec)).expect_err(what);
    let msg = err.to_string();
    assert!(
        msg.contains("demo_000.json"),
        "the error names the file: {msg}"
    );
    msg
}

#[test]
fn bad_demo_files_give_clear_errors_naming_the_file() {
    let good = std::fs::read_to_string(assets_dir().join("demos/point-multi-goal/demo_000.json"))
        .expect("read");
    let msg = corrupt(&good[..good.len() * 2 / 3], "truncated");
    assert!(msg.contains("not a valid demonstration file"), "{msg}");

    // A NaN written by a careless exporter ends up as null in JSON.
    let nan = good.replacen("\"rewards\":[", "\"rewards\":[null,", 1);
    let msg = corrupt(&nan, "null reward");
    assert!(msg.contains("not a finite number"), "{msg}");

    let wide = good.replacen("\"obs_dim\":12", "\"obs_dim\":11", 1);
    let msg = corrupt(&wide, "wrong obs size");
    assert!(msg.contains("has 12 values, expected 11"), "{msg}");

    let other = good.replacen(
        "\"env_id\":\"point-multi-goal\"",
        "\"env_id\":\"point-chase\"",
        1,
    );
    let msg = corrupt(&other, "other env");
    assert!(msg.contains("env id"), "{msg}");

    let missing = std::path::Path::new("/nonexistent/demo_000.json");
    assert!(matches!(
        Demonstration::load(missing, None).map_err(|e| e.kind),
        Err(DemoErrorKind::Io(_))
    ));
    let empty = tempfile::tempdir().expect("tempdir");
    assert!(matches!(
        load_demo_dir(empty.path(), None).map_err(|e| e.kind),
        Err(DemoErrorKind::EmptyDir)
    ));
}

#[test]
fn saved_demos_round_trip_exactly() {
    let spec = onedemo_envs::entry("cylinder").expect("entry").spec;
    let demos = load_demo_dir(&assets_dir().join("demos/cylinder"), Some(&spec)).expect("load");
    let tmp = tempfile::tempdir().expect("tempdir");
    let p = tmp.path().join("demo_000.json");
    demos[0].save(&p).expect("save");
    assert_eq!(
        Demonstration::load(&p, Some(&spec)).expect("load"),
        demos[0]
    );
}

/// The point tasks' validation (seeds 5000–5019) and held-out (9000–9019) sets:
/// valid, and no seed shared with each other or with the evaluation set, so a
/// setting chosen on one is never scored on the same episodes.
#[test]
fn validation_and_heldout_sets_are_valid_and_disjoint() {
    for id in ["point-multi-goal", "point-chase"] {
        let spec = onedemo_envs::entry(id).expect("entry").spec;
        let mut all_seeds = vec![];
        for set in ["", "validation/", "heldout/"] {
            let dir = assets_dir().join("demos").join(format!("{set}{id}"));
            let demos = load_demo_dir(&dir, Some(&spec)).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(
                demos.len(),
                if set.is_empty() { 10 } else { 20 },
                "{set}{id}"
            );
            assert!(mean(&demos.iter().map(|d| d.meta.score).collect::<Vec<_>>()) > -0.05);
            all_seeds.extend(demos.iter().map(|d| d.meta.seed));
        }
        let n = all_seeds.len();
        all_seeds.sort_unstable();
        all_seeds.dedup();
        assert_eq!(all_seeds.len(), n, "{id}: a seed is shared between sets");
    }
}
