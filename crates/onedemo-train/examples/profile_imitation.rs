//! Times individual imitation steps on a buffer of random point-multi-goal
//! trajectories (a profiling aid).
use burn::prelude::*;
use onedemo_core::prelude::*;
use onedemo_nn::context_policy::ContextPolicyConfig;
use onedemo_nn::encoder::GaussianEncoderConfig;
use onedemo_nn::imitation::{ImitationBatch, ImitationConfig, ImitationLearner};
use onedemo_nn::init::seeded;

fn main() {
    let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
    let spec = env.spec().clone();
    let seeds = Seeds::new(0);
    let mut buffer = TrajectoryBuffer::new(50_000);
    let mut policy = RandomPolicy::new(seeds.rng("a"));
    for i in 0..40 {
        buffer
            .push(
                rollout(env.as_mut(), &mut policy, i, None)
                    .expect("rollout")
                    .trajectory,
            )
            .expect("push");
    }
    let device = Device::flex().autodiff();
    let mut init = seeds.rng("init");
    let enc = onedemo_nn::trajectory_encoder::TrajectoryEncoder::Gaussian(seeded(
        GaussianEncoderConfig::new(spec.obs_dim, spec.act_dim).init(&device),
        &mut init,
    ));
    let pol = seeded(
        ContextPolicyConfig::new(spec.obs_dim, 16, spec.act_dim).init(&device),
        &mut init,
    );
    let mut learner = ImitationLearner::new(enc, pol, ImitationConfig::new(), seeds.rng("z"));
    let mut rng = seeds.rng("mb");
    for k in 0..40 {
        let t = std::time::Instant::now();
        let ids = buffer.sample_ids(20, &mut rng).expect("ids");
        let steps = buffer.sample_steps(&ids, &mut rng).expect("steps");
        let batch = ImitationBatch::from_buffer(
            &buffer,
            &steps,
            1,
            onedemo_nn::convert::EncoderReads::ALL,
            &device,
        )
        .expect("batch");
        let t1 = t.elapsed();
        let loss = learner.step(&batch);
        println!(
            "step {k}: batch {:?} total {:?} loss {loss}",
            t1,
            t.elapsed()
        );
    }
}
