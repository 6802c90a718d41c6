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
