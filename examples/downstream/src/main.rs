//! onedemo's crates from another project: step an env (onedemo-envs),
//! read a demonstration (onedemo-core), train the Gaussian-factor encoder E
//! and π(s, z) by behavioural cloning on a small buffer (onedemo-nn, the
//! paper's Alg. 1 lines 5–10), then encode the demo and act with
//! π(s, z_demo) in the env (the paper's test time).

use burn::prelude::*;
use onedemo_core::prelude::*;
use onedemo_nn::context_policy::{ContextPolicy, ContextPolicyConfig};
use onedemo_nn::convert::{EncoderReads, tensor2, values};
use onedemo_nn::encoder::GaussianEncoderConfig;
use onedemo_nn::imitation::{ImitationBatch, ImitationConfig, ImitationLearner};
use std::path::Path;

/// π(s, z) with z fixed for the episode.
struct Actor<'a> {
    policy: &'a ContextPolicy,
    z: Vec<f32>,
}

impl Policy for Actor<'_> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let dev = Device::flex();
        let a = self.policy.forward(
            tensor2(obs, 1, obs.len(), &dev),
            tensor2(&self.z, 1, self.z.len(), &dev),
        );
        action.copy_from_slice(&values(a));
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut env = onedemo_envs::make("point-multi-goal", None)?;
    let spec = env.spec().clone();
    let demos = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/demos/point-multi-goal");
    let demo = Demonstration::load(&demos.join("demo_002.json"), Some(&spec))?;
    println!("{}: demo of task {:?}, score {:.3}", spec.id, demo.trajectory.task(), demo.meta.score);

    // A small buffer B: the expert's episodes of every goal (a stand-in for
    // an explorer's data; the point is the crates' API, not the method).
    let mut expert = onedemo_envs::expert(&spec.id)?;
    let mut buffer = TrajectoryBuffer::new(100_000);
    for seed in 0..40 {
        let episode = rollout(env.as_mut(), &mut expert, 10_000 + seed, None)?;
        buffer.push(episode.trajectory)?;
    }
    let train = Device::flex().autodiff();
    let (obs_dim, act_dim, latent) = (spec.obs_dim, spec.act_dim, 8);
    let mut learner = ImitationLearner::new(
        GaussianEncoderConfig::new(obs_dim, act_dim).with_latent(latent).init(&train),
        ContextPolicyConfig::new(obs_dim, latent, act_dim).init(&train),
        ImitationConfig::new(),
        Seeds::new(0).rng("z-noise"),
    );
    let mut rng = Seeds::new(0).rng("minibatch");
    let mut loss = f32::NAN;
    for _ in 0..2000 {
        let ids = buffer.sample_ids(16, &mut rng)?;
        let steps = buffer.sample_steps(&ids, &mut rng)?;
        let batch = ImitationBatch::from_buffer(&buffer, &steps, 1, EncoderReads::ALL, &train)?;
        loss = learner.step(&batch);
    }
    println!("BC loss after 2000 steps: {loss:.4}");

    // Test time: z = E(demo)'s posterior mean, then π(s, z) from a new start.
    let encoder = learner.encoder.valid();
    let policy = learner.policy.valid();
    let post = encoder.encode_trajectories(&[&demo.trajectory], EncoderReads::ALL, &Device::flex());
    let mut actor = Actor { policy: &policy, z: values(post.mean) };
    let episode = rollout(env.as_mut(), &mut actor, 777, Some(demo.trajectory.task()))?;
    let score = episode.trajectory.score(spec.metric);
    println!("π(s, z_demo) from seed 777: {} {score:.3}", spec.metric.name());
    Ok(())
}
