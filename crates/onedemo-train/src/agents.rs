//! Everything the evaluation protocol scores, as core's [`DemoAgent`]:
//! One-Demo (z = E(demo), then π(s, z)), and the baselines of docs/evaluation.md —
//! no encoder (π(s) trained on the same buffer), the goal-conditioned
//! hindsight policy (π(s, g), g = the demo's final observation), BC (1 demo),
//! random, expert.

use crate::config::MultiDemo;
use burn::prelude::*;
use onedemo_core::algorithm::ComponentError;
use onedemo_core::demo::Demonstration;
use onedemo_core::evaluation::DemoAgent;
use onedemo_core::mlp_policy::MlpPolicy;
use onedemo_core::policy::{Policy, RandomPolicy};
use onedemo_core::seed::Seeds;
use onedemo_core::task::Task;
use onedemo_nn::context_policy::{BcPolicy, BcPolicyConfig, ContextPolicy};
use onedemo_nn::convert::{tensor2, values};
use onedemo_nn::imitation::BcLearner;
use onedemo_nn::init::seeded;
use onedemo_nn::trajectory_encoder::TrajectoryEncoder;

/// The inference device (no autodiff).
fn device() -> Device {
    Device::flex()
}

/// The network a context actor runs.
#[derive(Clone, Copy)]
enum ContextNetRef<'a> {
    /// π(s, z) (or π(s, g)) as a burn module.
    Burn(&'a ContextPolicy),
    /// GAIL's π: SAC's deterministic action tanh(μ([s, z])).
    Mlp(&'a MlpPolicy),
}

/// π(s, z) with z fixed for the episode: one row per demo's context, the
/// action averaged over rows (a single row for context averaging).
struct ContextActor<'a> {
    policy: ContextNetRef<'a>,
    z: Tensor<2>,
    rows: usize,
    obs_dim: usize,
}

impl Policy for ContextActor<'_> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        match self.policy {
            ContextNetRef::Burn(policy) => {
                let dev = device();
                let repeated: Vec<f32> = (0..self.rows).flat_map(|_| obs.iter().copied()).collect();
                let a = policy
                    .forward(
                        tensor2(&repeated, self.rows, self.obs_dim, &dev),
                        self.z.clone(),
                    )
                    .mean_dim(0);
                action.copy_from_slice(&values(a));
            }
            ContextNetRef::Mlp(policy) => {
                let z = values(self.z.clone());
                let d = z.len() / self.rows;
                action.fill(0.0);
                for zr in z.chunks(d) {
                    let input: Vec<f32> = obs.iter().chain(zr).copied().collect();
                    for (a, b) in action.iter_mut().zip(policy.action(&input)) {
                        *a += b / self.rows as f32;
                    }
                }
            }
        }
    }
}

/// The context policy One-Demo acts with.
pub enum ContextNet {
    /// π(s, z) trained by BC (inference copy).
    Bc(Box<ContextPolicy>),
    /// GAIL's π (`imitation.learner = "gail"`): SAC on [s, z], its
    /// deterministic action.
    Gail(MlpPolicy),
}

impl ContextNet {
    fn as_ref(&self) -> ContextNetRef<'_> {
        match self {
            ContextNet::Bc(p) => ContextNetRef::Burn(p),
            ContextNet::Gail(p) => ContextNetRef::Mlp(p),
        }
    }
}

/// One-Demo at test time: z = posterior mean of E(demo) (docs/algorithm.md's
/// default), deterministic π(s, z). With several demos, their contexts or
/// actions are averaged (paper Q5).
pub struct OneDemoAgent {
    /// E (inference copy).
    pub encoder: TrajectoryEncoder,
    /// π(s, z).
    pub policy: ContextNet,
    /// How several demos combine.
    pub combine: MultiDemo,
    /// What E reads of a demo (the last k steps only, App. Q8; the actions
    /// or not): as in training.
    pub reads: onedemo_nn::convert::EncoderReads,
}

impl OneDemoAgent {
    /// E(τ)'s posterior over z for one trajectory (the product of per-step
    /// Gaussians, Eq. 4; reading what `reads` says): its
    /// mean and variance, `latent` entries each.
    pub fn encode(
        &self,
        trajectory: &onedemo_core::trajectory::Trajectory,
    ) -> (Vec<f32>, Vec<f32>) {
        let post = self
            .encoder
            .encode_trajectories(&[trajectory], self.reads, &device());
        (values(post.mean), values(post.var))
    }

    /// The size of z.
    pub fn latent(&self) -> usize {
        self.encoder.latent()
    }

    /// π(s, z)'s deterministic action for one observation and context z
    /// (`latent` entries), written into `action` (act_dim entries): what
    /// One-Demo does at test time, one step.
    pub fn act(&self, obs: &[f32], z: &[f32], action: &mut [f32]) -> Result<(), ComponentError> {
        if z.len() != self.latent() {
            return Err(format!(
                "z has {} entries, the encoder's latent size is {}",
                z.len(),
                self.latent()
            )
            .into());
        }
        if let Some(i) = obs.iter().chain(z).position(|v| !v.is_finite()) {
            return Err(format!("input entry {i} (observation, then z) is not finite").into());
        }
        let mut actor = ContextActor {
            policy: self.policy.as_ref(),
            z: tensor2(z, 1, z.len(), &device()),
            rows: 1,
            obs_dim: obs.len(),
        };
        actor.act(obs, action);
        Ok(())
    }
}

impl DemoAgent for OneDemoAgent {
    fn name(&self) -> &str {
        "one-demo"
    }

    fn policy<'a>(
        &'a mut self,
        demos: &[&Demonstration],
        _index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
        let dev = device();
        let trajectories: Vec<_> = demos.iter().map(|d| &d.trajectory).collect();
        let post = self
            .encoder
            .encode_trajectories(&trajectories, self.reads, &dev);
        let (z, rows) = match self.combine {
            MultiDemo::Context => (post.mean.mean_dim(0), 1),
            MultiDemo::Action => (post.mean, demos.len()),
        };
        if values(z.clone()).iter().any(|v| !v.is_finite()) {
            return Err("the demo's encoding is not finite".into());
        }
        Ok(Box::new(ContextActor {
            policy: self.policy.as_ref(),
            z,
            rows,
            obs_dim: trajectories[0].obs_dim(),
        }))
    }
}

/// The goal-conditioned hindsight baseline (GCSL-style, `onedemo_nn::hindsight`)
/// at test time: g = the demo's final observation, deterministic π(s, g).
/// Several demos combine as One-Demo's contexts do: their final observations
/// averaged (context) or one row each with the actions averaged (action).
pub struct HindsightAgent {
    /// π(s, g) (inference copy).
    pub policy: ContextPolicy,
    /// How several demos combine.
    pub combine: MultiDemo,
}

impl DemoAgent for HindsightAgent {
    fn name(&self) -> &str {
        "hindsight"
    }

    fn policy<'a>(
        &'a mut self,
        demos: &[&Demonstration],
        _index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
        let od = demos
            .first()
            .ok_or("no demonstration to take a goal from")?
            .trajectory
            .obs_dim();
        let ends: Vec<f32> = demos
            .iter()
            .flat_map(|d| d.trajectory.obs(d.trajectory.len()).iter().copied())
            .collect();
        let goals = tensor2(&ends, demos.len(), od, &device());
        let (g, rows) = match self.combine {
            MultiDemo::Context => (goals.mean_dim(0), 1),
            MultiDemo::Action => (goals, demos.len()),
        };
        Ok(Box::new(ContextActor {
            policy: ContextNetRef::Burn(&self.policy),
            z: g,
            rows,
            obs_dim: od,
        }))
    }
}

/// π(s) evaluated on its own.
struct StateActor<'a> {
    policy: &'a BcPolicy,
    obs_dim: usize,
}

impl Policy for StateActor<'_> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let a = self
            .policy
            .forward(tensor2(obs, 1, self.obs_dim, &device()));
        action.copy_from_slice(&values(a));
    }
}

/// The no-encoder baseline (paper Fig. 4): π(s) trained on the exploration
/// buffer alongside One-Demo; it ignores the demo entirely.
pub struct NoEncoderAgent {
    /// π(s) (inference copy).
    pub policy: BcPolicy,
    /// Observation size.
    pub obs_dim: usize,
}

impl DemoAgent for NoEncoderAgent {
    fn name(&self) -> &str {
        "no-encoder"
    }

    fn policy<'a>(
        &'a mut self,
        _demos: &[&Demonstration],
        _index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
        Ok(Box::new(StateActor {
            policy: &self.policy,
            obs_dim: self.obs_dim,
        }))
    }
}

/// BC (1 demo): one π(s) per demo, trained by supervised learning on that
/// demo's (s, a) pairs only, same network as π without z.
pub struct BcAgent {
    models: Vec<BcPolicy>,
    obs_dim: usize,
    /// Each model's final training loss.
    pub final_losses: Vec<f32>,
}

/// BC's network and budget (docs/evaluation.md): `steps` full-batch Adam
/// steps at `lr` on a π(s) of `hidden` × `layers`.
#[derive(Debug, Clone, Copy)]
pub struct BcSettings {
    /// Hidden width.
    pub hidden: usize,
    /// Hidden layers.
    pub layers: usize,
    /// Full-batch Adam steps.
    pub steps: usize,
    /// Adam learning rate.
    pub lr: f64,
}

impl BcSettings {
    /// Trains one π(s) on every (s, a) of `demos` pooled, initialised from
    /// `rng`; returns it and its final training loss.
    fn fit(&self, demos: &[&Demonstration], rng: &mut onedemo_core::seed::Rng) -> (BcPolicy, f32) {
        let dev = device().autodiff();
        let (od, ad) = demos
            .first()
            .map_or((0, 0), |d| (d.trajectory.obs_dim(), d.trajectory.act_dim()));
        let (mut obs, mut actions) = (vec![], vec![]);
        for d in demos {
            let t = &d.trajectory;
            obs.extend_from_slice(&t.observations()[..t.len() * od]);
            actions.extend_from_slice(t.actions());
        }
        let n = actions.len() / ad.max(1);
        let obs = tensor2(&obs, n, od, &dev);
        let actions = tensor2(&actions, n, ad, &dev);
        let policy = seeded(
            BcPolicyConfig::new(od, ad)
                .with_hidden(self.hidden)
                .with_layers(self.layers)
                .init(&dev),
            rng,
        );
        let mut learner = BcLearner::new(policy, self.lr);
        let mut loss = f32::NAN;
        for _ in 0..self.steps {
            loss = learner.step(obs.clone(), actions.clone());
        }
        (learner.policy.valid(), loss)
    }
}

impl BcAgent {
    /// Trains one model per demo on that demo alone, each initialised from
    /// its own stream of `seeds`.
    pub fn train(demos: &[Demonstration], bc: &BcSettings, seeds: &Seeds) -> Self {
        let mut models = Vec::with_capacity(demos.len());
        let mut final_losses = Vec::with_capacity(demos.len());
        let obs_dim = demos.first().map_or(0, |d| d.trajectory.obs_dim());
        for (i, demo) in demos.iter().enumerate() {
            let (policy, loss) = bc.fit(&[demo], &mut seeds.rng(&format!("bc-{i}")));
            models.push(policy);
            final_losses.push(loss);
        }
        Self {
            models,
            obs_dim,
            final_losses,
        }
    }
}

/// BC (n demos), paper §6: for each episode one π(s) trained on the n demos
/// the episode is given, pooled — the baseline One-Demo with n demos is
/// compared with. Trained when the episode asks for its policy, each from
/// its own stream of `seeds` (`bc-<index>`).
pub struct PooledBcAgent {
    /// BC's network and budget.
    pub bc: BcSettings,
    /// Where each episode's initialisation comes from.
    pub seeds: Seeds,
    model: Option<BcPolicy>,
}

impl PooledBcAgent {
    /// An agent that trains on each episode's demos.
    pub fn new(bc: BcSettings, seeds: Seeds) -> Self {
        Self {
            bc,
            seeds,
            model: None,
        }
    }
}

impl DemoAgent for PooledBcAgent {
    fn name(&self) -> &str {
        "bc-n-demos"
    }

    fn policy<'a>(
        &'a mut self,
        demos: &[&Demonstration],
        index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
        let obs_dim = demos
            .first()
            .ok_or("BC (n demos) was given no demo")?
            .trajectory
            .obs_dim();
        let (policy, _) = self
            .bc
            .fit(demos, &mut self.seeds.rng(&format!("bc-{index}")));
        let policy = self.model.insert(policy);
        Ok(Box::new(StateActor { policy, obs_dim }))
    }
}

impl DemoAgent for BcAgent {
    fn name(&self) -> &str {
        "bc-1-demo"
    }

    fn policy<'a>(
        &'a mut self,
        _demos: &[&Demonstration],
        index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
        let policy = self
            .models
            .get(index)
            .ok_or_else(|| format!("no BC model for demo {index}"))?;
        Ok(Box::new(StateActor {
            policy,
            obs_dim: self.obs_dim,
        }))
    }
}

/// Uniform random actions (the 0 of the normalised score).
pub struct RandomAgent {
    /// One stream for every episode, in order.
    pub policy: RandomPolicy,
}

/// A borrowed policy as a boxed one.
struct Borrowed<'a>(&'a mut dyn Policy);

impl Policy for Borrowed<'_> {
    fn reset(&mut self, task: Task) {
        self.0.reset(task);
    }
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        self.0.act(obs, action);
    }
}

impl DemoAgent for RandomAgent {
    fn name(&self) -> &str {
        "random"
    }

    fn policy<'a>(
        &'a mut self,
        _demos: &[&Demonstration],
        _index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
        Ok(Box::new(Borrowed(&mut self.policy)))
    }
}

/// The env's scripted expert, told the demo's task (the 1 of the
/// normalised score, under the same protocol and seeds).
pub struct ExpertAgent {
    /// The env id (`onedemo_envs::expert`).
    pub env: String,
}

impl DemoAgent for ExpertAgent {
    fn name(&self) -> &str {
        "expert"
    }

    fn policy<'a>(
        &'a mut self,
        demos: &[&Demonstration],
        _index: usize,
    ) -> Result<Box<dyn Policy + 'a>, ComponentError> {
        let mut expert = onedemo_envs::expert(&self.env)?;
        // rollout also calls reset with the env's task; set it now so the
        // policy is complete on its own.
        expert.reset(demos.first().map_or(Task::Empty, |d| d.trajectory.task()));
        Ok(Box::new(expert))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use onedemo_core::evaluation::{EvalSettings, evaluate};
    use onedemo_nn::context_policy::ContextPolicyConfig;
    use onedemo_nn::encoder::GaussianEncoderConfig;

    fn agent(combine: MultiDemo) -> OneDemoAgent {
        let dev = device();
        let mut rng = Seeds::new(9).rng("init");
        OneDemoAgent {
            encoder: TrajectoryEncoder::Gaussian(seeded(
                GaussianEncoderConfig::new(12, 2).init(&dev),
                &mut rng,
            )),
            policy: ContextNet::Bc(Box::new(seeded(
                ContextPolicyConfig::new(12, 16, 2).init(&dev),
                &mut rng,
            ))),
            combine,
            reads: onedemo_nn::convert::EncoderReads::ALL,
        }
    }

    fn first_action(agent: &mut OneDemoAgent, demos: &[&Demonstration]) -> Vec<f32> {
        let obs = demos[0].trajectory.obs(0).to_vec();
        let mut policy = agent.policy(demos, 0).expect("policy");
        let mut a = vec![0.0; 2];
        policy.act(&obs, &mut a);
        a
    }

    #[test]
    fn one_demo_given_twice_acts_as_one_and_two_demos_combine_as_configured() {
        let demos = onedemo_core::demo::load_demo_dir(
            &crate::config::default_demo_dir("point-multi-goal"),
            None,
        )
        .expect("demos");
        let (a, b) = (&demos[0], &demos[4]); // the same goal (index i mod 4)
        assert_eq!(a.trajectory.task(), b.trajectory.task());
        for mode in [MultiDemo::Context, MultiDemo::Action] {
            let mut ag = agent(mode);
            let one = first_action(&mut ag, &[a]);
            let twice = first_action(&mut ag, &[a, a]);
            for (x, y) in one.iter().zip(&twice) {
                assert!((x - y).abs() < 1e-6, "{mode:?}: {one:?} vs {twice:?}");
            }
        }
        // Context averaging and action averaging differ for different demos.
        let ctx = first_action(&mut agent(MultiDemo::Context), &[a, b]);
        let act = first_action(&mut agent(MultiDemo::Action), &[a, b]);
        assert_ne!(ctx, act);
        // And the protocol runs with two demos per episode.
        let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
        let settings = EvalSettings {
            demos: 2,
            ..EvalSettings::default()
        };
        let report = evaluate(
            env.as_mut(),
            &demos,
            &mut agent(MultiDemo::Context),
            &settings,
        )
        .expect("eval");
        assert_eq!(report.episodes.len(), demos.len());
    }

    /// BC (n demos) trains on every demo it is given, pooled: given two
    /// demos of different behaviour (two goals) it acts like neither one's
    /// single-demo model.
    #[test]
    fn pooled_bc_trains_on_all_the_demos_it_is_given() {
        let demos = onedemo_core::demo::load_demo_dir(
            &crate::config::default_demo_dir("point-multi-goal"),
            None,
        )
        .expect("demos");
        let (a, b) = (&demos[0], &demos[1]); // two goals
        let bc = BcSettings {
            hidden: 16,
            layers: 2,
            steps: 300,
            lr: 1e-3,
        };
        let act = |agent: &mut PooledBcAgent, given: &[&Demonstration], obs: &[f32]| {
            let mut policy = agent.policy(given, 0).expect("policy");
            let mut out = vec![0.0; 2];
            policy.act(obs, &mut out);
            out
        };
        let mut pooled = PooledBcAgent::new(bc, Seeds::new(3));
        let obs = a.trajectory.obs(0).to_vec();
        let only_a = act(&mut pooled, &[a], &obs);
        let only_b = act(&mut pooled, &[b], &obs);
        let both = act(&mut pooled, &[a, b], &obs);
        let dist = |x: &[f32], y: &[f32]| -> f32 {
            x.iter()
                .zip(y)
                .map(|(p, q)| (p - q).powi(2))
                .sum::<f32>()
                .sqrt()
        };
        assert!(dist(&only_a, &only_b) > 0.1, "{only_a:?} vs {only_b:?}");
        assert!(dist(&both, &only_a) > 0.05 && dist(&both, &only_b) > 0.05);
        assert_eq!(pooled.name(), "bc-n-demos");
    }
}
