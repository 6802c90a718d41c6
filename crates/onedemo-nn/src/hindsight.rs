//! The goal-conditioned hindsight baseline (GCSL-style; Ghosh et al. 2021,
//! "Learning to Reach Goals via Iterated Supervised Learning"): π(s, g)
//! trained by the same Euclidean BC loss as One-Demo's π(s, z), on the same
//! minibatches from B, with g relabelled in hindsight to each trajectory's
//! achieved final observation s_T. At test time g is the demonstration's final
//! observation. It is the strongest simple baseline a reviewer asks for: if
//! "where the demo ends" is all a task needs, it needs no encoder.

use crate::context_policy::ContextPolicy;
use crate::imitation::{ImitationBatch, SupervisedLearner, euclidean_loss};
use burn::prelude::*;

/// The goal of every row of `batch`: its trajectory's final observation,
/// repeated `rows_per_trajectory` times (the rows' grouping), `[rows, obs_dim]`.
pub fn hindsight_goals(batch: &ImitationBatch) -> Tensor<2> {
    let last = batch.trajectories.last_obs.clone();
    let [n, od] = last.dims();
    let per = batch.rows_per_trajectory;
    last.unsqueeze_dim::<3>(1)
        .repeat_dim(1, per)
        .reshape([n * per, od])
}

/// π(s, g) with its Adam, learning from hindsight-relabelled rows.
pub type HindsightLearner = SupervisedLearner<ContextPolicy>;

impl HindsightLearner {
    /// One step on `batch`'s rows with their hindsight goals; returns the loss
    /// before the step.
    pub fn step(&mut self, batch: &ImitationBatch) -> f32 {
        let pred = self
            .policy
            .forward(batch.obs.clone(), hindsight_goals(batch));
        let loss = euclidean_loss(pred, batch.actions.clone());
        self.descend(loss)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::context_policy::ContextPolicyConfig;
    use crate::convert::{tensor2, values};
    use crate::init::seeded;
    use onedemo_core::prelude::*;

    /// A buffer of straight-line trajectories: from the origin, the action
    /// points at the trajectory's own end point (x, y), which differs per
    /// trajectory — learnable from (s, g), not from s alone.
    fn buffer(n: usize) -> TrajectoryBuffer {
        let mut b = TrajectoryBuffer::new(1_000);
        for i in 0..n {
            let angle = i as f32 * std::f32::consts::TAU / n as f32;
            let (dx, dy) = (0.8 * angle.cos(), 0.8 * angle.sin());
            let t = 10;
            let mut observations = Vec::new();
            for k in 0..=t {
                let f = k as f32 / t as f32;
                observations.extend([f * dx, f * dy]);
            }
            b.push(
                Trajectory::new(TrajectoryParts {
                    obs_dim: 2,
                    act_dim: 2,
                    observations,
                    actions: [dx, dy].repeat(t),
                    rewards: vec![0.0; t],
                    terminated: false,
                    truncated: true,
                    task: Task::Empty,
                })
                .unwrap(),
            )
            .unwrap();
        }
        b
    }

    #[test]
    fn goals_are_each_rows_own_final_observation() {
        let dev = Device::flex();
        let b = buffer(4);
        let ids: Vec<_> = b.iter().map(|(id, _)| id).collect();
        let mut rng = Seeds::new(1).rng("rows");
        let repeated: Vec<_> = ids.iter().flat_map(|i| [*i, *i, *i]).collect();
        let steps = b.sample_steps(&repeated, &mut rng).unwrap();
        let batch =
            ImitationBatch::from_buffer(&b, &steps, 3, crate::convert::EncoderReads::ALL, &dev)
                .unwrap();
        let g = values(hindsight_goals(&batch));
        assert_eq!(g.len(), 4 * 3 * 2);
        for (r, id) in repeated.iter().enumerate() {
            let end = b.get(*id).unwrap();
            assert_eq!(&g[2 * r..2 * r + 2], end.obs(end.len()), "row {r}");
        }
    }

    #[test]
    fn it_learns_to_head_for_the_goal_it_is_given() {
        let dev = Device::flex().autodiff();
        let b = buffer(8);
        let ids: Vec<_> = b.iter().map(|(id, _)| id).collect();
        let policy = seeded(
            ContextPolicyConfig::new(2, 2, 2).init(&dev),
            &mut Seeds::new(2).rng("init"),
        );
        let mut learner = HindsightLearner::new(policy, 1e-2);
        let mut rng = Seeds::new(3).rng("rows");
        let mut first = f32::NAN;
        for step in 0..400 {
            let steps = b.sample_steps(&ids, &mut rng).unwrap();
            let batch =
                ImitationBatch::from_buffer(&b, &steps, 1, crate::convert::EncoderReads::ALL, &dev)
                    .unwrap();
            let loss = learner.step(&batch);
            if step == 0 {
                first = loss;
            }
        }
        // From the origin, each trajectory's own end point as the goal.
        let inf = learner.policy.valid();
        let d = Device::flex();
        let mut err = 0.0;
        for id in &ids {
            let t = b.get(*id).unwrap();
            let a = values(inf.forward(
                tensor2(t.obs(0), 1, 2, &d),
                tensor2(t.obs(t.len()), 1, 2, &d),
            ));
            err += (a[0] - t.action(0)[0]).powi(2) + (a[1] - t.action(0)[1]).powi(2);
        }
        err /= ids.len() as f32;
        // A policy that ignored g could do no better than the actions' spread (0.64).
        assert!(
            err < 0.05,
            "goal-conditioned error {err} (first loss {first})"
        );
    }
}
