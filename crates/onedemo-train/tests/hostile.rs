//! Reliability, second round (issue 29): each numbered case of the issue
//! that the library decides, as a regression test, and the property test
//! over the whole config tree. The CLI's cases are in
//! `crates/onedemo-cli/tests/hostile.rs`.

use onedemo_train::config::{TrainConfig, config_differences, flat_keys};
use onedemo_train::rl_run::{RlConfig, RlRun};
use onedemo_train::run::{Run, RunError};
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::{Start, train};
use proptest::prelude::*;
use std::path::Path;

mod common;
use common::{tiny, train_fresh};

/// The error of `--set` overrides on the default config, as text.
fn refused(sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match TrainConfig::default().with_overrides(&sets) {
        Ok(_) => panic!("{sets:?} accepted"),
        Err(e) => e.to_string(),
    }
}

fn one_line(m: &str) {
    assert!(!m.contains('\n'), "not one line: {m}");
}

/// Cases 1 and 2: sizes that passed their ranges and then crashed burn or
/// the allocator are config errors naming the key.
#[test]
fn huge_network_sizes_are_config_errors_naming_the_key() {
    let max = i64::MAX.to_string();
    for (sets, key) in [
        (
            vec![
                "explorer=\"icm_sac\"".to_string(),
                format!("icm.hidden={max}"),
            ],
            "icm.hidden",
        ),
        (
            vec!["explorer=\"icm_sac\"".into(), format!("icm.features={max}")],
            "icm.features",
        ),
        (
            vec![
                "imitation.learner=\"gail\"".into(),
                format!("gail.hidden={max}"),
            ],
            "gail.hidden",
        ),
        // In range, but 448 GiB of SAC; 172 GiB of ICM.
        (vec!["sac.hidden=65536".into()], "sac.hidden"),
        (
            vec!["explorer=\"icm_sac\"".into(), "icm.hidden=60000".into()],
            "icm.hidden",
        ),
    ] {
        let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
        let m = refused(&sets);
        one_line(&m);
        assert!(m.contains(key), "{sets:?}: {m}");
    }
    assert!(refused(&["sac.hidden=65536"]).contains("GiB"));
    // `onedemo rl` checks SAC's share the same way.
    let mut rl = RlConfig {
        env: "pendulum".into(),
        ..RlConfig::default()
    };
    rl.sac.hidden = 65536;
    let m = rl.validate().expect_err("448 GiB of SAC").to_string();
    assert!(m.contains("sac.hidden") && m.contains("GiB"), "{m}");
}

/// Case 3: a seed TOML cannot hold is refused (config.toml could not be
/// read back).
#[test]
fn a_seed_toml_cannot_hold_is_refused() {
    let c = TrainConfig {
        seed: i64::MAX as u64 + 1,
        ..TrainConfig::default()
    };
    let m = c.validate().expect_err("2^63").to_string();
    assert!(m.contains("seed"), "{m}");
    let ok = TrainConfig {
        seed: i64::MAX as u64,
        ..TrainConfig::default()
    };
    let back = TrainConfig::from_toml(&ok.to_toml(), "t").expect("2^63 − 1 round-trips");
    assert_eq!(back.seed, i64::MAX as u64);
}

/// Case 7: one `--set` is one key.
#[test]
fn one_set_is_one_key() {
    for set in [
        "sac.lr=0.001\nseed=77",
        "sac.lr=0.001\r\nseed=77",
        "sac.lr=0.001 seed=77",
    ] {
        let m = refused(&[set]);
        one_line(&m);
        assert!(m.contains("one key"), "{set:?}: {m}");
    }
    // A bare word is still a string.
    let c = TrainConfig::default()
        .with_overrides(&["env=point-chase".into()])
        .expect("a word");
    assert_eq!(c.env, "point-chase");
}

/// Case 8: `gail.*` is range-checked while the learner is BC.
#[test]
fn gail_keys_are_checked_whatever_the_learner() {
    for set in [
        "gail.lr=nan",
        "gail.lr=-1.0",
        "gail.lr=inf",
        "gail.lr=0.0",
        "gail.rollouts=0",
        "gail.discriminator_steps=0",
        "gail.replay_rollouts=0",
        "gail.hidden=0",
    ] {
        let m = refused(&[set]);
        assert!(
            m.contains(set.split('=').next().unwrap_or("")),
            "{set}: {m}"
        );
    }
}

/// Case 9: a value of the wrong type names the `--set`, not a line of an
/// internal document; numbers TOML cannot hold say so; no 309-digit numbers.
#[test]
fn set_errors_name_the_key_and_are_short() {
    let m = refused(&["sac.batch_size=-1"]);
    assert!(
        m.contains("--set sac.batch_size=-1") && !m.contains("line"),
        "{m}"
    );
    let m = refused(&["sac.lr=0.001", "sac.batch_size=-1", "eval.demos=2"]);
    assert!(m.contains("sac.batch_size"), "{m}");
    let m = refused(&["sac.batch_size=99999999999999999999"]);
    assert!(m.contains("sac.batch_size") && m.contains("range"), "{m}");
    assert!(!m.contains("invalid type: string"), "{m}");
    for set in [
        "sac.batch_size=1e308",
        "goal.action_cost=1e308",
        "sac.lr=1e308",
    ] {
        let sets = [set];
        if let Err(e) = TrainConfig::default()
            .with_overrides(&sets.iter().map(|s| s.to_string()).collect::<Vec<_>>())
        {
            let m = e.to_string();
            assert!(m.len() < 300, "{set}: {} characters: {m}", m.len());
            assert!(!m.contains("0000000000000000000000000"), "{m}");
        }
    }
}

/// Case 10: a differing key is listed once.
#[test]
fn config_differences_list_each_key_once() {
    let a = TrainConfig::default();
    let b = a
        .with_overrides(&["sac.gamma=0.9".into(), "seed=3".into()])
        .expect("valid");
    assert_eq!(config_differences(&a, &b), vec!["sac.gamma", "seed"]);
}

/// Case 11: a divergence before the first checkpoint does not claim one.
#[test]
fn a_divergence_before_any_checkpoint_says_none_was_written() {
    let tmp = tempfile::tempdir().expect("tmp");
    let mut c = tiny(1);
    c.algorithm.reward_scale = 1e30;
    c.algorithm.normalisation = onedemo_core::diversity::RewardNormalisation::None;
    let e = train(
        &RunDir::new(tmp.path().join("run")),
        Start::Fresh(Box::new(c)),
        &mut |_: &Run, _| {},
    )
    .err()
    .expect("diverges");
    let m = e.to_string();
    assert!(matches!(e, RunError::Diverged { kept: None, .. }), "{m}");
    assert!(m.contains("no checkpoint had been written"), "{m}");
    assert!(!m.contains("is kept"), "{m}");
}

/// Case 12: a relative `demos` path in a file is the file's.
#[test]
fn a_relative_demo_path_resolves_against_the_config_file() {
    let tmp = tempfile::tempdir().expect("tmp");
    let sub = tmp.path().join("sub");
    std::fs::create_dir_all(&sub).expect("mkdir");
    let file = sub.join("c.toml");
    std::fs::write(&file, "demos = \"my-demos\"\n").expect("write");
    let c = TrainConfig::load(&file).expect("loads");
    let want = std::path::absolute(sub.join("my-demos")).expect("absolute");
    assert_eq!(c.demos.as_deref(), Some(want.as_path()));
}

/// Case 14: TOML errors are one line, with line and column, and the origin
/// once.
#[test]
fn toml_errors_are_one_line_with_line_and_column() {
    let e = TrainConfig::from_toml("seed = 1\n[sac]\ngamma = \n", "c.toml")
        .expect_err("no value")
        .to_string();
    one_line(&e);
    assert!(e.contains("line 3") && e.contains("column"), "{e}");
    assert_eq!(e.matches("c.toml").count(), 1, "{e}");
    let m = refused(&["sac.gamma=\"x\""]);
    assert!(!m.contains("resolved config"), "{m}");
}

/// Cases 6 and 15: a checkpoint written with a manifest is refused
/// without it, and a corrupt manifest is named as such.
#[test]
fn a_missing_or_corrupt_manifest_is_refused() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("run");
    let mut c = tiny(1);
    c.iterations = 2;
    train_fresh(c, &dir);
    let ckpt = dir.join("checkpoint");
    let manifest = ckpt.join(onedemo_core::checkpoint::MANIFEST);
    let good = std::fs::read_to_string(&manifest).expect("read");
    // A flipped byte in a file name of the manifest (still valid JSON).
    let renamed = good.replacen("policy.bpk", "policy.bpj", 1);
    assert_ne!(renamed, good);
    std::fs::write(&manifest, &renamed).expect("write");
    let m = Run::load(&ckpt).err().expect("renamed entry").to_string();
    assert!(m.contains("MANIFEST.json is corrupt"), "{m}");
    std::fs::write(&manifest, "{not json").expect("write");
    let m = Run::load(&ckpt).err().expect("garbage").to_string();
    assert!(m.contains("MANIFEST.json is corrupt"), "{m}");
    // Deleted, and a weight file flipped: refused, not loaded unchecked.
    std::fs::remove_file(&manifest).expect("remove");
    let policy = ckpt.join("policy.bpk");
    let mut bytes = std::fs::read(&policy).expect("read");
    let k = bytes.len() / 2;
    bytes[k] ^= 0x5a;
    std::fs::write(&policy, &bytes).expect("write");
    let m = Run::load(&ckpt).err().expect("no manifest").to_string();
    assert!(m.contains("MANIFEST.json") && m.contains("missing"), "{m}");
}

/// Case 13: a One-Demo command on an `onedemo rl` run (and back) says so.
#[test]
fn an_rl_run_is_named_as_one() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = RunDir::new(tmp.path().join("rl"));
    let config = RlConfig {
        env: "pendulum".into(),
        steps: 400,
        eval_every: 400,
        eval_episodes: 1,
        ..RlConfig::default()
    };
    let _: RlRun = train(&dir, Start::Fresh(Box::new(config)), &mut |_: &RlRun, _| {}).expect("rl");
    let m = Run::load(&dir.checkpoint())
        .err()
        .expect("an rl run")
        .to_string();
    assert!(m.contains("onedemo rl --resume"), "{m}");
    let one = tmp.path().join("one");
    let mut c = tiny(1);
    c.iterations = 1;
    train_fresh(c, &one);
    let e = train(
        &RunDir::new(&one),
        Start::Resume { total: None },
        &mut |_: &RlRun, _| {},
    )
    .err()
    .expect("a One-Demo run");
    assert!(e.to_string().contains("onedemo train --resume"), "{e}");
}

/// Case 5: a fresh run into a directory of the user's writes nothing.
#[test]
fn a_fresh_run_refuses_a_directory_that_is_not_a_run() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("mine");
    std::fs::create_dir_all(&dir).expect("mkdir");
    for (name, text) in [
        ("summary.md", "my notes"),
        ("config.toml", "title = \"my paper\"\n"),
    ] {
        std::fs::write(dir.join(name), text).expect("write");
    }
    let before = snapshot(&dir);
    let e = train(
        &RunDir::new(&dir),
        Start::Fresh(Box::new(tiny(1))),
        &mut |_: &Run, _| {},
    )
    .err()
    .expect("refused");
    assert!(matches!(e, RunError::WrongKind { .. }), "{e}");
    assert_eq!(snapshot(&dir), before, "{e}");
    // A directory holding only a foreign file is refused too.
    std::fs::remove_file(dir.join("config.toml")).expect("rm");
    std::fs::write(dir.join("data.csv"), "1,2\n").expect("write");
    let before = snapshot(&dir);
    assert!(
        train(
            &RunDir::new(&dir),
            Start::Fresh(Box::new(tiny(1))),
            &mut |_: &Run, _| {},
        )
        .is_err()
    );
    assert_eq!(snapshot(&dir), before);
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = vec![];
    for e in std::fs::read_dir(dir).expect("dir").filter_map(|e| e.ok()) {
        let p = e.path();
        if p.is_file() {
            out.push((
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(&p).expect("read"),
            ));
        } else {
            out.push((e.file_name().to_string_lossy().into_owned(), vec![]));
        }
    }
    out.sort();
    out
}

/// Every key of the config tree, with its default value: derived from the
/// serialised default config and each explorer's and learner's variant, so
/// a new key is covered without editing this test.
fn keys() -> Vec<String> {
    let mut out = std::collections::BTreeSet::new();
    for c in [
        TrainConfig::default(),
        TrainConfig::default()
            .with_overrides(&["demos=\"d\"".into(), "backend=\"rapier\"".into()])
            .expect("options set"),
    ] {
        out.extend(flat_keys(&c).into_keys());
    }
    out.into_iter().collect()
}

/// A value of any kind TOML has, in range and far out of it.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        prop::sample::select(vec![
            "0",
            "1",
            "-1",
            "2",
            "3",
            "7",
            "64",
            "1000",
            "65536",
            "1048576",
            "9223372036854775807",
            "-9223372036854775808",
        ])
        .prop_map(String::from),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        prop::sample::select(vec![
            "nan", "inf", "-inf", "0.0", "-0.0", "1e308", "-1e308", "1e-308", "0.5", "0.999",
            "1.0", "1e30",
        ])
        .prop_map(String::from),
        "[a-z_]{0,12}".prop_map(|s| format!("\"{s}\"")),
        prop::sample::select(vec![
            "true",
            "false",
            "[]",
            "[1, 2]",
            "{}",
            "{ kind = \"kl_sum\" }",
            "\"gaussian\"",
            "\"fused\"",
            "\"burn\"",
            "\"gail\"",
            "\"icm_sac\"",
            "\"goal_sac\"",
        ])
        .prop_map(String::from),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 2000,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Random values for one to three keys of the whole tree: every outcome
    /// is a valid config that round-trips through its TOML, or a one-line
    /// error naming a key — never a panic.
    #[test]
    fn every_key_takes_any_value_without_panic_or_silent_damage(
        picks in prop::collection::vec((any::<prop::sample::Index>(), value()), 1..4)
    ) {
        let keys = keys();
        let sets: Vec<String> = picks
            .iter()
            .map(|(i, v)| format!("{}={v}", keys[i.index(keys.len())]))
            .collect();
        match TrainConfig::default().with_overrides(&sets) {
            Ok(c) => {
                let back = TrainConfig::from_toml(&c.to_toml(), "round trip");
                prop_assert!(back.as_ref().is_ok_and(|b| *b == c), "{sets:?}: {back:?}");
            }
            Err(e) => {
                let m = e.to_string();
                prop_assert!(!m.contains('\n'), "{sets:?}: {m}");
                prop_assert!(m.len() < 600, "{sets:?}: {} characters: {m}", m.len());
                // A key, a table of keys (`sac.temperature`), or a leaf
                // named in backticks by serde (`unknown field `kind``).
                let named = keys.iter().any(|k| {
                    let dotted_prefixes = k
                        .match_indices('.')
                        .skip(1)
                        .map(|(i, _)| &k[..i])
                        .chain(std::iter::once(k.as_str()));
                    dotted_prefixes.into_iter().any(|p| m.contains(p))
                        || k.rsplit('.').next().is_some_and(|leaf| m.contains(&format!("`{leaf}`")))
                });
                prop_assert!(named, "{sets:?}: names no key: {m}");
            }
        }
    }
}
