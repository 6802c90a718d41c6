//! Scripted experts of the Sawyer tasks: steer the hand's target toward a
//! point, and for Pick: above the block, down, close.

use crate::sawyer::{ACTION_SCALE, BLOCK_HALF};
use onedemo_core::policy::Policy;

/// Fraction of the remaining error the target moves per step (< 1: the
/// hand lags its welded target, so a full step would overshoot).
const GAIN: f64 = 0.6;
/// Height above the block's centre at which the hand travels (m).
const HOVER: f64 = 0.08;
/// Horizontal alignment needed before descending (m).
const ALIGN: f64 = 0.01;
/// Height error at which the gripper closes (m).
const CLOSE_AT: f64 = 0.006;

/// The action moving the hand (obs 0..3) toward `to`, gripper `grip`.
fn toward(obs: &[f32], to: [f64; 3], grip: f32, action: &mut [f32]) {
    for k in 0..3 {
        let err = to[k] - f64::from(obs[k]);
        action[k] = (GAIN * err / ACTION_SCALE).clamp(-1.0, 1.0) as f32;
    }
    action[3] = grip;
}

/// Sawyer Reach's expert: straight to the goal (obs 15..18), gripper open.
#[derive(Debug, Clone, Default)]
pub struct ReachExpert;

impl Policy for ReachExpert {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let goal = [15, 16, 17].map(|k| f64::from(obs[k]));
        toward(obs, goal, -1.0, action);
    }
}

/// Sawyer Pick's expert, from the observation alone: while not above the
/// block, rise to the hover height (first straight up if low, so the
/// fingers never sweep into the block) and move over it; once aligned,
/// descend with the gripper open and close at the block's centre height;
/// once both fingers touch it, hold and keep closing.
#[derive(Debug, Clone, Default)]
pub struct PickExpert;

impl Policy for PickExpert {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let hand = [0, 1, 2].map(|k| f64::from(obs[k]));
        let block = [9, 10, 11].map(|k| f64::from(obs[k]));
        let touching = obs[7] > 0.5 && obs[8] > 0.5;
        let off = ((hand[0] - block[0]).powi(2) + (hand[1] - block[1]).powi(2)).sqrt();
        let grasp_z = block[2].max(BLOCK_HALF);
        if touching {
            toward(obs, [block[0], block[1], grasp_z], 1.0, action);
        } else if off > ALIGN {
            let hover = block[2] + HOVER;
            if hand[2] < block[2] + HOVER / 2.0 {
                toward(obs, [hand[0], hand[1], hover], -1.0, action);
            } else {
                toward(obs, [block[0], block[1], hover], -1.0, action);
            }
        } else {
            let close = (hand[2] - grasp_z).abs() < CLOSE_AT;
            toward(
                obs,
                [block[0], block[1], grasp_z],
                if close { 1.0 } else { -1.0 },
                action,
            );
        }
    }
}

/// A scripted covering explorer for the Sawyer tasks (issue 31 § 3): a
/// diagnostic that fills B evenly, never an expert, and is told no task.
/// Reach: each episode it draws a target uniformly in the hand's workspace
/// and steers there with the gripper open, then holds. Pick: each episode it
/// draws an offset from the block (x, y within ±4 cm, z 0–10 cm above its
/// centre) and a step from which to close the gripper (uniform over the
/// episode), approaches that point over the block as the expert does
/// (rise, move over, descend) and closes from that step on; the block's
/// position is read from the observation (obs 9..12), as the expert reads it.
#[derive(Debug, Clone)]
pub struct SawyerCoverExplorer {
    /// The episode-draw stream (targets, offsets, closing steps).
    pub rng: onedemo_core::seed::Rng,
    task: crate::sawyer::SawyerTask,
    target: [f64; 3],
    close_from: usize,
    t: usize,
}

/// The Pick covering explorer's offset ranges (m): |dx|, |dy| ≤ this, dz ∈ [0, `COVER_DZ`].
const COVER_DXY: f64 = 0.04;
/// See [`COVER_DXY`].
const COVER_DZ: f64 = 0.1;

impl SawyerCoverExplorer {
    /// An explorer for `task` drawing from `rng`.
    pub fn new(task: crate::sawyer::SawyerTask, rng: onedemo_core::seed::Rng) -> Self {
        Self {
            rng,
            task,
            target: crate::sawyer::HAND_START,
            close_from: usize::MAX,
            t: 0,
        }
    }
}

impl SawyerCoverExplorer {
    /// This episode's target: Reach's point in the workspace; Pick's offset
    /// from the block.
    pub fn target(&self) -> [f64; 3] {
        self.target
    }
}

impl Policy for SawyerCoverExplorer {
    fn reset(&mut self, _task: onedemo_core::task::Task) {
        use crate::sawyer::{SawyerTask, WORKSPACE};
        use onedemo_core::seed::uniform;
        self.t = 0;
        match self.task {
            SawyerTask::Reach => {
                self.target = WORKSPACE.map(|[lo, hi]| uniform(&mut self.rng, lo, hi));
                self.close_from = usize::MAX;
            }
            SawyerTask::Pick => {
                self.target = [
                    uniform(&mut self.rng, -COVER_DXY, COVER_DXY),
                    uniform(&mut self.rng, -COVER_DXY, COVER_DXY),
                    uniform(&mut self.rng, 0.0, COVER_DZ),
                ];
                self.close_from = uniform(&mut self.rng, 0.0, 150.0) as usize;
            }
        }
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        use crate::sawyer::SawyerTask;
        let grip = if self.t >= self.close_from { 1.0 } else { -1.0 };
        self.t += 1;
        match self.task {
            SawyerTask::Reach => toward(obs, self.target, grip, action),
            SawyerTask::Pick => {
                let hand = [0, 1, 2].map(|k| f64::from(obs[k]));
                let block = [9, 10, 11].map(|k| f64::from(obs[k]));
                let to = [
                    block[0] + self.target[0],
                    block[1] + self.target[1],
                    block[2].max(BLOCK_HALF) + self.target[2],
                ];
                let off = ((hand[0] - to[0]).powi(2) + (hand[1] - to[1]).powi(2)).sqrt();
                let hover = to[2].max(block[2] + HOVER);
                if off > ALIGN && hand[2] < block[2] + HOVER / 2.0 {
                    toward(obs, [hand[0], hand[1], hover], grip, action);
                } else if off > ALIGN {
                    toward(obs, [to[0], to[1], hover], grip, action);
                } else {
                    toward(obs, to, grip, action);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sawyer::{SawyerTask, WORKSPACE};
    use onedemo_core::seed::Seeds;

    /// Reach's covering explorer steers toward a fresh in-workspace target
    /// each episode; Pick's aims near the block and closes from a drawn step.
    #[test]
    fn the_covering_explorer_draws_a_target_per_episode_and_steers_to_it() {
        let mut ex = SawyerCoverExplorer::new(SawyerTask::Reach, Seeds::new(4).rng("cover"));
        let mut obs = vec![0.0f32; 24];
        obs[..3].copy_from_slice(&[0.0, 0.6, 0.2]);
        let mut targets = vec![];
        for _ in 0..3 {
            ex.reset(onedemo_core::task::Task::Empty);
            for (k, [lo, hi]) in WORKSPACE.iter().enumerate() {
                assert!((*lo..=*hi).contains(&ex.target[k]));
            }
            let mut a = [0.0f32; 4];
            ex.act(&obs, &mut a);
            for k in 0..3 {
                let err = ex.target[k] - f64::from(obs[k]);
                assert!(f64::from(a[k]) * err >= 0.0, "moves toward the target");
            }
            assert_eq!(a[3], -1.0);
            targets.push(ex.target);
        }
        assert!(targets[0] != targets[1] && targets[1] != targets[2]);
        let mut pick = SawyerCoverExplorer::new(SawyerTask::Pick, Seeds::new(5).rng("cover"));
        pick.reset(onedemo_core::task::Task::Empty);
        assert!(pick.close_from < 150);
        let mut a = [0.0f32; 4];
        for _ in 0..150 {
            pick.act(&obs, &mut a);
        }
        assert_eq!(a[3], 1.0, "closed by the end");
    }
}
