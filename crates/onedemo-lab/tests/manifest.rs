//! The experiment manifest (issue 12): every entry of experiments/paper.toml
//! runs (tiny), shards partition the plan and report exactly what the
//! unsharded run reports, and bad manifests are one-line errors naming the
//! entry or key.

use onedemo_lab::manifest::{
    CellRuns, Manifest, PlannedRun, RunKind, Shard, collect, report_markdown, run_planned,
    smoke_overrides as tiny,
};
use std::path::{Path, PathBuf};

fn paper() -> Manifest {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/paper.toml");
    Manifest::load(&path).expect("experiments/paper.toml is valid")
}

/// experiments/examples/small.toml: entries `a` (2 settings × 2 seeds on
/// point-multi-goal) and `b` (1 run on point-chase, seed 7).
fn small_text() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/examples/small.toml");
    std::fs::read_to_string(path).expect("experiments/examples/small.toml")
}

#[test]
fn every_entry_of_the_paper_manifest_runs_a_tiny_version() {
    let m = paper();
    let mut skipped = vec![];
    let mut cells = vec![];
    for e in &m.entries {
        // MuJoCo envs exist only in builds with the `mujoco` feature.
        let available: Vec<&String> = e
            .envs
            .iter()
            .filter(|env| onedemo_envs::entry(env).is_ok())
            .collect();
        skipped.extend(e.envs.iter().filter(|v| !available.contains(v)).cloned());
        if available.is_empty() {
            continue;
        }
        let only_available = Manifest {
            entries: vec![onedemo_lab::manifest::Entry {
                envs: available.into_iter().cloned().collect(),
                ..e.clone()
            }],
        };
        let plan = only_available.plan(&[], &tiny()).expect("plan");
        // One seed per (setting, env).
        let first: Vec<PlannedRun> = plan
            .into_iter()
            .filter(|r| r.seed == e.first_seed)
            .collect();
        assert_eq!(
            first.len(),
            e.settings.len() * only_available.entries[0].envs.len()
        );
        cells.extend(first);
    }
    eprintln!("not built here, skipped: {skipped:?}");
    let tmp = tempfile::tempdir().expect("tmp");
    run_planned(&cells, tmp.path(), 2, &|_, _| {}).expect("every entry runs");
    let found = collect(&[tmp.path().to_path_buf()]).expect("collect");
    assert_eq!(found.len(), cells.len());
    for c in &found {
        let score = match &c.runs {
            CellRuns::OneDemo(seeds) => seeds[0].records.last().expect("evaluated").one_demo,
            CellRuns::Rl(results) => results[0].rl.mean,
        };
        assert!(score.is_finite(), "{}/{}/{}", c.entry, c.setting, c.env);
    }
    let text = report_markdown(&found, Some(&m));
    for e in &m.entries {
        if e.envs.iter().any(|v| onedemo_envs::entry(v).is_ok()) {
            assert!(
                text.contains(&e.title),
                "{} missing from the report",
                e.name
            );
        }
    }
}

#[test]
fn shards_partition_the_plan_and_report_what_one_process_reports() {
    let m = Manifest::from_toml(&small_text(), "small").expect("manifest");
    let plan = m.plan(&[], &tiny()).expect("plan");
    // (2 settings × 1 env × 2 seeds) + 2 runs, in manifest order.
    let names: Vec<String> = plan
        .iter()
        .map(|r| format!("{}/{}/{}/{}", r.entry, r.setting, r.env, r.seed))
        .collect();
    assert_eq!(
        names,
        [
            "a/paper/point-multi-goal/0",
            "a/paper/point-multi-goal/1",
            "a/cbn/point-multi-goal/0",
            "a/cbn/point-multi-goal/1",
            "b/default/point-chase/7",
            "b/rl/point-chase/7"
        ]
    );
    assert_eq!(plan[5].kind, RunKind::Rl);
    let shards: Vec<Vec<PlannedRun>> = (0..3)
        .map(|i| Shard { index: i, count: 3 }.select(&plan))
        .collect();
    assert_eq!(shards.iter().map(Vec::len).collect::<Vec<_>>(), [2, 2, 2]);
    let tmp = tempfile::tempdir().expect("tmp");
    let whole = tmp.path().join("whole");
    run_planned(&plan, &whole, 2, &|_, _| {}).expect("unsharded");
    let parts: Vec<PathBuf> = (0..3)
        .map(|i| tmp.path().join(format!("shard-{i}")))
        .collect();
    for (s, dir) in shards.iter().zip(&parts) {
        run_planned(s, dir, 1, &|_, _| {}).expect("shard");
    }
    let one = report_markdown(
        &collect(std::slice::from_ref(&whole)).expect("collect"),
        Some(&m),
    );
    let merged = report_markdown(&collect(&parts).expect("collect"), Some(&m));
    assert_eq!(one, merged);
    assert!(one.contains("| cbn | point-multi-goal | 0, 1 |"), "{one}");
    // The RL line: its own column, nothing in One-Demo's, no criterion.
    assert!(
        one.contains(" hindsight π(s, g) | RL (true reward) | criterion |"),
        "{one}"
    );
    assert!(
        one.contains("| rl | point-chase | 7 | 400 | — | — | — | — | "),
        "{one}"
    );
    assert!(
        one.lines()
            .any(|l| l.starts_with("| rl |") && l.ends_with(" | — |"))
    );
    // A directory of one kind is never trained as the other.
    for (k, kind, why) in [
        (5, RunKind::OneDemo, "holds an RL baseline run"),
        (4, RunKind::Rl, "holds a One-Demo run"),
    ] {
        let wrong = PlannedRun {
            kind,
            ..plan[k].clone()
        };
        let e = run_planned(&[wrong], &whole, 1, &|_, _| {}).expect_err("other kind");
        assert!(e.to_string().contains(why), "{e}");
    }
    // Running again resumes (re-reads) and changes nothing.
    run_planned(&plan, &whole, 2, &|_, _| {}).expect("re-run");
    assert_eq!(
        one,
        report_markdown(
            &collect(std::slice::from_ref(&whole)).expect("collect"),
            Some(&m)
        )
    );
    // A run reported twice (overlapping directories) is refused.
    let e = collect(&[whole.clone(), parts[0].clone()]).expect_err("duplicate");
    assert!(e.to_string().contains("report each run once"), "{e}");
    // A run directory holding another run is refused before any training.
    let other = m
        .plan(&[], &[tiny(), vec!["sac.gamma=0.9".into()]].concat())
        .expect("plan");
    let e = run_planned(&other, &whole, 1, &|_, _| {}).expect_err("other settings");
    assert!(e.to_string().contains("sac.gamma"), "{e}");
}

#[test]
fn bad_manifests_are_one_line_errors_naming_the_entry_or_key() {
    let cases: &[(&str, &str)] = &[
        ("", "entry"),
        ("entry = []", "no [[entry]]"),
        (
            "[[entry]]\nname = \"x\"\ntitle = \"X\"\nenvs = [\"point-chase\"]\ncolor = 1\n[[entry.setting]]\nlabel = \"s\"\n",
            "color",
        ),
        (
            "[[entry]]\nname = \"x\"\ntitle = \"X\"\nenvs = [\"point-chase\"]\n",
            "setting",
        ),
        (
            "[[entry]]\nname = \"x/y\"\ntitle = \"X\"\nenvs = [\"point-chase\"]\n[[entry.setting]]\nlabel = \"s\"\n",
            "entry `x/y`",
        ),
        (
            "[[entry]]\nname = \"x\"\ntitle = \"X\"\nenvs = []\n[[entry.setting]]\nlabel = \"s\"\n",
            "envs is empty",
        ),
        (
            "[[entry]]\nname = \"x\"\ntitle = \"X\"\nenvs = [\"point-chase\"]\nseeds = 0\n[[entry.setting]]\nlabel = \"s\"\n",
            "seeds",
        ),
        (
            "[[entry]]\nname = \"x\"\ntitle = \"X\"\nenvs = [\"point-chase\"]\n[[entry.setting]]\nlabel = \"s\"\n[[entry.setting]]\nlabel = \"s\"\n",
            "appears twice",
        ),
        (
            "[[entry]]\nname = \"x\"\ntitle = \"X\"\nenvs = [\"point-chase\"]\n[[entry.setting]]\nlabel = \"s\"\npreset = \"best\"\n",
            "best",
        ),
        (
            "[[entry]]\nname = \"x\"\ntitle = \"X\"\nenvs = [\"point-chase\"]\n[[entry.setting]]\nlabel = \"s\"\nkind = \"ppo\"\n",
            "ppo",
        ),
    ];
    for (text, key) in cases {
        let e = Manifest::from_toml(text, "m.toml")
            .expect_err(key)
            .to_string();
        assert!(e.contains(key), "{key}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    // Errors found while planning name the entry, the setting and the key.
    let bad_key = small_text().replace("policy.conditioning = \\\"cbn\\\"", "policy.colour = 2");
    let bad_key = bad_key.replace("'policy.conditioning = \"cbn\"'", "'policy.colour = 2'");
    let m = Manifest::from_toml(&bad_key, "m.toml").expect("parses");
    let e = m.plan(&[], &[]).expect_err("unknown key").to_string();
    assert!(
        e.contains("entry `a`") && e.contains("cbn") && e.contains("colour"),
        "{e}"
    );
    let unknown_env = small_text().replace("point-chase", "no-such-env");
    let e = Manifest::from_toml(&unknown_env, "m.toml")
        .expect("parses")
        .plan(&[], &[])
        .expect_err("env")
        .to_string();
    assert!(e.contains("entry `b`") && e.contains("no-such-env"), "{e}");
    let m = Manifest::from_toml(&small_text(), "m.toml").expect("manifest");
    let e = m.plan(&["c".into()], &[]).expect_err("only").to_string();
    assert!(e.contains("no entry `c`") && e.contains("a, b"), "{e}");
    let e = m
        .plan(&["a/nope".into()], &[])
        .expect_err("setting")
        .to_string();
    assert!(e.contains("no entry `a/nope`") && e.contains("a/"), "{e}");
    // `entry/setting` picks one setting; a bare name still picks a whole entry.
    let one = m.plan(&["a/cbn".into()], &[]).expect("one setting");
    assert!(!one.is_empty() && one.iter().all(|r| r.entry == "a" && r.setting == "cbn"));
    let whole = m.plan(&["a".into()], &[]).expect("entry");
    assert!(whole.iter().any(|r| r.setting == "paper") && whole.len() > one.len());
    let mixed = m.plan(&["a/cbn".into(), "b".into()], &[]).expect("mixed");
    assert_eq!(
        mixed.len(),
        one.len() + m.plan(&["b".into()], &[]).expect("b").len()
    );
    for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
    assert_eq!(
        "2/5".parse::<Shard>().expect("shard"),
        Shard { index: 2, count: 5 }
    );
}

/// A run that has not reached its iterations (still training, or stopped)
/// is not reported as a result.
#[test]
fn the_report_leaves_out_runs_that_have_not_finished() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().to_path_buf();
    let m = Manifest::from_toml(&small_text(), "small").expect("manifest");
    let plan = m.plan(&["b/default".into()], &tiny()).expect("plan");
    run_planned(&plan, &out, 1, &|_, _| {}).expect("run");
    assert_eq!(
        collect(std::slice::from_ref(&out)).expect("collect").len(),
        1
    );
    // The same run, now asked for one more iteration than it has done.
    let dir = plan[0].dir(&out);
    let mut run = onedemo_train::run::Run::load(&dir.checkpoint()).expect("load");
    let done = run.iterations_done();
    run.set_iterations(done + 1).expect("extend");
    run.save(&dir.checkpoint()).expect("save");
    assert!(
        collect(std::slice::from_ref(&out))
            .expect("collect")
            .is_empty()
    );
}

/// A setting that differs only in `eval.demos` is the same training,
/// measured again: copying a finished run and re-scoring it gives exactly
/// the final evaluation (and references, BC (n demos) among them) of
/// training with that setting from scratch; the curve before it is the
/// source's.
#[test]
fn a_run_differing_only_in_eval_demos_is_rescored_and_equals_training_it() {
    let text = "[[entry]]\nname = \"one\"\ntitle = \"one\"\nenvs = [\"point-multi-goal\"]\nseeds = 1\n\
                [[entry.setting]]\nlabel = \"s\"\n\
                [[entry]]\nname = \"two\"\ntitle = \"two\"\nenvs = [\"point-multi-goal\"]\nseeds = 1\n\
                [[entry.setting]]\nlabel = \"s\"\noverrides = [\"eval.demos = 2\", 'eval.combine = \"action\"']\n";
    let m = Manifest::from_toml(text, "test").expect("manifest");
    let mut extra = tiny();
    extra.push("eval_every = 1".into());
    let one = m.plan(&["one".into()], &extra).expect("plan");
    let two = m.plan(&["two".into()], &extra).expect("plan");
    let (reused_out, direct_out) = (
        tempfile::tempdir().expect("tmp"),
        tempfile::tempdir().expect("tmp"),
    );
    run_planned(&one, reused_out.path(), 1, &|_, _| {}).expect("train one");
    let every: Vec<PlannedRun> = one.iter().chain(&two).cloned().collect();
    let reused =
        onedemo_lab::manifest::reuse_finished(&two, &every, reused_out.path()).expect("reuse");
    assert_eq!(reused.len(), 1);
    assert!(reused[0].rescored);
    run_planned(&two, direct_out.path(), 1, &|_, _| {}).expect("train two directly");

    let cell = |dir: &Path, entry: &str| {
        collect(&[dir.to_path_buf()])
            .expect("collect")
            .into_iter()
            .find(|c| c.entry == entry)
            .expect("cell")
    };
    let (rescored, direct, source) = (
        cell(reused_out.path(), "two"),
        cell(direct_out.path(), "two"),
        cell(reused_out.path(), "one"),
    );
    assert_eq!(rescored.config, direct.config);
    let (r, d, s) = (
        &rescored.one_demo_seeds()[0],
        &direct.one_demo_seeds()[0],
        &source.one_demo_seeds()[0],
    );
    assert_eq!(r.references, d.references);
    let pooled = r.references.bc_pooled.as_ref().expect("BC (2 demos)");
    assert_eq!(pooled.demos, 2);
    assert!(s.references.bc_pooled.is_none());
    let (rl, dl) = (
        r.records.last().expect("rec"),
        d.records.last().expect("rec"),
    );
    assert_eq!(rl.one_demo, dl.one_demo);
    assert_eq!(rl.per_demo, dl.per_demo);
    assert_eq!(rl.no_encoder, dl.no_encoder);
    assert_eq!(rl.hindsight, dl.hindsight);
    // The curve's earlier points are the source's evaluation.
    let n = r.records.len();
    assert!(n >= 2);
    assert_eq!(r.records[..n - 1], s.records[..n - 1]);
    // The report gets a BC (n demos) column for the entry that has it.
    let table = report_markdown(std::slice::from_ref(&rescored), None);
    assert!(
        table.contains("BC (n demos)") && table.contains("(n = 2)"),
        "{table}"
    );
    assert!(!report_markdown(&[source], None).contains("BC (n demos)"));
}
