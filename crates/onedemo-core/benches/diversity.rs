//! Diversity reward (Eq. 6): O(N·d) sufficient statistics vs the naive
//! O(N²·d) pairwise sum, d = 16, comparison set = the whole batch; the kNN
//! reward (exact search, k = 12) and the prefix reward of Eqs. 7–8 beside
//! them, measured in the same run.

#![allow(missing_docs)] // criterion_group! generates undocumented items.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use onedemo_core::diversity::{kl_diversity, kl_diversity_pairwise};
use onedemo_core::gaussian::GaussianBatch;
use onedemo_core::knn::{KnnDistance, knn_diversity};
use onedemo_core::prefix::{prefix_kl_diversity, prefix_products};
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
    for n in [100, 1_000] {
        let b = batch(n, 16);
        let own: Vec<Option<usize>> = (0..n).map(Some).collect();
        for (name, kind) in [
            ("knn12_kl", KnnDistance::Kl),
            ("knn12_euclidean", KnnDistance::Euclidean),
        ] {
            g.bench_with_input(BenchmarkId::new(name, n), &b, |bench, b| {
                bench.iter(|| knn_diversity(black_box(b), black_box(b), &own, 12, kind))
            });
        }
    }
    g.finish();

    // Eqs. 7–8 on a buffer of point-task size: N trajectories × T = 200 steps.
    let mut p = c.benchmark_group("prefix_kl_d16_t200");
    p.sample_size(10);
    for n in [50, 250] {
        let prefixes: Vec<GaussianBatch<f64>> = (0..n)
            .map(|i| {
                let mut rng = Seeds::new(i as u64).rng("factors");
                let mean = (0..200 * 16).map(|_| standard_normal(&mut rng)).collect();
                let var = (0..200 * 16)
                    .map(|_| uniform(&mut rng, 0.1, 10.0))
                    .collect();
                prefix_products(&GaussianBatch::new(16, mean, var).expect("factors"))
                    .expect("prefixes")
            })
            .collect();
        let all: Vec<usize> = (0..n).collect();
        p.bench_with_input(BenchmarkId::new("all_steps", n), &prefixes, |bench, pr| {
            bench.iter(|| prefix_kl_diversity(black_box(pr), &all))
        });
    }
    p.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
