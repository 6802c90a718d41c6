//! Diversity reward (Eq. 6): O(N·d) sufficient statistics vs the naive
//! O(N²·d) pairwise sum, d = 16, comparison set = the whole batch.

#![allow(missing_docs)] // criterion_group! generates undocumented items.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use onedemo_core::diversity::{kl_diversity, kl_diversity_pairwise};
use onedemo_core::gaussian::GaussianBatch;
use onedemo_core::seed::{Seeds, standard_normal, uniform};
use std::hint::black_box;

fn batch(n: usize, d: usize) -> GaussianBatch<f64> {
    let mut rng = Seeds::new(0).rng("bench");
    let mean = (0..n * d).map(|_| standard_normal(&mut rng)).collect();
    let var = (0..n * d).map(|_| uniform(&mut rng, 0.01, 10.0)).collect();
    GaussianBatch::new(d, mean, var).expect("valid batch")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("diversity_kl_d16");
    g.sample_size(10);
    for n in [100, 1_000, 10_000] {
        let b = batch(n, 16);
        g.bench_with_input(BenchmarkId::new("sufficient_stats", n), &b, |bench, b| {
            bench.iter(|| kl_diversity(black_box(b), black_box(b)))
        });
        g.bench_with_input(BenchmarkId::new("pairwise", n), &b, |bench, b| {
            bench.iter(|| kl_diversity_pairwise(black_box(b), black_box(b)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
