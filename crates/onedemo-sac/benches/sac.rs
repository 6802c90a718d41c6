//! SAC benchmarks: `Sac::update` at batch 64 with Hopper's sizes (obs 11,
//! act 3) and Table 1's networks; and whole training episodes (collection +
//! one update per env step) on point-multi-goal, for env steps per second.

#![allow(missing_docs)] // criterion_group! generates undocumented items.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::prelude::*;
use onedemo_core::seed::uniform;
use onedemo_sac::{RlTrainer, Sac, SacConfig};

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
    let seeds = Seeds::new(1);
    let mut sac = Sac::new(obs, act, SacConfig::default(), &seeds);
    let mut batch_rng = seeds.rng("replay");
    c.bench_function("sac_update_batch64_obs11_act3", |b| {
        b.iter(|| {
            let batch = buffer
                .sample_transitions(64, &mut batch_rng)
                .expect("batch");
            sac.update(&batch)
        })
    });
}

fn training_episode(c: &mut Criterion) {
    let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
    let spec = env.spec().clone();
    let seeds = Seeds::new(2);
    let sac = Sac::new(spec.obs_dim, spec.act_dim, SacConfig::default(), &seeds);
    let mut trainer = RlTrainer::new(sac, seeds);
    // Past the random warm-up, so every episode updates once per step.
    trainer.episode(env.as_mut()).expect("warm-up");
    let mut g = c.benchmark_group("rl_episode_point_multi_goal");
    g.sample_size(10);
    g.throughput(Throughput::Elements(spec.horizon as u64));
    g.bench_function("200_steps_200_updates", |b| {
        b.iter(|| trainer.episode(env.as_mut()).expect("episode"))
    });
    g.finish();
}

criterion_group!(benches, update, training_episode);
criterion_main!(benches);
