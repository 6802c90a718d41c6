//! Issue 24's lockstep diagnostic on a real run: the default `onedemo train`
//! path (or any config), its explorer's SAC on one engine driving the run, a
//! shadow copy on another engine (or the same engine with τ moved by a few
//! ulps: the rounding control) fed the identical batches and noise. Writes
//! the parameter divergence per update as CSV.
//!
//! ```sh
//! cargo run --release -p onedemo-train --example lockstep -- \
//!     --primary burn --shadow fused --seed 0 --out lockstep-burn-fused.csv
//! cargo run --release -p onedemo-train --example lockstep -- \
//!     --primary burn --shadow burn --shadow-tau 0.005000001 --seed 0 --out control.csv
//! ```
//! Flags: `--config FILE` (default: the built-in point-multi-goal config),
//! `--set KEY=VALUE` (repeatable, as `onedemo train`), `--iterations N`,
//! `--every K` (record every K-th update, default 10), `--eval` (score the
//! primary's One-Demo agent at the end), `--imitation-shadow` (also a fused
//! copy of E and π following the burn BC step: OUT.imitation.csv),
//! `--imitation-control-lr LR` (that copy is a burn learner with π's learning
//! rate LR instead: the rounding control, e.g. 0.0010000001).
use onedemo_sac::{Engine, ShadowConfig};
use onedemo_train::config::{TrainConfig, default_config};
use onedemo_train::run::Run;
use std::io::Write;

fn engine(name: &str) -> Engine {
    match name {
        "burn" => Engine::Burn,
        "fused" => Engine::Fused,
        other => panic!("unknown engine {other:?} (burn or fused)"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut primary = Engine::Burn;
    let mut shadow = Engine::Fused;
    let mut shadow_tau: Option<f64> = None;
    let mut seed = 0u64;
    let mut iterations: Option<usize> = None;
    let mut every = 10u64;
    let mut out = String::from("lockstep.csv");
    let mut config_path: Option<String> = None;
    let mut overrides: Vec<String> = Vec::new();
    let mut eval = false;
    let mut imitation_shadow = false;
    let mut imitation_control: Option<f64> = None;
    let mut it = args.into_iter();
    while let Some(flag) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| panic!("{flag} needs a value"));
        match flag.as_str() {
            "--primary" => primary = engine(&value()),
            "--shadow" => shadow = engine(&value()),
            "--shadow-tau" => shadow_tau = Some(value().parse().expect("--shadow-tau")),
            "--seed" => seed = value().parse().expect("--seed"),
            "--iterations" => iterations = Some(value().parse().expect("--iterations")),
            "--every" => every = value().parse().expect("--every"),
            "--out" => out = value(),
            "--config" => config_path = Some(value()),
            "--set" => overrides.push(value()),
            "--eval" => eval = true,
            "--imitation-shadow" => imitation_shadow = true,
            "--imitation-control-lr" => {
                imitation_shadow = true;
                imitation_control = Some(value().parse().expect("--imitation-control-lr"));
            }
            other => panic!("unknown flag {other}"),
        }
    }
    let base = match &config_path {
        Some(p) => TrainConfig::load(std::path::Path::new(p)).expect("config"),
        None => default_config("point-multi-goal")
            .expect("built-in config")
            .expect("point-multi-goal has a built-in config"),
    };
    let mut config = base.with_overrides(&overrides).expect("--set");
    config.seed = seed;
    config.sac.engine = primary;
    if let Some(n) = iterations {
        config.iterations = n;
    }
    let tau = shadow_tau.unwrap_or(config.sac.tau);
    let mut run = Run::new(config).expect("run");
    run.attach_sac_shadow(ShadowConfig {
        engine: shadow,
        tau,
        every,
    })
    .expect("shadow");
    let mut imitation_file = imitation_shadow.then(|| {
        run.attach_imitation_shadow(imitation_control)
            .expect("imitation shadow");
        let mut f = std::io::BufWriter::new(
            std::fs::File::create(format!("{out}.imitation.csv")).expect("--out"),
        );
        writeln!(f, "iteration,step,encoder_rel,policy_rel,loss,shadow_loss").expect("write");
        f
    });
    let mut file = std::io::BufWriter::new(std::fs::File::create(&out).expect("--out"));
    writeln!(
        file,
        "iteration,update,max_abs,actor_rel,critic_rel,target_rel,log_alpha_diff,critic_loss,shadow_critic_loss,actor_loss,shadow_actor_loss,action_diff"
    )
    .expect("write");
    let start = std::time::Instant::now();
    while !run.finished() {
        run.iterate().expect("iteration");
        if let Some(f) = &mut imitation_file {
            for d in run.take_imitation_shadow_log() {
                writeln!(
                    f,
                    "{},{},{:e},{:e},{},{}",
                    run.iterations_done(),
                    d.step,
                    d.encoder_rel,
                    d.policy_rel,
                    d.loss,
                    d.shadow_loss
                )
                .expect("write");
            }
        }
        let log = run.take_sac_shadow_log();
        for d in &log {
            writeln!(
                file,
                "{},{},{:e},{:e},{:e},{:e},{:e},{},{},{},{},{:e}",
                run.iterations_done(),
                d.update,
                d.max_abs,
                d.actor_rel,
                d.critic_rel,
                d.target_rel,
                d.log_alpha_diff,
                d.critic_loss,
                d.shadow_critic_loss,
                d.actor_loss,
                d.shadow_actor_loss,
                d.action_diff
            )
            .expect("write");
        }
        if let Some(d) = log.last() {
            eprintln!(
                "iteration {:>3} update {:>6}: max |Δθ| {:.3e}, actor {:.3e}, critic {:.3e} ({:.0} s)",
                run.iterations_done(),
                d.update,
                d.max_abs,
                d.actor_rel,
                d.critic_rel,
                start.elapsed().as_secs_f64()
            );
        }
    }
    file.flush().expect("write");
    if let Some(f) = &mut imitation_file {
        f.flush().expect("write");
    }
    if eval {
        let r = run.record_evaluation().expect("evaluation");
        println!(
            "primary {primary:?}: One-Demo normalised {:.3} (hindsight {:.3})",
            r.one_demo_normalised, r.hindsight_normalised
        );
    }
}
