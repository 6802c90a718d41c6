//! Algorithm 1 with the real components: a few iterations at tiny sizes on
//! point-multi-goal are deterministic for a fixed seed.

use burn::prelude::*;
use onedemo_core::algorithm::{LoopConfig, LoopStreams, iteration};
use onedemo_core::prelude::*;
use onedemo_nn::context_policy::ContextPolicyConfig;
use onedemo_nn::encoder::GaussianEncoderConfig;
use onedemo_nn::imitation::{ImitationConfig, ImitationLearner};
use onedemo_nn::imitator::GaussianImitator;
use onedemo_nn::init::seeded;
use onedemo_nn::trajectory_encoder::TrajectoryEncoder;
use onedemo_sac::{Sac, SacConfig};

fn run(seed: u64) -> Vec<(f64, f64)> {
    let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
    let spec = env.spec().clone();
    let seeds = Seeds::new(seed);
    let sac_config = SacConfig {
        hidden: 16,
        layers: 2,
        batch_size: 16,
        ..SacConfig::default()
    };
    let schedule = sac_config.schedule();
    let mut sac = Sac::new(spec.obs_dim, spec.act_dim, sac_config, &seeds.child("sac"));
    let device = Device::flex().autodiff();
    let mut init = seeds.rng("imitation-init");
    let encoder = TrajectoryEncoder::Gaussian(seeded(
        GaussianEncoderConfig::new(spec.obs_dim, spec.act_dim)
            .with_latent(4)
            .with_hidden(16)
            .init(&device),
        &mut init,
    ));
    let policy = seeded(
        ContextPolicyConfig::new(spec.obs_dim, 4, spec.act_dim)
            .with_hidden(16)
            .init(&device),
        &mut init,
    );
    let mut imitator = GaussianImitator {
        learner: ImitationLearner::new(
            encoder,
            policy,
            ImitationConfig::new(),
            seeds.rng("z-noise"),
        ),
        device,
        reads: onedemo_nn::convert::EncoderReads::ALL,
        fused: None,
        shadow: None,
    };
    let mut buffer = TrajectoryBuffer::new(50_000);
    let mut streams = LoopStreams::new(&seeds);
    let config = LoopConfig {
        trajectories_per_iteration: 3,
        imitation_steps: 5,
        ..LoopConfig::default()
    };
    (0..3)
        .map(|_| {
            let r = iteration(
                env.as_mut(),
                &mut sac,
                &mut imitator,
                &mut buffer,
                &mut streams,
                &config,
                &schedule,
            )
            .expect("iteration");
            assert_eq!(r.env_steps, 3 * spec.horizon);
            assert!(r.imitation_loss.is_finite() && r.reward_max > 0.0);
            (r.imitation_loss, r.reward_mean)
        })
        .collect()
}

#[test]
fn a_short_real_run_is_deterministic_for_a_fixed_seed() {
    let a = run(7);
    let b = run(7);
    let c = run(8);
    assert_eq!(a, b);
    assert_ne!(a, c);
}
