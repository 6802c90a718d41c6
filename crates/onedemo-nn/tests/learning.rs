//! Tests that learn, on a synthetic buffer whose actions depend on a hidden
//! per-trajectory variable c: only an encoder that reads the trajectory can
//! tell π(s, z) which c applies, so One-Demo's learner must beat the
//! context-free BC policy (proving z carries information).

use burn::prelude::*;
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::prelude::*;
use onedemo_core::seed::uniform;
use onedemo_nn::context::ContextEncoder;
use onedemo_nn::context_policy::{BcPolicyConfig, Conditioning, ContextPolicyConfig};
use onedemo_nn::encoder::GaussianEncoderConfig;
use onedemo_nn::gru_encoder::GruEncoderConfig;
use onedemo_nn::imitation::{ImitationBatch, ImitationConfig, ImitationLearner, euclidean_loss};
use onedemo_nn::init::seeded;
use onedemo_nn::last_obs_encoder::LastObsEncoderConfig;
use onedemo_nn::vae_encoder::VaeEncoderConfig;

const T: usize = 10;
const OBS: usize = 2;
const ACT: usize = 2;
const ROWS: usize = 5;

/// 60 trajectories: a_k = clip([c + 0.3 s_x, −c + 0.3 s_y]), s_{k+1} = s_k + 0.1 a_k,
/// c ~ U(−0.8, 0.8) hidden per trajectory.
fn synthetic_buffer() -> TrajectoryBuffer {
    let mut rng = Seeds::new(5).rng("synthetic");
    let mut buffer = TrajectoryBuffer::new(10_000);
    for _ in 0..60 {
        let c = uniform(&mut rng, -0.8, 0.8) as f32;
        let mut s = [
            uniform(&mut rng, -0.5, 0.5) as f32,
            uniform(&mut rng, -0.5, 0.5) as f32,
        ];
        let (mut obs, mut act) = (s.to_vec(), vec![]);
        for _ in 0..T {
            let a = [
                (c + 0.3 * s[0]).clamp(-0.95, 0.95),
                (-c + 0.3 * s[1]).clamp(-0.95, 0.95),
            ];
            s = [s[0] + 0.1 * a[0], s[1] + 0.1 * a[1]];
            act.extend(a);
            obs.extend(s);
        }
        let tr = Trajectory::new(TrajectoryParts {
            obs_dim: OBS,
            act_dim: ACT,
            observations: obs,
            actions: act,
            rewards: vec![0.0; T],
            terminated: false,
            truncated: true,
            task: Task::Empty,
        })
        .expect("valid");
        buffer.push(tr).expect("push");
    }
    buffer
}

fn batch(buffer: &TrajectoryBuffer, rng: &mut Rng, device: &Device) -> ImitationBatch {
    let ids = buffer.sample_ids(20, rng).expect("ids");
    let repeated: Vec<_> = ids
        .iter()
        .flat_map(|id| std::iter::repeat_n(*id, ROWS))
        .collect();
    let steps = buffer.sample_steps(&repeated, rng).expect("steps");
    ImitationBatch::from_buffer(buffer, &steps, ROWS, None, device).expect("batch")
}

/// Every (s_k, a_k) of every trajectory, grouped by trajectory.
fn full_batch(buffer: &TrajectoryBuffer, device: &Device) -> ImitationBatch {
    let mut ids = vec![];
    let mut obs = vec![];
    let mut act = vec![];
    for (id, tr) in buffer.iter() {
        for k in 0..tr.len() {
            ids.push(id);
            obs.extend_from_slice(tr.obs(k));
            act.extend_from_slice(tr.action(k));
        }
    }
    let steps = onedemo_core::buffer::StepBatch {
        step: (0..ids.len()).map(|i| i % T).collect(),
        trajectory: ids,
        obs,
        actions: act,
    };
    ImitationBatch::from_buffer(buffer, &steps, T, None, device).expect("batch")
}

/// Trains E and π from weights drawn from a fixed stream (burn's own
/// generator is shared by parallel test threads), so each test is repeatable.
fn train<E: ContextEncoder>(encoder: E, conditioning: Conditioning, steps: usize) -> f32 {
    let device = Device::flex().autodiff();
    let buffer = synthetic_buffer();
    let mut init = Seeds::new(11).rng("init");
    let encoder = seeded(encoder, &mut init);
    let policy = seeded(
        ContextPolicyConfig::new(OBS, encoder.latent_dim(), ACT)
            .with_conditioning(conditioning)
            .init(&device),
        &mut init,
    );
    let mut learner = ImitationLearner::new(
        encoder,
        policy,
        ImitationConfig::new(),
        Seeds::new(12).rng("z"),
    );
    let mut rng = Seeds::new(1).rng("minibatch");
    for _ in 0..steps {
        learner.step(&batch(&buffer, &mut rng, &device));
    }
    // Evaluate with the deterministic context on the whole buffer.
    let mut eval = ImitationLearner::new(
        learner.encoder.valid(),
        learner.policy.valid(),
        ImitationConfig::new().with_sample_z(false),
        Seeds::new(0).rng("unused"),
    );
    eval.loss(&full_batch(&buffer, &Device::flex()))
        .into_scalar::<f32>()
}

fn bc_loss(steps: usize) -> f32 {
    let device = Device::flex().autodiff();
    let buffer = synthetic_buffer();
    let policy = seeded(
        BcPolicyConfig::new(OBS, ACT).init(&device),
        &mut Seeds::new(2).rng("init"),
    );
    let mut learner = onedemo_nn::imitation::BcLearner::new(policy, 1e-3);
    let mut rng = Seeds::new(1).rng("minibatch");
    for _ in 0..steps {
        let b = batch(&buffer, &mut rng, &device);
        learner.step(b.obs, b.actions);
    }
    let full = full_batch(&buffer, &Device::flex());
    euclidean_loss(learner.policy.valid().forward(full.obs), full.actions).into_scalar::<f32>()
}

fn gaussian(device_seed: u64) -> onedemo_nn::encoder::GaussianEncoder {
    let device = Device::flex().autodiff();
    device.seed(device_seed);
    GaussianEncoderConfig::new(OBS, ACT).init(&device)
}

#[test]
fn one_demo_learner_beats_context_free_bc() {
    let bc = bc_loss(600);
    let ours = train(gaussian(3), Conditioning::Concat, 600);
    eprintln!("BC loss {bc:.4}, context learner loss {ours:.4}");
    // π(s) can only guess c from where s has drifted to: measured ~0.18.
    assert!(bc > 0.1, "BC loss {bc}");
    assert!(ours < 0.05, "context learner loss {ours}");
    assert!(ours < 0.2 * bc);
}

#[test]
fn every_conditioning_learns_the_hidden_variable() {
    for c in [Conditioning::Net, Conditioning::Cbn] {
        let loss = train(gaussian(4), c, 600);
        eprintln!("{c:?}: {loss:.4}");
        assert!(loss < 0.08, "{c:?} loss {loss}");
    }
}

#[test]
fn every_baseline_encoder_learns_the_hidden_variable() {
    let device = Device::flex().autodiff();
    device.seed(6);
    let gru = train(
        GruEncoderConfig::new(OBS + ACT).init(&device),
        Conditioning::Concat,
        600,
    );
    let vae = train(
        VaeEncoderConfig::new(OBS + ACT).init(&device),
        Conditioning::Concat,
        600,
    );
    let last = train(
        LastObsEncoderConfig::new(OBS).init(&device),
        Conditioning::Concat,
        600,
    );
    eprintln!("GRU {gru:.4}, VAE {vae:.4}, last-obs {last:.4}");
    assert!(gru < 0.08, "GRU loss {gru}");
    assert!(vae < 0.08, "VAE loss {vae}");
    assert!(last < 0.1, "last-obs loss {last}");
}
