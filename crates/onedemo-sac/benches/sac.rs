//! SAC benchmarks: `Sac::update` at batch 64 with Hopper's sizes (obs 11,
//! act 3) and Table 1's networks; and whole training episodes (collection +
//! one update per env step) on point-multi-goal, for env steps per second.
//! Each on both engines in the same run (`burn`, the reference, and
//! `fused`), so their ratio is measured side by side.

#![allow(missing_docs)] // criterion_group! generates undocumented items.

/// The allocator of the `onedemo` binary (crates/onedemo-cli/src/main.rs),
/// so the benches time what a run does.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::prelude::*;
use onedemo_core::seed::uniform;
use onedemo_sac::{Engine, RlTrainer, Sac, SacConfig};

const ENGINES: [(&str, Engine); 2] = [("burn", Engine::Burn), ("fused", Engine::Fused)];

fn config(engine: Engine) -> SacConfig {
    SacConfig {
        engine,
        ..SacConfig::default()
    }
}

fn update(c: &mut Criterion) {
    let (obs, act, t) = (11, 3, 100);
    let mut rng = Seeds::new(0).rng("data");
    let mut buffer = TrajectoryBuffer::new(50_000);
    for _ in 0..100 {
        let tr = Trajectory::new(TrajectoryParts {
            obs_dim: obs,
            act_dim: act,
            observations: (0..(t + 1) * obs)
                .map(|_| uniform(&mut rng, -1.0, 1.0) as f32)
                .collect(),
            actions: (0..t * act)
                .map(|_| uniform(&mut rng, -1.0, 1.0) as f32)
                .collect(),
            rewards: (0..t)
                .map(|_| uniform(&mut rng, -1.0, 1.0) as f32)
                .collect(),
            terminated: false,
            truncated: true,
            task: Task::Empty,
        })
        .expect("valid");
        buffer.push(tr).expect("push");
    }
    let mut g = c.benchmark_group("sac_update_batch64_obs11_act3");
    for (name, engine) in ENGINES {
        let seeds = Seeds::new(1);
        let mut sac = Sac::new(obs, act, config(engine), &seeds);
        let mut batch_rng = seeds.rng("replay");
        g.bench_function(name, |b| {
            b.iter(|| {
                let batch = buffer
                    .sample_transitions(64, &mut batch_rng)
                    .expect("batch");
                sac.update(&batch)
            })
        });
    }
    g.finish();
}

fn training_episode(c: &mut Criterion) {
    let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
    let spec = env.spec().clone();
    let mut g = c.benchmark_group("rl_episode_point_multi_goal_200_steps_200_updates");
    g.sample_size(10);
    g.throughput(Throughput::Elements(spec.horizon as u64));
    for (name, engine) in ENGINES {
        let seeds = Seeds::new(2);
        let sac = Sac::new(spec.obs_dim, spec.act_dim, config(engine), &seeds);
        let mut trainer = RlTrainer::new(sac, seeds);
        // Past the random warm-up, so every episode updates once per step.
        trainer.episode(env.as_mut()).expect("warm-up");
        g.bench_function(name, |b| {
            b.iter(|| trainer.episode(env.as_mut()).expect("episode"))
        });
    }
    g.finish();
}

criterion_group!(benches, update, training_episode);
criterion_main!(benches);
