//! µs per env step for each pure-Rust task, under a fixed action sequence.
//! An episode is reset whenever it ends (the reset cost is amortised in).

#![allow(missing_docs)] // criterion_group! generates undocumented items.

use criterion::{Criterion, criterion_group, criterion_main};
use onedemo_core::prelude::*;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("env_step");
    for e in onedemo_envs::list() {
        let id = e.spec.id.clone();
        let mut env = onedemo_envs::make(&id, None).expect("make");
        let mut policy = RandomPolicy::new(Seeds::new(0).rng("bench"));
        let mut obs = env.reset(0, None).expect("reset");
        let mut a = vec![0.0; e.spec.act_dim];
        let mut seed = 0;
        g.bench_function(&id, |b| {
            b.iter(|| {
                policy.act(&obs, &mut a);
                let s = env.step(black_box(&a)).expect("step");
                obs = if s.terminated || s.truncated {
                    seed += 1;
                    env.reset(seed, None).expect("reset")
                } else {
                    s.obs
                };
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
