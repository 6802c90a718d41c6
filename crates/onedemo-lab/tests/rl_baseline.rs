//! The RL baseline line (paper Fig. 3, issue 12): one SAC per task of the
//! demos, scored by the evaluation protocol on One-Demo's episodes and
//! normalised by the same references; resumable and refused where it does
//! not belong.

use onedemo_core::mlp_policy::MlpPolicy;
use onedemo_core::rollout::rollout;
use onedemo_lab::rl_baseline::{RlBaselineResult, run_seed, tasks_of};
use onedemo_train::config::TrainConfig;
use onedemo_train::run::Run;
use onedemo_train::run_dir::RunDir;
use std::path::Path;

#[path = "../../onedemo-train/tests/common/mod.rs"]
mod common;

/// A tiny RL baseline on point-multi-goal: 2 SAC episodes (400 steps) per
/// goal, evaluated every 400 steps.
fn config(extra: &[&str]) -> TrainConfig {
    let mut c = common::tiny(3);
    c.iterations = 1;
    c.eval_every = 1;
    c.with_overrides(&extra.iter().map(|s| s.to_string()).collect::<Vec<_>>())
        .expect("config")
}

fn run(dir: &Path, config: &TrainConfig) -> RlBaselineResult {
    run_seed(config, &RunDir::new(dir), &|_, _, _| {}).expect("RL baseline")
}

/// The outcome without wall times (which no two runs share).
fn learned(r: &RlBaselineResult) -> (String, Vec<Vec<f64>>) {
    (
        serde_json::to_string(&(&r.rl, &r.random, &r.expert, r.steps_per_task)).expect("json"),
        r.tasks
            .iter()
            .map(|t| t.records.iter().map(|x| x.eval_score).collect())
            .collect(),
    )
}

#[test]
fn the_rl_line_trains_one_sac_per_task_and_is_scored_on_one_demos_episodes() {
    let tmp = tempfile::tempdir().expect("tmp");
    let c = config(&[]);
    let r = run(tmp.path(), &c);
    // One-Demo's budget per task by default: 1 iteration × 2 trajectories × T = 200.
    assert_eq!(r.steps_per_task, 400);
    let one_demo = Run::new(c.clone()).expect("a One-Demo run of the same config");
    let demos = &c.demo_source().load(None).expect("demos");
    let tasks = tasks_of(demos);
    assert_eq!(tasks.len(), 4, "point-multi-goal's demos cover its 4 goals");
    assert_eq!(
        r.tasks.iter().map(|t| t.task).collect::<Vec<_>>(),
        tasks,
        "one SAC per task, in the demos' order"
    );
    assert_eq!(r.env_steps(), 4 * 400);
    // The protocol's episodes: each demo's evaluation seed and task, and
    // the same random and expert references as One-Demo's run.
    assert_eq!(r.rl.episodes.len(), demos.len());
    for (e, d) in r.rl.episodes.iter().zip(demos) {
        assert_eq!(e.task, d.trajectory.task());
        assert_eq!(e.seed, d.meta.seed + c.eval.seed_offset);
    }
    assert_eq!(r.random, one_demo.references().random);
    assert_eq!(r.expert, one_demo.references().expert);
    assert!(r.normalised().is_finite());
    // The policy scored is each task's SAC itself: its exported policy
    // reproduces the SAC's own last evaluation (seeds 500…509).
    let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
    for t in &r.tasks {
        let text = std::fs::read_to_string(tmp.path().join(&t.dir).join("policy.json"))
            .expect("policy.json");
        let mut policy: MlpPolicy = serde_json::from_str(&text).expect("policy");
        let scores: Vec<f64> = (500..510)
            .map(|seed| {
                rollout(env.as_mut(), &mut policy, seed, Some(t.task))
                    .expect("rollout")
                    .trajectory
                    .score(env.spec().metric)
            })
            .collect();
        let mean = scores.iter().sum::<f64>() / scores.len() as f64;
        let last = t.records.last().expect("evaluated").eval_score;
        assert!((mean - last).abs() < 1e-4, "{:?}: {mean} vs {last}", t.task);
    }
    // The tasks' SACs are independent streams: no two curves coincide.
    for (i, a) in r.tasks.iter().enumerate() {
        for b in &r.tasks[i + 1..] {
            assert_ne!(a.records[0].eval_score, b.records[0].eval_score);
        }
    }
}

#[test]
fn the_rl_line_rereads_resumes_and_extends_exactly() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (short, long) = (config(&[]), config(&["baselines.rl_steps = 800"]));
    let fresh = run(&tmp.path().join("fresh"), &long);
    // Finished: read again, not retrained.
    let again = run(&tmp.path().join("fresh"), &long);
    assert_eq!(fresh, again);
    // 400 steps, then extended to 800 in the same directory: the same run.
    let dir = tmp.path().join("extended");
    let first = run(&dir, &short);
    assert_eq!(first.steps_per_task, 400);
    let extended = run(&dir, &long);
    assert_eq!(learned(&extended), learned(&fresh));
    // Interrupted after its tasks, before its result: scored again, the same.
    std::fs::remove_file(dir.join("rl_baseline.json")).expect("rm");
    assert_eq!(learned(&run(&dir, &long)), learned(&fresh));
}

#[test]
fn an_rl_directory_holding_another_run_is_refused_naming_why() {
    let tmp = tempfile::tempdir().expect("tmp");
    let long = config(&["baselines.rl_steps = 800"]);
    run(tmp.path(), &long);
    let refused = |c: &TrainConfig| {
        run_seed(c, &RunDir::new(tmp.path()), &|_, _, _| {})
            .expect_err("refused")
            .to_string()
    };
    let e = refused(&config(&["baselines.rl_steps = 800", "sac.gamma = 0.9"]));
    assert!(e.contains("sac.gamma"), "{e}");
    let e = refused(&config(&[]));
    assert!(e.contains("only be extended"), "{e}");
    let e = common::tiny(3)
        .with_overrides(&["baselines.rl_steps = 0".into()])
        .expect_err("no steps");
    assert!(e.to_string().contains("baselines.rl_steps"), "{e}");
    // A One-Demo run's directory is not an RL baseline's.
    let one_demo = tmp.path().join("one-demo");
    onedemo_train::training::train(
        &RunDir::new(&one_demo),
        onedemo_train::training::Start::Fresh(Box::new(config(&[]))),
        &mut |_: &Run, _| {},
    )
    .expect("One-Demo run");
    let e = run_seed(&config(&[]), &RunDir::new(&one_demo), &|_, _, _| {})
        .expect_err("One-Demo directory")
        .to_string();
    assert!(e.contains("One-Demo run"), "{e}");
    // And the other way: a plain `onedemo experiment` (no manifest) refuses
    // an RL baseline's directory as a seed's before training anything.
    let exp = tmp.path().join("experiment");
    run(&exp.join("seed-3"), &long);
    let e = onedemo_lab::experiment::run_experiment(&long, &[3], &exp, 1, &|_, _, _| {})
        .expect_err("RL baseline directory")
        .to_string();
    assert!(e.contains("holds an RL baseline run"), "{e}");
    assert!(!exp.join("seed-3/checkpoint").exists(), "nothing trained");
}
