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
use onedemo_nn::trajectory_encoder::TrajectoryEncoder;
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
    ImitationBatch::from_buffer(
        buffer,
        &steps,
        ROWS,
        onedemo_nn::convert::EncoderReads::ALL,
        device,
    )
    .expect("batch")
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
    ImitationBatch::from_buffer(
        buffer,
        &steps,
        T,
        onedemo_nn::convert::EncoderReads::ALL,
        device,
    )
    .expect("batch")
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

/// The latent explorer's DIAYN term (`LatentRecovery`): its value is the
/// per-dimension Gaussian negative log-likelihood it documents, and
/// training with it makes E's posterior mean recover each trajectory's
/// latent (here c_τ = [2c, −2c, 0, …] from the hidden c), which the
/// imitation loss alone has no reason to do.
#[test]
fn the_recovery_term_teaches_e_the_explorers_latent() {
    use onedemo_nn::convert::{tensor2, values};
    use onedemo_nn::encoder::Posterior;
    use onedemo_nn::imitation::LatentRecovery;
    let dev = Device::flex();
    let post = Posterior {
        mean: tensor2(&[0.0, 1.0], 1, 2, &dev),
        var: tensor2(&[0.5, 1.9], 1, 2, &dev),
    };
    let rec = LatentRecovery {
        weight: 2.0,
        var_floor: 0.1,
    };
    let got = rec
        .loss(&post, tensor2(&[1.0, 1.0], 1, 2, &dev))
        .into_scalar::<f32>();
    // λ/d · ½ Σ_k [(c − μ)²/s + ln s], s = σ² + σ²_min = 0.6, 2.0.
    let want = 2.0 / 2.0 * 0.5 * (1.0 / 0.6 + 0.6f32.ln() + 0.0 + 2.0f32.ln());
    assert!((got - want).abs() < 1e-6, "{got} vs {want}");

    let buffer = synthetic_buffer();
    // The hidden c of each trajectory, read back from its first step.
    let latent = |tr: &Trajectory| {
        // a_0 = c + 0.3 s_0 (|c| ≤ 0.8, |0.3 s| ≤ 0.15: never clipped).
        let c = tr.action(0)[0] - 0.3 * tr.obs(0)[0];
        let mut z = vec![0.0f32; 16];
        (z[0], z[1]) = (2.0 * c, -2.0 * c);
        z
    };
    let recovery_error = |weight: f32| -> f32 {
        let device = Device::flex().autodiff();
        let mut init = Seeds::new(11).rng("init");
        let encoder = TrajectoryEncoder::Gaussian(seeded(gaussian(3), &mut init));
        let policy = seeded(
            ContextPolicyConfig::new(OBS, 16, ACT).init(&device),
            &mut init,
        );
        let mut learner = ImitationLearner::new(
            encoder,
            policy,
            ImitationConfig::new(),
            Seeds::new(12).rng("z"),
        );
        let rec = LatentRecovery {
            weight,
            var_floor: 0.1,
        };
        let mut rng = Seeds::new(1).rng("minibatch");
        for _ in 0..400 {
            let ids = buffer.sample_ids(20, &mut rng).expect("ids");
            let steps = buffer.sample_steps(&ids, &mut rng).expect("steps");
            let b = ImitationBatch::from_buffer(
                &buffer,
                &steps,
                1,
                onedemo_nn::convert::EncoderReads::ALL,
                &device,
            )
            .expect("batch");
            let c: Vec<f32> = ids
                .iter()
                .flat_map(|id| latent(buffer.get(*id).expect("stored")))
                .collect();
            learner.step_with_recovery(&b, tensor2(&c, ids.len(), 16, &device), rec);
        }
        let all: Vec<&Trajectory> = buffer.iter().map(|(_, t)| t).collect();
        let mean = values(
            learner
                .encoder
                .valid()
                .encode_trajectories(&all, onedemo_nn::convert::EncoderReads::ALL, &dev)
                .mean,
        );
        let sq: f32 = all
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let c = latent(t);
                (mean[i * 16] - c[0]).powi(2) + (mean[i * 16 + 1] - c[1]).powi(2)
            })
            .sum();
        sq / all.len() as f32
    };
    let (with, without) = (recovery_error(1.0), recovery_error(0.0));
    eprintln!("recovery error: with the term {with:.4}, without {without:.4}");
    assert!(with < 0.05, "with the term {with}");
    assert!(with < 0.2 * without, "{with} vs {without}");
}

/// GAIL's discriminator step (paper Fig. 6): "policy" rows are each
/// trajectory's states with the actions of the *opposite* hidden c
/// (a' = −a + 0.6 s, i.e. c → −c). Marginally both sides' actions are alike
/// (c is symmetric), so D(s, a, z) can only separate them through z = E(τ):
/// its loss falling far below chance (ln 4) shows E learned, through D
/// alone, to carry c. π(s, z) of the BC step is left exactly as it was.
#[test]
fn the_adversarial_step_teaches_e_through_the_discriminator_only() {
    use onedemo_nn::gail::{AdversarialBatch, DiscriminatorConfig};
    let device = Device::flex().autodiff();
    let buffer = synthetic_buffer();
    let mut init = Seeds::new(11).rng("init");
    let encoder = seeded(
        GaussianEncoderConfig::new(OBS, ACT)
            .with_latent(4)
            .init(&device),
        &mut init,
    );
    let policy = seeded(
        ContextPolicyConfig::new(OBS, 4, ACT).init(&device),
        &mut init,
    );
    let before = onedemo_nn::checkpoint::module_bytes(&policy).expect("bytes");
    let encoder_before = onedemo_nn::checkpoint::module_bytes(&encoder).expect("bytes");
    let mut learner = ImitationLearner::new(
        encoder,
        policy,
        ImitationConfig::new(),
        Seeds::new(12).rng("z"),
    );
    let mut disc = DiscriminatorConfig::new(OBS, ACT, 4).init(&device);
    disc.net = seeded(disc.net, &mut init);
    let mut rng = Seeds::new(1).rng("minibatch");
    let adversarial = |rng: &mut Rng| {
        let b = batch(&buffer, rng, &device);
        let obs = b.obs.clone();
        let flipped = b.actions.clone().neg() + obs.clone().mul_scalar(0.6);
        AdversarialBatch {
            sources: b.trajectories,
            expert_obs: obs.clone(),
            expert_actions: b.actions,
            policy_obs: obs,
            policy_actions: flipped,
            rows_per_source: ROWS,
        }
    };
    let first = learner.adversarial_step(&mut disc, &adversarial(&mut rng));
    let mut last = f32::NAN;
    for _ in 0..600 {
        last = learner.adversarial_step(&mut disc, &adversarial(&mut rng));
    }
    let chance = 4f32.ln();
    assert!((first - chance).abs() < 0.2, "first loss {first:.3}");
    assert!(
        last < 0.5 * chance,
        "discriminator loss {last:.3} (chance {chance:.3})"
    );
    assert_eq!(
        onedemo_nn::checkpoint::module_bytes(&learner.policy).expect("bytes"),
        before,
        "π(s, z) must not move under GAIL"
    );
    assert_ne!(
        onedemo_nn::checkpoint::module_bytes(&learner.encoder).expect("bytes"),
        encoder_before,
        "E must learn through D"
    );
}
