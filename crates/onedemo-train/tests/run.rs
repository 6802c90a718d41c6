//! A short real run (tiny sizes): deterministic per seed, resumable exactly,
//! and its training never sees the demo set.

use onedemo_core::demo::{Demonstration, load_demo_dir};
use onedemo_core::trajectory::Trajectory;
use onedemo_train::config::{TrainConfig, default_demo_dir};
use onedemo_train::run::{EvalRecord, Run};
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::{Start, train};

mod common;
use common::{learned, stopped_at_2_resumed_to_4, tiny, train_fresh};

#[test]
fn a_short_run_is_deterministic_resumable_and_writes_its_directory() {
    let tmp = tempfile::tempdir().expect("tmp");
    let a = train_fresh(tiny(3), &tmp.path().join("a"));
    let b = train_fresh(tiny(3), &tmp.path().join("b"));
    let ra: Vec<_> = a.records().iter().map(learned).collect();
    let rb: Vec<_> = b.records().iter().map(learned).collect();
    assert_eq!(ra.len(), 2);
    assert_eq!(ra, rb, "same seed, different results");
    assert_eq!(a.references(), b.references());

    let c = train_fresh(tiny(4), &tmp.path().join("c"));
    let rc: Vec<_> = c.records().iter().map(learned).collect();
    assert_ne!(ra, rc, "the seed changes nothing");

    // Stop after 2 iterations, then resume to 4: same as uninterrupted.
    let dir = tmp.path().join("resumed");
    let resumed = stopped_at_2_resumed_to_4(tiny(3), &dir);
    let rr: Vec<_> = resumed.records().iter().map(learned).collect();
    assert_eq!(rr, ra, "resumed run differs from the uninterrupted one");

    // The run directory.
    for f in [
        "config.toml",
        "references.json",
        "metrics.jsonl",
        "metrics.csv",
        "curve.svg",
        "curve.png",
        "summary.md",
    ] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    let jsonl = std::fs::read_to_string(dir.join("metrics.jsonl")).expect("jsonl");
    assert_eq!(jsonl.lines().count(), 2);
    let config = TrainConfig::load(&dir.join("config.toml")).expect("resolved config parses");
    assert_eq!(config.iterations, 4);
    // A second fresh run into the same directory is refused.
    assert!(
        train(
            &RunDir::new(&dir),
            Start::Fresh(Box::new(tiny(3))),
            &mut |_: &Run, _| {}
        )
        .is_err()
    );
}

/// The demo set with every action replaced: a run whose training read the
/// demos would change.
fn scrambled_demos(dir: &std::path::Path) {
    let spec = onedemo_envs::entry("point-multi-goal").expect("entry").spec;
    let demos = load_demo_dir(&default_demo_dir("point-multi-goal"), Some(&spec)).expect("demos");
    std::fs::create_dir_all(dir).expect("dir");
    for (i, d) in demos.into_iter().enumerate() {
        let mut parts = d.trajectory.into_parts();
        for a in &mut parts.actions {
            *a = -*a * 0.5;
        }
        let demo = Demonstration {
            meta: d.meta,
            trajectory: Trajectory::new(parts).expect("trajectory"),
        };
        demo.save(&dir.join(onedemo_core::demo::demo_file_name(i)))
            .expect("save");
    }
}

#[test]
fn training_never_reads_the_demo_set() {
    let tmp = tempfile::tempdir().expect("tmp");
    let other = tmp.path().join("demos");
    scrambled_demos(&other);
    let mut config = tiny(5);
    config.iterations = 2;
    let a = train_fresh(config.clone(), &tmp.path().join("a"));
    config.demos = Some(other);
    let b = train_fresh(config, &tmp.path().join("b"));
    // Everything but the demo's own distance to B (an evaluation diagnostic).
    let train_part = |r: &EvalRecord| {
        let mut d = r.diagnostics;
        d.demo_nearest_kl = 0.0;
        (r.imitation_loss, r.reward_mean, format!("{d:?}"))
    };
    assert_eq!(
        a.records().iter().map(train_part).collect::<Vec<_>>(),
        b.records().iter().map(train_part).collect::<Vec<_>>(),
        "training depends on the demos"
    );
    // …while the evaluation does read them (different demo, different z).
    assert_ne!(a.records()[0].per_demo, b.records()[0].per_demo);
    assert_ne!(a.references().bc, b.references().bc);
}

#[test]
fn old_schedule_keys_and_missing_demos_are_typed_errors() {
    // SAC's schedule is declared once, in [sac]: the loop's old copies are
    // refused with a pointer to where they went.
    for key in [
        "loop.sac_batch=32",
        "loop.random_steps=5",
        "loop.updates_per_step=2",
    ] {
        let e = TrainConfig::default()
            .with_overrides(&[key.into()])
            .expect_err(key);
        let m = e.to_string();
        assert!(
            m.contains("in [sac]: batch_size, random_steps"),
            "{key}: {m}"
        );
    }
    let mut c = tiny(1);
    c.demos = Some("/nonexistent/demos".into());
    assert!(Run::new(c).is_err());
}

/// With a buffer that covers the arena (the scripted random-target explorer,
/// no SAC), the encoder and π(s, z) learn to carry "which goal" from the demo:
/// One-Demo clearly beats the no-encoder policy and random. (With SAC as the
/// explorer at this budget it does not: docs/results.md.)
#[test]
fn encoder_and_policy_learn_one_shot_imitation_on_a_covering_buffer() {
    // On both imitation engines: the same function, different summation order.
    for engine in ["burn", "fused"] {
        learns_one_shot_imitation_on_a_covering_buffer(engine);
    }
}

fn learns_one_shot_imitation_on_a_covering_buffer(engine: &str) {
    let tmp = tempfile::tempdir().expect("tmp");
    let config = TrainConfig::default()
        .with_overrides(&[
            "explorer=\"random_targets\"".into(),
            "iterations=150".into(),
            "eval_every=150".into(),
            "checkpoint_every=150".into(),
            "baselines.bc_steps=10".into(),
            format!("imitation.engine=\"{engine}\""),
        ])
        .expect("config");
    let run = train_fresh(config, tmp.path());
    let last = run.records().last().expect("evaluated");
    eprintln!(
        "imitation engine {engine}: One-Demo {:.3}, no encoder {:.3}, own-z loss {:.3} vs shuffled {:.3}",
        last.one_demo_normalised,
        last.no_encoder_normalised,
        last.diagnostics.loss_own_z,
        last.diagnostics.loss_shuffled_z
    );
    assert!(
        last.one_demo_normalised >= 0.5,
        "One-Demo normalised {:.3}",
        last.one_demo_normalised
    );
    assert!(
        last.one_demo_normalised > last.no_encoder_normalised + 0.2,
        "One-Demo {:.3} vs no encoder {:.3}",
        last.one_demo_normalised,
        last.no_encoder_normalised
    );
    // π uses z: its own z explains the actions far better than another's.
    assert!(last.diagnostics.loss_own_z < 0.5 * last.diagnostics.loss_shuffled_z);
    // The hindsight baseline π(s, g) learns from the same buffer: g = the
    // demo's end point says which goal.
    assert!(
        last.hindsight_normalised >= 0.5,
        "hindsight π(s, g) normalised {:.3}",
        last.hindsight_normalised
    );
    // Its checkpoint (α is NaN without SAC) reads back.
    let loaded = Run::load(&tmp.path().join("checkpoint")).expect("checkpoint loads");
    assert!(loaded.records().last().expect("record").alpha.is_nan());
}

/// The covering explorer steers in the env's units behind a scaled view too
/// (issue 31 § 3's control on scaled inputs): with the same seed its B is
/// the unscaled run's B seen through the scaling, to rounding — not a
/// differently steered buffer, and not the unscaled numbers.
#[test]
fn the_covering_explorer_collects_the_same_buffer_behind_a_scaled_view() {
    let tmp = tempfile::tempdir().expect("tmp");
    let buffer = |name: &str, extra: &[&str]| {
        let mut set = vec!["explorer=\"random_targets\"".to_string()];
        set.extend(extra.iter().map(|s| s.to_string()));
        let config = tiny(3).with_overrides(&set).expect("config");
        let dir = tmp.path().join(name);
        let run = train_fresh(config, &dir);
        let snapshot: onedemo_core::buffer::BufferSnapshot =
            onedemo_core::checkpoint::read_json(&dir.join("checkpoint").join("buffer.json"))
                .expect("buffer");
        let buffer = onedemo_core::buffer::TrajectoryBuffer::restore(snapshot).expect("restores");
        let observations: Vec<Vec<f32>> = buffer
            .iter()
            .map(|(_, t)| t.observations().to_vec())
            .collect();
        (run.spec().clone(), observations)
    };
    let (raw_spec, raw) = buffer("raw", &[]);
    let (scaled_spec, scaled) = buffer("scaled", &["observation_scaling=\"bounds\""]);
    assert!(scaled_spec.obs_high.iter().all(|h| *h == 1.0));
    assert_eq!(raw.len(), scaled.len());
    assert!(raw.len() >= 8, "B holds {} trajectories", raw.len());
    let d = raw_spec.obs_dim;
    let mut worst = 0.0f32;
    let mut moved = 0usize;
    for (r, s) in raw.iter().zip(&scaled) {
        assert_eq!(r.len(), s.len());
        for (k, (x, u)) in r.iter().zip(s).enumerate() {
            let (lo, hi) = (raw_spec.obs_low[k % d], raw_spec.obs_high[k % d]);
            let back = onedemo_core::env::from_unit(*u, lo, hi);
            worst = worst.max((back - x).abs() / (hi - lo).max(1e-6));
            moved += usize::from((u - x).abs() > 1e-3);
        }
    }
    assert!(
        worst < 1e-4,
        "scaled B differs from the raw B by {worst} of an entry's range"
    );
    assert!(moved > 0, "the scaled buffer holds the raw numbers");
}

/// `encoder.actions = false` reaches E in training and at evaluation: the
/// same seed trains another E (the imitation losses differ from the default
/// run's), and the run's One-Demo agent encodes demos as E trained.
#[test]
fn an_encoder_on_states_only_trains_another_encoder() {
    let tmp = tempfile::tempdir().expect("tmp");
    let with = train_fresh(tiny(3), &tmp.path().join("with"));
    let states = tiny(3)
        .with_overrides(&["encoder.actions=false".into()])
        .expect("config");
    let without = train_fresh(states, &tmp.path().join("without"));
    let losses = |r: &Run| -> Vec<f64> { r.records().iter().map(|x| x.imitation_loss).collect() };
    assert_ne!(losses(&with), losses(&without));
    assert!(with.one_demo_agent().reads.actions);
    assert!(!without.one_demo_agent().reads.actions);
}

/// Every explorer and reward of issue 11 on the tiny run: same seed → same
/// records, and a run stopped at 2 iterations and resumed to 4 equals the
/// uninterrupted one (goal and latent records, HER stream, prefix rewards).
#[test]
fn every_explorer_and_reward_variant_is_deterministic_and_resumes_exactly() {
    let variants: [&[&str]; 22] = [
        &["explorer=\"goal_sac\""],
        // Issue 25's METRA explorer: φ, its Adam, λ and the skills.
        &["explorer=\"metra\"", "metra.hidden=16"],
        // Issue 31's goal-explorer options and the scaled observation view.
        &[
            "explorer=\"goal_sac\"",
            "observation_scaling=\"bounds\"",
            "goal.proposal=\"mixture\"",
            "goal.reward=\"sparse\"",
            "goal.offset_input=true",
            "goal.input_scaling=\"bounds\"",
            "goal.mean_once_reached=true",
            "goal.labels=\"mean\"",
        ],
        // E on states only.
        &["encoder.actions=false"],
        // The scripted covering explorer, and behind a scaled view.
        &["explorer=\"random_targets\""],
        &[
            "explorer=\"random_targets\"",
            "observation_scaling=\"bounds\"",
        ],
        // The fused imitation engine: its Adam state is checkpointed.
        &["explorer=\"goal_sac\"", "imitation.engine=\"fused\""],
        // Fig. 6: GAIL in place of BC (π by SAC on D's reward, its rollouts,
        // the discriminator and its FIFO all checkpointed).
        &[
            "imitation.learner=\"gail\"",
            "gail.rollouts=2",
            "gail.discriminator_steps=3",
            "gail.replay_rollouts=3",
        ],
        // The DIAYN term: E also trained to recover the explorer's latents.
        &[
            "explorer=\"latent_sac\"",
            "loop.normalisation=\"standardise\"",
            "latent.recovery_weight=1.0",
        ],
        // Goals relative to point-chase's moving target.
        &[
            "env=\"point-chase\"",
            "explorer=\"goal_sac\"",
            "goal.relative=true",
        ],
        &[
            "explorer=\"latent_sac\"",
            "loop.normalisation=\"standardise\"",
            "latent.source=\"buffer\"",
        ],
        &["time_fraction=true", "loop.reward_steps=3"],
        &["loop.reward={kind=\"knn\",k=3,distance=\"symmetric_kl\"}"],
        &["loop.reward={kind=\"prefix_kl\"}"],
        &["loop.reward={kind=\"euclidean\"}"],
        // Fig. 10: encode only the last 3 steps.
        &["encoder.last_k=3"],
        // Fig. 3's MLP + last-obs encoding with Euclidean diversity on h.
        &[
            "encoder.kind=\"last_obs\"",
            "loop.reward={kind=\"euclidean\"}",
        ],
        // Fig. 3's One-Shot Imitation + ICM: a GRU encoder, a curious explorer.
        &[
            "encoder.kind=\"gru\"",
            "loop.reward={kind=\"euclidean\"}",
            "explorer=\"icm_sac\"",
        ],
        // Fig. 5's diversity + ICM, and random collection.
        &["explorer=\"icm_sac\"", "icm.diversity_weight=1.0"],
        &["explorer=\"random\""],
        // Fig. 7's VAE encoder.
        &["encoder.kind=\"vae\""],
        &[
            "loop.normalisation=\"rank\"",
            "loop.comparison=\"new_trajectories\"",
        ],
    ];
    for v in variants {
        let overrides: Vec<String> = v.iter().map(|s| s.to_string()).collect();
        let config = tiny(5).with_overrides(&overrides).expect("variant config");
        let tmp = tempfile::tempdir().expect("tmp");
        let full = train_fresh(config.clone(), &tmp.path().join("full"));
        let dir = tmp.path().join("half");
        let resumed = stopped_at_2_resumed_to_4(config, &dir);
        let a: Vec<_> = full.records().iter().map(learned).collect();
        let b: Vec<_> = resumed.records().iter().map(learned).collect();
        assert_eq!(a, b, "{v:?}: the resumed run differs");
        let last = full.records().last().expect("record");
        assert!(last.reward_mean.is_finite(), "{v:?}");
        // point-multi-goal has a goal space: coverage is measured and drawn.
        assert!(last.diagnostics.demo_nearest_end.is_finite(), "{v:?}");
        assert!(
            (0.0..=1.0).contains(&last.diagnostics.demos_covered),
            "{v:?}"
        );
        let svg = std::fs::read_to_string(dir.join("endings.svg")).expect("endings.svg");
        assert!(svg.contains("<circle") && svg.contains("demos"), "{v:?}");
    }
}

#[test]
fn bad_explorer_and_reward_settings_are_one_line_errors_naming_the_key() {
    let cases: [(&[&str], &str); 32] = [
        (
            &["explorer=\"metra\"", "metra.phi_dims=[99]"],
            "metra.phi_dims",
        ),
        (
            &["explorer=\"metra\"", "metra.skill_dim=0"],
            "metra.skill_dim",
        ),
        // Checked whatever the explorer, as every section is.
        (&["metra.epsilon=2.0"], "metra.epsilon"),
        // point-multi-goal declares no forward velocity to integrate.
        (
            &["explorer=\"metra\"", "metra.position=true"],
            "metra.position",
        ),
        (
            &["explorer=\"metra\"", "time_fraction=true"],
            "time_fraction",
        ),
        (
            &["explorer=\"random_targets\"", "observation_hidden=[5]"],
            "observation_hidden",
        ),
        (
            &["explorer=\"goal_sac\"", "goal.box_fraction=2.0"],
            "goal.box_fraction",
        ),
        // The fused imitation engine implements the default networks only.
        (
            &["imitation.engine=\"fused\"", "encoder.kind=\"vae\""],
            "imitation.engine",
        ),
        (
            &["imitation.engine=\"fused\"", "imitation.learner=\"gail\""],
            "imitation.engine",
        ),
        (
            &["imitation.learner=\"gail\"", "gail.rollouts=0"],
            "gail.rollouts",
        ),
        (
            &[
                "imitation.learner=\"gail\"",
                "explorer=\"latent_sac\"",
                "loop.normalisation=\"standardise\"",
                "latent.recovery_weight=1.0",
            ],
            "imitation.learner",
        ),
        // B holds 50 000 / 200 = 250 trajectories.
        (&["loop.reward={kind=\"knn\",k=250}"], "loop.reward.k"),
        (&["loop.reward={kind=\"knn\",k=0}"], "loop.reward.k"),
        (
            &[
                "loop.comparison=\"new_trajectories\"",
                "loop.reward={kind=\"knn\",k=2}",
            ],
            "loop.reward.k",
        ),
        (&["loop.reward_steps=0"], "loop.reward_steps"),
        (
            &[
                "loop.reward={kind=\"prefix_kl\"}",
                "loop.normalisation=\"rank\"",
            ],
            "loop.normalisation",
        ),
        (&["explorer=\"latent_sac\""], "divide_by_mean"),
        (&["explorer=\"goal_sac\"", "goal.skew=2.0"], "goal.skew"),
        (
            &["explorer=\"goal_sac\"", "goal.reward_scale=0.0"],
            "goal.reward_scale",
        ),
        // point-multi-goal's goals are absolute: it declares no reference.
        (
            &["explorer=\"goal_sac\"", "goal.relative=true"],
            "goal.relative",
        ),
        (
            &["explorer=\"latent_sac\"", "latent.recovery_weight=-1.0"],
            "latent.recovery_weight",
        ),
        (&["encoder.last_k=0"], "encoder.last_k"),
        (
            &["encoder.last_k=5", "loop.reward={kind=\"prefix_kl\"}"],
            "encoder.last_k",
        ),
        (
            &[
                "encoder.kind=\"last_obs\"",
                "loop.reward={kind=\"prefix_kl\"}",
            ],
            "encoder.kind",
        ),
        (
            &["encoder.kind=\"last_obs\"", "encoder.last_k=5"],
            "encoder.kind",
        ),
        (&["encoder.kind=\"last_obs\""], "encoder.kind"),
        (
            &[
                "encoder.kind=\"last_obs\"",
                "loop.reward={kind=\"euclidean\"}",
                "encoder.actions=false",
            ],
            "encoder.actions",
        ),
        (
            &["encoder.kind=\"gru\"", "encoder.prior=true"],
            "encoder.kind",
        ),
        (&["explorer=\"icm_sac\"", "icm.weight=-1.0"], "icm.weight"),
        (
            &["encoder.kind=\"vae\"", "encoder.vae_beta=-1.0"],
            "encoder.vae_beta",
        ),
        (
            &["encoder.kind=\"vae\"", "loop.reward={kind=\"prefix_kl\"}"],
            "encoder.kind",
        ),
        (
            &["explorer=\"random\"", "time_fraction=true"],
            "time_fraction",
        ),
    ];
    for (overrides, key) in cases {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let e = tiny(1).with_overrides(&o).expect_err("must be rejected");
        let msg = e.to_string();
        assert!(msg.contains(key), "{overrides:?}: {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
    // A negative K does not even parse as a count.
    assert!(
        tiny(1)
            .with_overrides(&["loop.reward_steps=-2".into()])
            .is_err()
    );
    // Hopper declares behaviour features as its goal space (issue 25:
    // forward velocity and torso height, in a declared box), so the goal
    // explorer accepts it; its registry entry needs the `mujoco` feature.
    // Every env declares a goal space now: the refusal of an env without one
    // is unit-tested in onedemo-sac.
    if let Ok(entry) = onedemo_envs::entry("hopper") {
        TrainConfig::default()
            .with_overrides(&["env=\"hopper\"".into(), "explorer=\"goal_sac\"".into()])
            .expect("hopper's behaviour features are a goal space");
        // Hopper declares its forward velocity: METRA can integrate x.
        TrainConfig::default()
            .with_overrides(&[
                "env=\"hopper\"".into(),
                "explorer=\"metra\"".into(),
                "metra.position=true".into(),
            ])
            .expect("hopper declares a forward velocity");
        assert_eq!(entry.spec.goal_bounds(), (vec![-1.0, 0.7], vec![4.0, 1.7]));
    }
}

/// Issue 25 § 2: the goal explorer's skills differ. Trained for 20 000
/// steps on point-multi-goal (stochastic acting, the offset input), its
/// evaluation episodes toward goals uniform in the box end within 10 % of
/// the box's diagonal of their goal (median). A policy blind to its goal
/// input ends every episode near one point p whatever the goal, and the
/// median distance from any fixed p to a uniform goal is at least its value
/// at the box's centre, ≈ 0.27 of the diagonal: zeroing the goal input
/// fails this test. The same run's records carry the locomotion numbers
/// (episode length; no forward velocity declared, so no distances).
#[test]
fn the_goal_explorers_skills_reach_distinct_goals() {
    let config = TrainConfig::default()
        .with_overrides(&[
            "seed=3".into(),
            "iterations=10".into(),
            "eval_every=10".into(),
            "checkpoint_every=10".into(),
            "explorer=\"goal_sac\"".into(),
            "goal.deterministic=false".into(),
            "goal.offset_input=true".into(),
            "goal.competence_episodes=20".into(),
            "loop.imitation_steps=3".into(),
            "baselines.bc_steps=5".into(),
            "loop.normalisation=\"divide_by_mean\"".into(),
        ])
        .expect("config");
    let tmp = tempfile::tempdir().expect("tmp");
    let run = train_fresh(config, &tmp.path().join("run"));
    let last = run.records().last().expect("record");
    let c = last.competence;
    assert!(
        c.box_miss <= 0.1,
        "median miss {:.3} of the diagonal: {c:?}",
        c.box_miss
    );
    let l = last.locomotion;
    assert_eq!(l.episode_length, 200.0, "{l:?}");
    assert!(
        l.forward_distance.is_nan() && l.velocity_spread.is_nan(),
        "{l:?}"
    );
    assert!(!tmp.path().join("run/locomotion.svg").exists());
}

/// Issue 31's competence diagnostic: the goal explorer's records carry its
/// own and its box-goal reaching rates and the z-neighbour distance; an env
/// without task entries refuses `observation = "without_task"` by name.
#[test]
fn the_goal_explorer_reports_its_competence_and_views_need_task_entries() {
    let config = tiny(6)
        .with_overrides(&[
            "explorer=\"goal_sac\"".into(),
            "goal.competence_episodes=3".into(),
        ])
        .expect("config");
    let tmp = tempfile::tempdir().expect("tmp");
    let run = train_fresh(config, &tmp.path().join("run"));
    let last = run.records().last().expect("record");
    let c = last.competence;
    assert!((0.0..=1.0).contains(&c.box_reached), "{c:?}");
    assert!(c.box_miss.is_finite() && c.box_miss >= 0.0, "{c:?}");
    assert!(last.diagnostics.demo_z_neighbour_end.is_finite());
    assert!(last.episodes > 0);
    let csv = std::fs::read_to_string(tmp.path().join("run/metrics.csv")).expect("csv");
    assert!(
        csv.lines()
            .next()
            .expect("header")
            .contains("goal_box_reached")
    );
    // SAC on s alone has no goals: NaN, not 0.
    let plain = train_fresh(tiny(6), &tmp.path().join("plain"));
    assert!(plain.records()[0].competence.box_reached.is_nan());
    let e = Run::new(
        tiny(1)
            .with_overrides(&["observation=\"without_task\"".into()])
            .expect("parses"),
    )
    .err()
    .expect("point-multi-goal declares no task entries");
    let msg = e.to_string();
    assert!(
        msg.contains("without_task") && msg.contains("point-multi-goal"),
        "{msg}"
    );
    // observation_hidden: a hidden entry leaves what the agents on B see
    // (the run trains on the smaller view), and a bad one is a one-line
    // error naming the key and the entry.
    let hidden = train_fresh(
        tiny(1)
            .with_overrides(&["observation_hidden=[5]".into()])
            .expect("parses"),
        &tmp.path().join("hidden"),
    );
    assert_ne!(
        hidden.records()[0].imitation_loss,
        train_fresh(tiny(1), &tmp.path().join("unhidden")).records()[0].imitation_loss
    );
    for (entries, needle) in [
        ("[99]", "no entry 99"),
        ("[0]", "entry 0 is a goal-space entry"),
    ] {
        let e = Run::new(
            tiny(1)
                .with_overrides(&[format!("observation_hidden={entries}")])
                .expect("parses"),
        )
        .err()
        .expect("refused");
        let msg = e.to_string();
        assert!(
            msg.contains("observation_hidden") && msg.contains(needle) && !msg.contains('\n'),
            "{msg}"
        );
    }
}

/// Settings that must reach the run: `latent.recovery_weight` (the
/// imitation steps) and `encoder.last_k` (training, rewards and the demo's
/// encoding) — the same tiny run with and without each learns differently.
#[test]
fn the_recovery_term_and_last_k_change_what_the_run_learns() {
    let run = |o: &[&str]| {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        let tmp = tempfile::tempdir().expect("tmp");
        let config = tiny(5).with_overrides(&o).expect("config");
        let r = train_fresh(config, &tmp.path().join("run"));
        r.records().iter().map(learned).collect::<Vec<_>>()
    };
    let latent = [
        "explorer=\"latent_sac\"",
        "loop.normalisation=\"standardise\"",
    ];
    let with_term = [latent[0], latent[1], "latent.recovery_weight=1.0"];
    assert_ne!(
        run(&latent),
        run(&with_term),
        "the recovery term changed nothing"
    );
    assert_ne!(
        run(&[]),
        run(&["encoder.last_k=3"]),
        "last_k changed nothing"
    );
}

/// Fig. 3's last-obs baseline trains a different E (a point h = MLP(s_T),
/// read as σ² = 1e-6), and its learned encodings are what B's diversity and
/// the diagnostics see.
#[test]
fn the_last_obs_encoder_is_a_different_learner_with_point_posteriors() {
    let tmp = tempfile::tempdir().expect("tmp");
    let config = tiny(5)
        .with_overrides(&[
            "encoder.kind=\"last_obs\"".into(),
            "loop.reward={kind=\"euclidean\"}".into(),
        ])
        .expect("config");
    let last_obs = train_fresh(config, &tmp.path().join("last-obs"));
    let gaussian = train_fresh(
        tiny(5)
            .with_overrides(&["loop.reward={kind=\"euclidean\"}".into()])
            .expect("config"),
        &tmp.path().join("gaussian"),
    );
    let (a, b) = (
        last_obs.records().last().expect("record"),
        gaussian.records().last().expect("record"),
    );
    assert!(
        (a.diagnostics.posterior_var - 1e-6).abs() < 1e-9,
        "{}",
        a.diagnostics.posterior_var
    );
    assert!(b.diagnostics.posterior_var > 1e-4);
    assert_ne!(a.one_demo, b.one_demo);
    assert!(a.reward_mean.is_finite() && a.reward_mean > 0.0);
    // It resumes from its own checkpoint (the enum module's record).
    Run::load(&tmp.path().join("last-obs").join("checkpoint")).expect("checkpoint loads");
}

/// GAIL as the imitation learner (Fig. 6) learns from its own data: the
/// discriminator separates B's behaviour from π's rollouts (its loss falls
/// below ln 4, chance), π is updated once per rollout step, E changes only
/// through D (π(s, z) of the BC step stays at its initialisation), and
/// One-Demo's agent acts with GAIL's π.
#[test]
fn gail_trains_the_discriminator_e_and_its_policy_and_not_the_bc_policy() {
    let config = tiny(6)
        .with_overrides(&[
            "imitation.learner=\"gail\"".into(),
            "gail.rollouts=3".into(),
            "gail.discriminator_steps=40".into(),
        ])
        .expect("config");
    let bc = tiny(6);
    let tmp = tempfile::tempdir().expect("tmp");
    let gail = train_fresh(config, &tmp.path().join("gail"));
    let plain = train_fresh(bc, &tmp.path().join("bc"));
    let last = gail.records().last().expect("record");
    assert!(
        last.imitation_loss < 0.9 * 4f64.ln(),
        "discriminator loss {:.3}, chance is ln 4 = 1.386",
        last.imitation_loss
    );
    assert!(last.one_demo.is_finite());
    // GAIL's rollouts are counted apart from the explorer's steps.
    assert!(gail.gail_env_steps() > 0);
    assert_eq!(plain.gail_env_steps(), 0);
    assert_eq!(gail.env_steps(), plain.env_steps());
    // One-Demo's score is GAIL's π, not BC's.
    assert_ne!(
        last.one_demo,
        plain.records().last().expect("record").one_demo
    );
}

/// `imitation.engine = "fused"` takes the BC steps itself (its Adam state is
/// in the checkpoint; the burn engine writes none) and computes the same
/// function: the first imitation losses of the two engines agree to f32
/// summation order, though the runs are not bit-identical copies.
#[test]
fn the_fused_imitation_engine_takes_the_bc_steps_and_checkpoints_its_adam() {
    let tmp = tempfile::tempdir().expect("tmp");
    let burn_config = tiny(3)
        .with_overrides(&["imitation.engine=\"burn\"".into()])
        .expect("config");
    let burn = train_fresh(burn_config, &tmp.path().join("burn"));
    let fused_config = tiny(3)
        .with_overrides(&["imitation.engine=\"fused\"".into()])
        .expect("config");
    let fused = train_fresh(fused_config, &tmp.path().join("fused"));
    assert!(
        tmp.path()
            .join("fused/checkpoint/imitation_fused.json")
            .exists()
    );
    assert!(
        !tmp.path()
            .join("burn/checkpoint/imitation_fused.json")
            .exists()
    );
    let (b, f) = (&burn.records()[0], &fused.records()[0]);
    assert!(
        (b.imitation_loss - f.imitation_loss).abs() <= 1e-3 * b.imitation_loss.abs().max(1e-3),
        "first imitation loss: burn {} vs fused {}",
        b.imitation_loss,
        f.imitation_loss
    );
    let all = |r: &Run| r.records().iter().map(learned).collect::<Vec<_>>();
    assert_ne!(all(&burn), all(&fused), "the fused engine did not run");
}

/// The fused engines are the default (issue 24): a plain config's BC step
/// runs on the fused imitation engine (its Adam state is in the checkpoint)
/// and its SAC on the fused SAC engine; networks the fused imitation engine
/// does not implement fall back to burn without an error.
#[test]
fn the_default_engines_are_fused_where_they_apply() {
    use onedemo_train::config::ImitationEngine;
    let c = TrainConfig::default();
    assert_eq!(c.sac.engine, onedemo_sac::Engine::Fused);
    assert_eq!(c.imitation_engine(), ImitationEngine::Fused);
    let tmp = tempfile::tempdir().expect("tmp");
    let mut config = tiny(2);
    config.iterations = 2;
    train_fresh(config, &tmp.path().join("default"));
    let ckpt = tmp.path().join("default/checkpoint");
    assert!(ckpt.join("imitation_fused.json").exists());
    assert!(ckpt.join("sac/fused_adam.json").exists());
    let gru = tiny(2)
        .with_overrides(&[
            "encoder.kind=\"gru\"".into(),
            "loop.reward={kind=\"euclidean\"}".into(),
            "iterations=2".into(),
        ])
        .expect("a gru encoder with the default engines is valid");
    assert_eq!(gru.imitation_engine(), ImitationEngine::Burn);
    train_fresh(gru, &tmp.path().join("gru"));
    assert!(
        !tmp.path()
            .join("gru/checkpoint/imitation_fused.json")
            .exists()
    );
}

/// A run checkpoint written before the engine keys existed ran on burn: it
/// resumes on burn, whatever today's default (issue 24 made it fused).
#[test]
fn a_run_checkpoint_that_names_no_engine_resumes_on_burn() {
    let tmp = tempfile::tempdir().expect("tmp");
    let burn = tiny(5)
        .with_overrides(&[
            "sac.engine=\"burn\"".into(),
            "imitation.engine=\"burn\"".into(),
            "iterations=2".into(),
        ])
        .expect("config");
    let dir = tmp.path().join("old");
    train_fresh(burn, &dir);
    let ckpt = dir.join("checkpoint");
    // As written before the keys (and manifests) existed.
    let state = ckpt.join("state.json");
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&state).expect("read")).expect("json");
    for key in ["sac", "imitation"] {
        json["config"][key]
            .as_object_mut()
            .expect("section")
            .remove("engine")
            .expect("engine key");
    }
    std::fs::write(&state, serde_json::to_vec(&json).expect("json")).expect("write");
    std::fs::remove_file(ckpt.join("MANIFEST.json")).expect("manifest");
    std::fs::remove_file(ckpt.join(onedemo_core::checkpoint::FORMAT)).expect("format marker");
    let mut run = Run::load(&ckpt).expect("a legacy checkpoint loads");
    assert_eq!(run.config().sac.engine, onedemo_sac::Engine::Burn);
    assert_eq!(
        run.config().imitation_engine(),
        onedemo_train::config::ImitationEngine::Burn
    );
    run.set_iterations(3).expect("extend");
    run.iterate().expect("continues on burn");
}

/// Issue 30: `eval.video = true` writes a strip of B's latest trajectories
/// at each evaluation (replayed from their seeds, checked against B) and
/// changes nothing the run learns: records equal to a run without it, and a
/// resumed run equal too.
#[test]
fn explorer_strips_are_written_and_change_nothing_the_run_learns() {
    let tmp = tempfile::tempdir().expect("tmp");
    let plain = train_fresh(tiny(5), &tmp.path().join("plain"));
    let mut config = tiny(5);
    config.eval.video = true;
    let dir = tmp.path().join("video");
    let filmed = train_fresh(config.clone(), &dir);
    let a: Vec<_> = plain.records().iter().map(learned).collect();
    let b: Vec<_> = filmed.records().iter().map(learned).collect();
    assert_eq!(a, b, "filming B changed the run");
    for it in [2, 4] {
        let png = dir.join(format!("explorer/iteration_{it:06}.png"));
        let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert!(bytes.starts_with(b"\x89PNG"), "{}", png.display());
    }
    let (it, strip) = filmed.explorer_strip().expect("a strip");
    assert_eq!(it, 4);
    // Three trajectories of 8 frames of 160×120, 4-pixel gutters.
    assert_eq!(
        (strip.width, strip.height),
        (8 * 160 + 7 * 4, 3 * 120 + 2 * 4)
    );
    let resumed = stopped_at_2_resumed_to_4(config, &tmp.path().join("resumed"));
    let c: Vec<_> = resumed.records().iter().map(learned).collect();
    assert_eq!(a, c, "filming B changed the resumed run");
}

/// `onedemo imitate` on a run whose agents see a view of the env
/// (`observation_scaling = "bounds"`; Sawyer's default hides task entries):
/// the user's demo file holds the env's own observations, π acts in the env
/// seeing the view, and an imitation episode from the protocol's seed scores
/// exactly what the evaluation protocol gave that demo. Before the fix,
/// imitate refused the file ("observation size") or fed π unscaled input.
#[test]
fn imitating_with_a_viewed_run_scores_as_the_protocol_does() {
    use onedemo_train::imitate::{ImitateSettings, imitate, load_user_demos};
    let tmp = tempfile::tempdir().expect("tmp");
    let mut config = tiny(6);
    config.observation_scaling = onedemo_train::observation::ObservationScaling::Bounds;
    let mut run = train_fresh(config, &tmp.path().join("run"));
    assert!(run.observation_view().is_some());
    let e = run.evaluate_now(1).expect("evaluate");
    let demo_dir = default_demo_dir(&run.config().env);
    for ep in e.one_demo.episodes.iter().take(3) {
        let file = demo_dir.join(onedemo_core::demo::demo_file_name(ep.demo));
        let demos = load_user_demos(&file, run.env_spec()).expect("the env's own demo file");
        let settings = ImitateSettings {
            episodes: 1,
            seed: ep.seed,
            ..Default::default()
        };
        let im = imitate(&run, &demos, &settings).expect("imitate");
        assert_eq!(im.rollouts[0].meta.score, ep.score, "demo {}", ep.demo);
        // The rollouts are the env's own observations: they load as demos.
        im.rollouts[0]
            .check(Some(run.env_spec()))
            .expect("a demo of the env");
    }
}

/// `keep_best`: best/ holds the state at the record with the highest One-Demo
/// score — here not the last — which scores that record again; a stopped and
/// resumed run keeps the same best; without `keep_best` nothing is kept and
/// nothing learned changes.
#[test]
fn keep_best_keeps_the_state_of_the_best_record_exactly() {
    let every = |seed, keep: bool| {
        tiny(seed)
            .with_overrides(&["eval_every=1".into(), format!("keep_best={keep}")])
            .expect("config")
    };
    let tmp = tempfile::tempdir().expect("tmp");
    let kept_dir = tmp.path().join("kept");
    let kept = train_fresh(every(3, true), &kept_dir);
    let records = kept.records().to_vec();
    assert_eq!(records.len(), 4);
    let best = (1..records.len()).fold(0, |b, i| {
        if records[i].one_demo > records[b].one_demo {
            i
        } else {
            b
        }
    });
    assert!(
        best + 1 < records.len(),
        "seed 3's best record is its last: the test could not tell best/ from checkpoint/"
    );
    let mut loaded = Run::load(&kept_dir.join("best")).expect("best/ loads");
    assert_eq!(loaded.iterations_done(), records[best].iteration);
    let want: Vec<_> = records[..=best].iter().map(learned).collect();
    let got: Vec<_> = loaded.records().iter().map(learned).collect();
    assert_eq!(got, want);
    let again = loaded.evaluate_now(1).expect("evaluate");
    assert_eq!(again.one_demo.mean, records[best].one_demo);

    let plain_dir = tmp.path().join("plain");
    let plain = train_fresh(every(3, false), &plain_dir);
    let all: Vec<_> = records.iter().map(learned).collect();
    let plain_records: Vec<_> = plain.records().iter().map(learned).collect();
    assert_eq!(plain_records, all, "keep_best changed what the run learned");
    assert!(!plain_dir.join("best").exists());

    let resumed_dir = tmp.path().join("resumed");
    stopped_at_2_resumed_to_4(every(3, true), &resumed_dir);
    let resumed_best = Run::load(&resumed_dir.join("best")).expect("best/ after resume");
    let got: Vec<_> = resumed_best.records().iter().map(learned).collect();
    assert_eq!(got, want, "a resumed run kept another best");

    // A run that stopped after a record and before its first checkpoint left
    // best/ and config.toml: a fresh run there replaces it, best/ included.
    let stale = tmp.path().join("stale");
    std::fs::create_dir_all(stale.join("best")).expect("mkdir");
    std::fs::copy(kept_dir.join("config.toml"), stale.join("config.toml")).expect("copy");
    for f in std::fs::read_dir(kept_dir.join("best")).expect("best/") {
        let f = f.expect("entry").path();
        if f.is_file() {
            std::fs::copy(&f, stale.join("best").join(f.file_name().expect("name"))).expect("copy");
        }
    }
    train_fresh(every(3, false), &stale);
    assert!(
        !stale.join("best").exists(),
        "a replaced run's best/ stayed"
    );
}
