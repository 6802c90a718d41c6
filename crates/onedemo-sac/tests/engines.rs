//! The fused engine against the burn reference: the same weights and noise
//! give the same parameters after identical updates (issue 13), and the
//! fused engine's checkpoints resume exactly.

use onedemo_core::buffer::TransitionBatch;
use onedemo_core::seed::{Rng, Seeds, uniform};
use onedemo_sac::{Engine, Sac, SacConfig, SacParameters, Temperature};

/// A replay-like batch: Hopper's sizes (obs 11, act 3), some terminal rows.
fn batch(rows: usize, obs: usize, act: usize, rng: &mut Rng) -> TransitionBatch {
    let mut u =
        |n: usize, s: f64| -> Vec<f32> { (0..n).map(|_| uniform(rng, -s, s) as f32).collect() };
    TransitionBatch {
        obs: u(rows * obs, 2.0),
        actions: u(rows * act, 1.0),
        rewards: u(rows, 3.0),
        next_obs: u(rows * obs, 2.0),
        terminated: u(rows, 1.0)
            .into_iter()
            .map(|x| if x > 0.7 { 1.0 } else { 0.0 })
            .collect(),
    }
}

fn max_abs_diff(a: &SacParameters, b: &SacParameters) -> f32 {
    let flat = |p: &SacParameters| -> Vec<f32> {
        p.actor
            .iter()
            .chain(&p.critic)
            .chain(&p.target)
            .flatten()
            .copied()
            .chain([p.log_alpha])
            .collect()
    };
    let (x, y) = (flat(a), flat(b));
    assert_eq!(x.len(), y.len(), "same layout");
    x.iter()
        .zip(&y)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f32::max)
}

fn pair(config: SacConfig, seed: u64) -> (Sac, Sac) {
    let make = |engine| {
        Sac::new(
            11,
            3,
            SacConfig {
                engine,
                ..config.clone()
            },
            &Seeds::new(seed),
        )
    };
    (make(Engine::Burn), make(Engine::Fused))
}

/// Runs `updates` identical updates on both engines; returns the largest
/// parameter difference after each.
fn drift(config: SacConfig, updates: usize) -> Vec<f32> {
    let (mut burn, mut fused) = pair(config, 5);
    assert_eq!(
        burn.parameters(),
        fused.parameters(),
        "same initial weights"
    );
    let mut rng = Seeds::new(6).rng("batches");
    (0..updates)
        .map(|_| {
            let b = batch(64, 11, 3, &mut rng);
            let (sb, sf) = (burn.update(&b), fused.update(&b));
            let close = |x: f32, y: f32| (x - y).abs() <= 1e-4 * (1.0 + x.abs());
            assert!(close(sb.critic_loss, sf.critic_loss), "{sb:?} vs {sf:?}");
            assert!(close(sb.actor_loss, sf.actor_loss), "{sb:?} vs {sf:?}");
            assert!(close(sb.alpha_loss, sf.alpha_loss), "{sb:?} vs {sf:?}");
            assert!(close(sb.entropy, sf.entropy), "{sb:?} vs {sf:?}");
            assert!(close(sb.q_mean, sf.q_mean), "{sb:?} vs {sf:?}");
            assert!(close(sb.alpha, sf.alpha), "{sb:?} vs {sf:?}");
            max_abs_diff(&burn.parameters(), &fused.parameters())
        })
        .collect()
}

#[test]
fn one_update_gives_the_same_parameters_on_both_engines() {
    let d = drift(SacConfig::default(), 1);
    assert!(d[0] <= 1e-5, "max |Δθ| = {}", d[0]);
}

#[test]
fn twenty_updates_stay_within_summation_order_of_each_other() {
    // After the first step Adam's moments carry gradient magnitudes, so a
    // wrong gradient (not only a wrong sign) shows here.
    let d = drift(SacConfig::default(), 20);
    eprintln!("max |Δθ| per update: {d:?}");
    assert!(d.iter().all(|&x| x <= 1e-5), "{d:?}");
}

#[test]
fn fixed_temperature_and_a_larger_lr_agree_too() {
    let config = SacConfig {
        lr: 3e-3,
        temperature: Temperature::Fixed { alpha: 0.2 },
        ..SacConfig::default()
    };
    let d = drift(config, 10);
    assert!(d.iter().all(|&x| x <= 1e-4), "{d:?}");
}

#[test]
fn acting_is_the_same_on_both_engines() {
    let (mut burn, mut fused) = pair(SacConfig::default(), 8);
    let obs: Vec<f32> = (0..11).map(|k| (k as f32 * 0.6).sin()).collect();
    for deterministic in [true, false, false] {
        let (a, b) = (
            burn.act(&obs, deterministic),
            fused.act(&obs, deterministic),
        );
        assert!(
            a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6),
            "{a:?} vs {b:?}"
        );
    }
    let acts = vec![0.1f32, -0.5, 0.9];
    let (qa, qb) = (burn.q_values(&obs, &acts), fused.q_values(&obs, &acts));
    assert!((qa[0] - qb[0]).abs() < 1e-5, "{qa:?} vs {qb:?}");
}

#[test]
fn a_fused_checkpoint_resumes_exactly() {
    let config = SacConfig {
        engine: Engine::Fused,
        ..SacConfig::default()
    };
    let mut rng = Seeds::new(2).rng("batches");
    let batches: Vec<_> = (0..6).map(|_| batch(32, 11, 3, &mut rng)).collect();
    let mut straight = Sac::new(11, 3, config.clone(), &Seeds::new(3));
    let mut first = Sac::new(11, 3, config, &Seeds::new(3));
    for b in &batches[..3] {
        straight.update(b);
        first.update(b);
    }
    let dir = tempfile::tempdir().expect("tempdir");
    first.save(dir.path()).expect("save");
    let mut resumed = Sac::load(dir.path()).expect("load");
    assert_eq!(resumed.engine(), Engine::Fused);
    for b in &batches[3..] {
        assert_eq!(straight.update(b), resumed.update(b));
    }
    assert_eq!(straight.parameters(), resumed.parameters());
    // The networks are the same burnpack files the burn engine writes.
    for f in [
        "actor.bpk",
        "critic.bpk",
        "target.bpk",
        "log_alpha.bpk",
        "fused_adam.json",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    // Damaged optimizer state is a typed error, not a panic.
    std::fs::write(dir.path().join("fused_adam.json"), r#"{"steps":{"actor":1,"critic":1,"alpha":1},"actor":[],"critic":[],"log_alpha":{"m":[0],"v":[0]}}"#).expect("write");
    assert!(Sac::load(dir.path()).is_err());
}

#[test]
fn a_checkpoint_from_before_engines_loads_on_burn() {
    let config = SacConfig {
        engine: Engine::Burn,
        ..SacConfig::default()
    };
    let mut rng = Seeds::new(4).rng("batches");
    let b = batch(32, 11, 3, &mut rng);
    let mut sac = Sac::new(11, 3, config, &Seeds::new(4));
    sac.update(&b);
    let dir = tempfile::tempdir().expect("tempdir");
    sac.save(dir.path()).expect("save");
    // Remove the key, as a checkpoint written before it existed.
    let path = dir.path().join("sac.json");
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).expect("read")).expect("json");
    json["config"]
        .as_object_mut()
        .expect("config")
        .remove("engine")
        .expect("engine key");
    std::fs::write(&path, serde_json::to_vec(&json).expect("json")).expect("write");
    let mut old = Sac::load(dir.path()).expect("load");
    assert_eq!(old.engine(), Engine::Burn);
    assert_eq!(old.update(&b), sac.update(&b));
}

/// The rows of a row-major matrix of width `w` in `order`.
fn rows(v: &[f32], w: usize, order: &[usize]) -> Vec<f32> {
    order
        .iter()
        .flat_map(|&i| v[i * w..(i + 1) * w].to_vec())
        .collect()
}

#[test]
fn over_many_updates_the_engines_drift_apart_no_faster_than_rounding_does() {
    // Adam divides by √v, so parameters whose gradient is near zero turn
    // rounding differences into ±lr steps: any two f32 orders of the same
    // computation drift apart over many updates. The control is burn against
    // itself on row-reversed batches with row-reversed noise (the same
    // update in exact arithmetic, another summation order).
    let (n, rows_per, act) = (1000, 64, 3);
    let (mut burn, mut fused) = pair(SacConfig::default(), 5);
    let (mut control, _) = pair(SacConfig::default(), 5);
    let mut rng = Seeds::new(6).rng("batches");
    let mut noise = Seeds::new(6).rng("noise");
    let reversed: Vec<usize> = (0..rows_per).rev().collect();
    for _ in 0..n {
        let b = batch(rows_per, 11, act, &mut rng);
        let mut eps = || -> Vec<f32> {
            (0..rows_per * act)
                .map(|_| onedemo_core::seed::standard_normal(&mut noise) as f32)
                .collect()
        };
        let (e1, e2) = (eps(), eps());
        burn.update_with_noise(&b, &e1, &e2);
        fused.update_with_noise(&b, &e1, &e2);
        let flipped = TransitionBatch {
            obs: rows(&b.obs, 11, &reversed),
            actions: rows(&b.actions, act, &reversed),
            rewards: rows(&b.rewards, 1, &reversed),
            next_obs: rows(&b.next_obs, 11, &reversed),
            terminated: rows(&b.terminated, 1, &reversed),
        };
        control.update_with_noise(
            &flipped,
            &rows(&e1, act, &reversed),
            &rows(&e2, act, &reversed),
        );
    }
    let engines = max_abs_diff(&burn.parameters(), &fused.parameters());
    let rounding = max_abs_diff(&burn.parameters(), &control.parameters());
    eprintln!(
        "after {n} updates: burn vs fused {engines:e}, burn vs reversed-rows burn {rounding:e}"
    );
    assert!(rounding > 0.0, "the control must differ in rounding");
    assert!(engines <= 10.0 * rounding, "{engines} vs {rounding}");
}

/// The lockstep diagnostic (issue 24, `onedemo_sac::shadow`): a shadow on the
/// other engine follows the primary's updates and acting to rounding; one on
/// the same engine and settings is bit-identical (so any divergence it shows
/// on a real run is the engines' arithmetic, not the harness).
#[test]
fn a_shadow_follows_the_primary_and_records_its_divergence() {
    use onedemo_sac::{ShadowConfig, ShadowError};
    let seeds = Seeds::new(9);
    // burn drives, as in the diagnostic's runs.
    let config = SacConfig {
        engine: Engine::Burn,
        ..SacConfig::default()
    };
    let mut rng = Seeds::new(10).rng("batches");
    let batches: Vec<_> = (0..12).map(|_| batch(32, 11, 3, &mut rng)).collect();
    let obs: Vec<f32> = (0..11).map(|k| (k as f32 * 0.4).cos()).collect();
    for (shadow_engine, every) in [(Engine::Fused, 1), (Engine::Burn, 4)] {
        let mut sac = Sac::new(11, 3, config.clone(), &seeds);
        let mut alone = Sac::new(11, 3, config.clone(), &seeds);
        let shadow = ShadowConfig {
            engine: shadow_engine,
            tau: config.tau,
            every,
        };
        assert!(matches!(
            sac.attach_shadow(shadow, &Seeds::new(11)),
            Err(ShadowError::Invalid(_))
        ));
        sac.attach_shadow(shadow, &seeds).expect("attach");
        for b in &batches {
            sac.act(&obs, false);
            alone.act(&obs, false);
            // The shadow changes nothing the primary computes.
            assert_eq!(sac.update(b), alone.update(b));
        }
        assert_eq!(sac.parameters(), alone.parameters());
        let log = sac.take_shadow_log();
        assert_eq!(log.len(), 12 / every as usize, "{log:?}");
        assert_eq!(log.last().map(|d| d.update), Some(12));
        assert!(sac.take_shadow_log().is_empty(), "taken once");
        for d in &log {
            if shadow_engine == Engine::Burn {
                assert_eq!(d.max_abs, 0.0, "{d:?}");
                assert_eq!(d.action_diff, 0.0, "{d:?}");
            } else {
                assert!(d.max_abs < 1e-5, "{d:?}");
                assert!(d.action_diff < 1e-5, "{d:?}");
                assert!((d.critic_loss - d.shadow_critic_loss).abs() < 1e-4, "{d:?}");
            }
        }
        if shadow_engine == Engine::Fused {
            // Not a copy: the other engine's summation order shows.
            assert!(log.iter().any(|d| d.max_abs > 0.0), "{log:?}");
        }
        assert_eq!(
            sac.attach_shadow(shadow, &seeds),
            Err(ShadowError::AfterUpdates(12))
        );
    }
    let mut sac = Sac::new(11, 3, config.clone(), &seeds);
    let zero = ShadowConfig {
        engine: Engine::Fused,
        tau: config.tau,
        every: 0,
    };
    assert!(matches!(
        sac.attach_shadow(zero, &seeds),
        Err(ShadowError::Invalid(_))
    ));
}
