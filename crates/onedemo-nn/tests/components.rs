//! Checkpoints, prefix encodings, ICM, the GAIL discriminator, batch errors.

use burn::prelude::*;
use onedemo_core::buffer::{StepBatch, TrajectoryBuffer, TrajectoryId};
use onedemo_core::prelude::*;
use onedemo_nn::checkpoint::{load_module, load_optimizer, save_module, save_optimizer};
use onedemo_nn::context_policy::ContextPolicyConfig;
use onedemo_nn::convert::{EncoderReads, pad_trajectories, tensor2, values};
use onedemo_nn::encoder::GaussianEncoderConfig;
use onedemo_nn::gail::DiscriminatorConfig;
use onedemo_nn::icm::IcmConfig;
use onedemo_nn::imitation::{BatchError, ImitationBatch, ImitationConfig, ImitationLearner};
use onedemo_nn::init::seeded;

fn toy_trajectory(t: usize, offset: f32) -> Trajectory {
    Trajectory::new(TrajectoryParts {
        obs_dim: 3,
        act_dim: 2,
        observations: (0..(t + 1) * 3)
            .map(|i| (i as f32 * 0.37 + offset).sin())
            .collect(),
        actions: (0..t * 2)
            .map(|i| (i as f32 * 0.11 - offset).cos() * 0.9)
            .collect(),
        rewards: vec![0.0; t],
        terminated: false,
        truncated: true,
        task: Task::Empty,
    })
    .expect("valid")
}

fn buffer() -> TrajectoryBuffer {
    let mut b = TrajectoryBuffer::new(1000);
    for i in 0..8 {
        b.push(toy_trajectory(6 + i, i as f32)).expect("push");
    }
    b
}

fn deterministic_batch(b: &TrajectoryBuffer, device: &Device) -> ImitationBatch {
    let mut rng = Seeds::new(0).rng("b");
    let ids = b.sample_ids(8, &mut rng).expect("ids");
    let steps = b.sample_steps(&ids, &mut rng).expect("steps");
    ImitationBatch::from_buffer(b, &steps, 1, EncoderReads::ALL, device).expect("batch")
}

#[test]
fn checkpoint_round_trip_gives_bit_identical_outputs_and_training() {
    let device = Device::flex().autodiff();
    device.seed(1);
    let b = buffer();
    let batch = deterministic_batch(&b, &device);
    let enc = GaussianEncoderConfig::new(3, 2)
        .with_latent(4)
        .init(&device);
    let pol = ContextPolicyConfig::new(3, 4, 2).init(&device);
    let cfg = ImitationConfig::new().with_sample_z(false);
    let mut a = ImitationLearner::new(
        enc.clone(),
        pol.clone(),
        cfg.clone(),
        Seeds::new(0).rng("z"),
    );
    for _ in 0..5 {
        a.step(&batch);
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |n: &str| dir.path().join(n);
    save_module(&a.encoder, &p("encoder.bpk")).expect("save");
    save_module(&a.policy, &p("policy.bpk")).expect("save");
    let (eo, po) = a.optimizers();
    save_optimizer(eo, &p("encoder_optim.bpk")).expect("save");
    save_optimizer(po, &p("policy_optim.bpk")).expect("save");

    // Fresh networks with other weights, then loaded.
    device.seed(99);
    let enc2 = load_module(
        GaussianEncoderConfig::new(3, 2)
            .with_latent(4)
            .init(&device),
        &p("encoder.bpk"),
    )
    .expect("load");
    let pol2 = load_module(
        ContextPolicyConfig::new(3, 4, 2).init(&device),
        &p("policy.bpk"),
    )
    .expect("load");
    let mut c = ImitationLearner::new(enc2, pol2, cfg, Seeds::new(0).rng("z"));
    let eo = load_optimizer(
        burn::optim::AdamConfig::new().init(),
        &p("encoder_optim.bpk"),
    )
    .expect("load");
    let po = load_optimizer(
        burn::optim::AdamConfig::new().init(),
        &p("policy_optim.bpk"),
    )
    .expect("load");
    c.set_optimizers(eo, po);

    assert_eq!(
        values(a.loss(&batch)),
        values(c.loss(&batch)),
        "loaded model differs"
    );
    // Resuming: the next step (Adam moments included) is identical.
    for _ in 0..3 {
        assert_eq!(a.step(&batch).to_bits(), c.step(&batch).to_bits());
    }
    assert_eq!(values(a.loss(&batch)), values(c.loss(&batch)));

    // A wrong architecture or a missing file is an error, not a panic.
    let wrong = ContextPolicyConfig::new(5, 4, 2).init(&device);
    assert!(load_module(wrong, &p("policy.bpk")).is_err());
    assert!(load_module(pol.clone(), &p("missing.bpk")).is_err());
}

#[test]
fn prefix_encodings_end_at_the_full_posterior() {
    let device = Device::flex();
    device.seed(2);
    let enc = GaussianEncoderConfig::new(3, 2)
        .with_latent(4)
        .init(&device);
    let trajs = [toy_trajectory(5, 0.0), toy_trajectory(3, 1.0)];
    let refs: Vec<&Trajectory> = trajs.iter().collect();
    let padded = pad_trajectories(&refs, EncoderReads::ALL, &device);
    let full = enc.encode(padded.steps.clone(), padded.mask.clone());
    let (pm, pv) = enc.prefix_encodings(padded.steps.clone(), padded.mask.clone());
    let (pm, pv) = (values(pm), values(pv));
    let (fm, fv) = (values(full.mean), values(full.var));
    // Trajectory 0: prefix 4 (its last step); trajectory 1: prefix 2, and
    // padded positions 3, 4 repeat it.
    for (b, last) in [(0usize, 4usize), (1, 2), (1, 4)] {
        for k in 0..4 {
            let i = (b * 5 + last) * 4 + k;
            assert!((pm[i] - fm[b * 4 + k]).abs() < 1e-5 && (pv[i] - fv[b * 4 + k]).abs() < 1e-5);
        }
    }
    // And the first prefix is the first step's factor alone.
    let (m0, v0) = enc.factors(padded.steps.narrow(1, 0, 1));
    assert!((values(m0)[0] - pm[0]).abs() < 1e-6 && (values(v0)[0] - pv[0]).abs() < 1e-6);
}

#[test]
fn encode_last_k_uses_only_the_last_steps() {
    let device = Device::flex();
    device.seed(3);
    let enc = GaussianEncoderConfig::new(3, 2)
        .with_latent(4)
        .init(&device);
    let long = toy_trajectory(8, 0.0);
    let last3 = EncoderReads {
        last_k: Some(3),
        ..EncoderReads::ALL
    };
    let p = pad_trajectories(&[&long], last3, &device);
    assert_eq!(p.steps.dims(), [1, 3, 5]);
    assert_eq!(
        values(p.steps.clone().narrow(1, 0, 1)).as_slice()[..3],
        *long.obs(5)
    );
    let post = enc.encode(p.steps, p.mask);
    assert!(values(post.var).iter().all(|v| v.is_finite()));
    // The same through the convenience method, and different from all 8 steps.
    let again = enc.encode_trajectories(&[&long], last3, &device);
    assert_eq!(values(again.mean.clone()), values(post.mean));
    let all = enc.encode_trajectories(&[&long], EncoderReads::ALL, &device);
    assert_ne!(values(all.mean), values(again.mean));
}

/// `encoder.actions = false`: E reads each step's state and zeros where the
/// action was — the same posterior as the trajectory with its actions
/// zeroed, whatever the actions were, and not the posterior with them.
#[test]
fn an_encoder_without_actions_reads_them_as_zeros() {
    let device = Device::flex();
    device.seed(5);
    let enc = GaussianEncoderConfig::new(3, 2)
        .with_latent(4)
        .init(&device);
    let t = toy_trajectory(6, 0.3);
    let states = EncoderReads {
        actions: false,
        ..EncoderReads::ALL
    };
    let p = pad_trajectories(&[&t], states, &device);
    let steps = values(p.steps);
    for k in 0..6 {
        assert_eq!(steps[k * 5..k * 5 + 3], *t.obs(k), "step {k}'s state");
        assert_eq!(steps[k * 5 + 3..k * 5 + 5], [0.0, 0.0], "step {k}'s action");
    }
    let mut parts = t.clone().into_parts();
    parts.actions.iter_mut().for_each(|a| *a = 0.0);
    let zeroed = Trajectory::new(parts).expect("valid");
    let mut parts = t.clone().into_parts();
    parts.actions.iter_mut().for_each(|a| *a = -*a);
    let flipped = Trajectory::new(parts).expect("valid");
    let without = values(enc.encode_trajectories(&[&t], states, &device).mean);
    assert_eq!(
        without,
        values(
            enc.encode_trajectories(&[&zeroed], EncoderReads::ALL, &device)
                .mean
        )
    );
    assert_eq!(
        without,
        values(enc.encode_trajectories(&[&flipped], states, &device).mean)
    );
    assert_ne!(
        without,
        values(
            enc.encode_trajectories(&[&t], EncoderReads::ALL, &device)
                .mean
        )
    );
}

#[test]
fn badly_grouped_step_batches_are_rejected() {
    let device = Device::flex();
    let b = buffer();
    let ids: Vec<TrajectoryId> = b.iter().map(|(id, _)| id).take(3).collect();
    let mut rng = Seeds::new(0).rng("x");
    let steps = b.sample_steps(&ids, &mut rng).expect("steps");
    assert!(matches!(
        ImitationBatch::from_buffer(&b, &steps, 2, EncoderReads::ALL, &device),
        Err(BatchError::Layout { per: 2 })
    ));
    let empty = StepBatch {
        trajectory: vec![],
        step: vec![],
        obs: vec![],
        actions: vec![],
    };
    assert!(matches!(
        ImitationBatch::from_buffer(&b, &empty, 1, EncoderReads::ALL, &device),
        Err(BatchError::Empty)
    ));
}

#[test]
fn icm_trains_all_three_networks() {
    let device = Device::flex().autodiff();
    device.seed(4);
    let mut icm = IcmConfig::new(3, 2).init(&device);
    icm.nets = seeded(icm.nets, &mut Seeds::new(4).rng("init"));
    let mut rng = Seeds::new(4).rng("icm");
    let mut sample = || {
        let s: Vec<f32> = (0..64 * 3)
            .map(|_| onedemo_core::seed::uniform(&mut rng, -1.0, 1.0) as f32)
            .collect();
        let a: Vec<f32> = (0..64 * 2)
            .map(|_| onedemo_core::seed::uniform(&mut rng, -1.0, 1.0) as f32)
            .collect();
        // s' = s + 0.3·[a0, a1, a0 − a1]: the action is recoverable from (s, s').
        let n: Vec<f32> = (0..64)
            .flat_map(|i| {
                let (x, y) = (a[2 * i], a[2 * i + 1]);
                [
                    s[3 * i] + 0.3 * x,
                    s[3 * i + 1] + 0.3 * y,
                    s[3 * i + 2] + 0.3 * (x - y),
                ]
            })
            .collect();
        (
            tensor2(&s, 64, 3, &device),
            tensor2(&a, 64, 2, &device),
            tensor2(&n, 64, 3, &device),
        )
    };
    let (s0, a0, n0) = sample();
    let probe_f = values(icm.nets.features(s0.clone()));
    let probe_r = icm.intrinsic_reward(s0.clone(), a0.clone(), n0.clone());
    let first = icm.step(s0.clone(), a0.clone(), n0.clone());
    let mut last = first;
    for _ in 0..400 {
        let (s, a, n) = sample();
        last = icm.step(s, a, n);
    }
    assert!(
        last.inverse < 0.5 * first.inverse,
        "inverse {first:?} → {last:?}"
    );
    assert_ne!(
        values(icm.nets.features(s0.clone())),
        probe_f,
        "feature net untrained"
    );
    assert_ne!(
        icm.intrinsic_reward(s0, a0, n0),
        probe_r,
        "forward model untrained"
    );
    assert!(last.forward.is_finite());
}

#[test]
fn conditioned_discriminator_separates_expert_from_policy() {
    let device = Device::flex().autodiff();
    device.seed(5);
    let mut d = DiscriminatorConfig::new(2, 1, 1).init(&device);
    d.net = seeded(d.net, &mut Seeds::new(5).rng("init"));
    let mut rng = Seeds::new(5).rng("gail");
    // For context z = ±1 the expert acts a = 0.5 z, the policy a = −0.5 z:
    // only a discriminator that reads z can tell them apart.
    let mut rows = |sign: f32| {
        let z: Vec<f32> = (0..64)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let s: Vec<f32> = (0..128)
            .map(|_| onedemo_core::seed::uniform(&mut rng, -1.0, 1.0) as f32)
            .collect();
        let a: Vec<f32> = z.iter().map(|z| sign * 0.5 * z).collect();
        [
            tensor2(&s, 64, 2, &device),
            tensor2(&a, 64, 1, &device),
            tensor2(&z, 64, 1, &device),
        ]
    };
    for _ in 0..300 {
        d.step(rows(1.0), rows(-1.0));
    }
    let [s, a, z] = rows(1.0);
    let expert = d.reward(s, a, z);
    let [s, a, z] = rows(-1.0);
    let policy = d.reward(s, a, z);
    let correct = expert.iter().zip(&policy).filter(|(e, p)| e > p).count();
    assert!(
        correct >= 60,
        "expert rewarded above policy in only {correct}/64 pairs"
    );
}
