//! docs/reliability.md's promises that concern experiments (item 1; the
//! run-level items are in `onedemo-train`'s tests/reliability.rs).

use onedemo_lab::experiment::run_experiment;
use onedemo_train::config::TrainConfig;
use onedemo_train::run::Run;

#[path = "../../onedemo-train/tests/common/mod.rs"]
mod common;
use common::tiny;

fn quiet(_: u64, _: &Run, _: bool) {}

/// Item 1: an experiment directory holding other settings is refused,
/// naming the keys; more iterations of the same settings are a resume.
#[test]
fn an_experiment_refuses_seed_directories_of_other_settings() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("exp");
    let mut config = tiny(0);
    config.iterations = 1;
    config.eval_every = 1;
    run_experiment(&config, &[0, 1], &out, 2, &quiet).expect("first");
    let chase = TrainConfig {
        env: "point-chase".into(),
        ..config.clone()
    };
    let e = run_experiment(&chase, &[0, 1], &out, 2, &quiet).expect_err("other env");
    let m = e.to_string();
    assert!(m.contains("other settings") && m.contains("env"), "{m}");
    let mut gamma = config.clone();
    gamma.sac.gamma = 0.9;
    let m = run_experiment(&gamma, &[0, 1], &out, 2, &quiet)
        .expect_err("other gamma")
        .to_string();
    assert!(m.contains("sac.gamma") && !m.contains("env,"), "{m}");
    // The results were not overwritten with the wrong experiment's label.
    let md = std::fs::read_to_string(out.join("results.md")).expect("results");
    assert!(
        md.contains("point-multi-goal") && !md.contains("point-chase"),
        "{md}"
    );
    // Growing the iterations is a resume.
    let mut longer = config.clone();
    longer.iterations = 2;
    let r = run_experiment(&longer, &[0, 1], &out, 2, &quiet).expect("longer");
    assert!(
        r.seeds
            .iter()
            .all(|s| s.records.last().is_some_and(|x| x.iteration == 2))
    );
}
