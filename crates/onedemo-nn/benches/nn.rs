//! onedemo-nn benchmarks: encoder throughput (T = 200, batch 20 and 250,
//! forward and forward+backward, burn and the fused encoder), one imitation step
//! (burn and fused), a batch-1 policy
//! forward, and the 3×64 MLP training step at batch 64 (the reference shape).
//! With `--features ndarray` the encoder and MLP benches also run on ndarray.

#![allow(missing_docs)] // criterion_group! generates undocumented items.

/// The allocator of the `onedemo` binary (crates/onedemo-cli/src/main.rs),
/// so the benches time what a run does.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::prelude::*;
use onedemo_nn::context_policy::ContextPolicyConfig;
use onedemo_nn::convert::{tensor2, tensor3};
use onedemo_nn::device::{CpuBackend, cpu_device};
use onedemo_nn::encoder::GaussianEncoderConfig;
use onedemo_nn::fused::encoder::{EncoderPass, FusedEncoder};
use onedemo_nn::fused::imitation::{FusedImitation, FusedImitationBatch};
use onedemo_nn::imitation::{ImitationBatch, ImitationConfig, ImitationLearner, euclidean_loss};
use onedemo_nn::mlp::MlpConfig;
use std::hint::black_box;

const OBS: usize = 12; // point-multi-goal
const ACT: usize = 2;
const T: usize = 200;

fn backends() -> Vec<(&'static str, CpuBackend)> {
    let mut v = vec![("flex", CpuBackend::Flex)];
    if cfg!(feature = "ndarray") {
        v.push(("ndarray", CpuBackend::NdArray));
    }
    v
}

fn encoder_throughput(c: &mut Criterion) {
    let mut g = c.benchmark_group("encoder_T200");
    g.sample_size(20);
    for (name, backend) in backends() {
        for batch in [20usize, 250] {
            g.throughput(Throughput::Elements(batch as u64));
            let data = vec![0.1f32; batch * T * (OBS + ACT)];
            let dev = cpu_device(backend, false).expect("device");
            let enc = GaussianEncoderConfig::new(OBS, ACT).init(&dev);
            let steps = tensor3(&data, [batch, T, OBS + ACT], &dev);
            let mask = tensor2(&vec![1.0; batch * T], batch, T, &dev);
            g.bench_function(BenchmarkId::new(format!("{name}/forward"), batch), |b| {
                b.iter(|| {
                    let p = enc.encode(black_box(steps.clone()), mask.clone());
                    p.mean.into_data()
                })
            });
            let adev = cpu_device(backend, true).expect("device");
            let enc = GaussianEncoderConfig::new(OBS, ACT).init(&adev);
            let steps = tensor3(&data, [batch, T, OBS + ACT], &adev);
            let mask = tensor2(&vec![1.0; batch * T], batch, T, &adev);
            g.bench_function(
                BenchmarkId::new(format!("{name}/forward_backward"), batch),
                |b| {
                    b.iter(|| {
                        let p = enc.encode(black_box(steps.clone()), mask.clone());
                        let loss = p.mean.sum() + p.var.log().sum();
                        loss.backward()
                    })
                },
            );
        }
    }
    // The fused encoder (onedemo_nn::fused::encoder) on the same data and loss.
    for batch in [20usize, 250] {
        g.throughput(Throughput::Elements(batch as u64));
        let data = vec![0.1f32; batch * T * (OBS + ACT)];
        let mask = vec![1.0f32; batch * T];
        let burn_enc = GaussianEncoderConfig::new(OBS, ACT).init(&Device::flex());
        let mut enc = FusedEncoder::from_burn(&burn_enc).expect("ReLU encoder");
        // Buffers kept between calls, as a training loop keeps them.
        let mut pass = EncoderPass::default();
        g.bench_function(BenchmarkId::new("fused/forward", batch), |b| {
            b.iter(|| {
                enc.encode_into(black_box(&data), &mask, batch, &mut pass)
                    .expect("sizes");
                pass.posterior.mean[0]
            })
        });
        let (mut d_mean, mut d_var) = (Vec::new(), Vec::new());
        g.bench_function(BenchmarkId::new("fused/forward_backward", batch), |b| {
            b.iter(|| {
                enc.forward_into(black_box(&data), &mask, batch, &mut pass)
                    .expect("sizes");
                // ∂/∂μ and ∂/∂σ² of Σ μ + Σ ln σ², the burn bench's loss.
                d_mean.clear();
                d_mean.resize(pass.posterior.mean.len(), 1.0);
                d_var.clear();
                d_var.extend(pass.posterior.var.iter().map(|v| v.recip()));
                enc.zero_grad();
                enc.backward(&pass, &d_mean, &d_var).expect("sizes");
            })
        });
    }
    g.finish();
}

fn imitation_step(c: &mut Criterion) {
    let dev = Device::flex().autodiff();
    let mut buffer = TrajectoryBuffer::new(100_000);
    for tr in random_trajectories() {
        buffer.push(tr).expect("push");
    }
    let mut rng = Seeds::new(0).rng("bench");
    let enc = GaussianEncoderConfig::new(OBS, ACT).init(&dev);
    let pol = ContextPolicyConfig::new(OBS, 16, ACT).init(&dev);
    let mut learner =
        ImitationLearner::new(enc, pol, ImitationConfig::new(), Seeds::new(0).rng("z"));
    c.bench_function("imitation_step_20x1_T200", |b| {
        b.iter(|| {
            let ids = buffer.sample_ids(20, &mut rng).expect("ids");
            let steps = buffer.sample_steps(&ids, &mut rng).expect("steps");
            let batch = ImitationBatch::from_buffer(
                &buffer,
                &steps,
                1,
                onedemo_nn::convert::EncoderReads::ALL,
                &dev,
            )
            .expect("batch");
            learner.step(&batch)
        })
    });
    // The fused step (onedemo_nn::fused::imitation) on the same kind of
    // batches: same sampling, same networks' shapes.
    let enc = GaussianEncoderConfig::new(OBS, ACT).init(&Device::flex());
    let pol = ContextPolicyConfig::new(OBS, 16, ACT).init(&Device::flex());
    let mut fused =
        FusedImitation::from_burn(&enc, &pol, ImitationConfig::new(), Seeds::new(0).rng("z"))
            .expect("default networks");
    c.bench_function("imitation_step_20x1_T200_fused", |b| {
        b.iter(|| {
            let ids = buffer.sample_ids(20, &mut rng).expect("ids");
            let steps = buffer.sample_steps(&ids, &mut rng).expect("steps");
            let batch = FusedImitationBatch::from_buffer(
                &buffer,
                &steps,
                1,
                onedemo_nn::convert::EncoderReads::ALL,
            )
            .expect("batch");
            fused.step(&batch).expect("fits")
        })
    });
    let pol = ContextPolicyConfig::new(OBS, 16, ACT).init(&Device::flex());
    let s = tensor2(&[0.1; OBS], 1, OBS, &Device::flex());
    let z = tensor2(&[0.1; 16], 1, 16, &Device::flex());
    c.bench_function("policy_forward_batch1", |b| {
        b.iter(|| onedemo_nn::convert::values(pol.forward(black_box(s.clone()), z.clone())))
    });
}

/// 50 random trajectories of the imitation bench's sizes.
fn random_trajectories() -> Vec<Trajectory> {
    let mut rng = Seeds::new(1).rng("data");
    (0..50)
        .map(|_| {
            Trajectory::new(TrajectoryParts {
                obs_dim: OBS,
                act_dim: ACT,
                observations: (0..(T + 1) * OBS)
                    .map(|_| onedemo_core::seed::uniform(&mut rng, -1.0, 1.0) as f32)
                    .collect(),
                actions: (0..T * ACT)
                    .map(|_| onedemo_core::seed::uniform(&mut rng, -1.0, 1.0) as f32)
                    .collect(),
                rewards: vec![0.0; T],
                terminated: false,
                truncated: true,
                task: Task::Empty,
            })
            .expect("valid")
        })
        .collect()
}

fn mlp_reference(c: &mut Criterion) {
    let mut g = c.benchmark_group("mlp_3x64_train_step_batch64");
    for (name, backend) in backends() {
        let dev = cpu_device(backend, true).expect("device");
        let mut mlp = MlpConfig::new(11, 3)
            .with_hidden(64)
            .with_layers(3)
            .init(&dev);
        let mut optim = AdamConfig::new().init();
        let x = tensor2(&vec![0.3; 64 * 11], 64, 11, &dev);
        let y = tensor2(&vec![0.1; 64 * 3], 64, 3, &dev);
        g.bench_function(name, |b| {
            b.iter(|| {
                let loss = euclidean_loss(mlp.forward(x.clone()), y.clone());
                let grads = GradientsParams::from_grads(loss.backward(), &mlp);
                mlp = optim.step(1e-3, mlp.clone(), grads);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, encoder_throughput, imitation_step, mlp_reference);
criterion_main!(benches);
