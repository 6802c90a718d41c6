//! Sawyer Reach and Pick behaviours beyond the conformance suite: the
//! workspace clip, the grasp bonus's conditions, the contact flags.
//! Only with `--features mujoco`.
#![cfg(feature = "mujoco")]

use onedemo_core::prelude::*;
use onedemo_envs::sawyer::{Sawyer, SawyerTask, WORKSPACE};
use onedemo_envs::sawyer_expert::PickExpert;

#[test]
fn the_hand_target_is_clipped_to_the_workspace() {
    let mut env = Sawyer::new(SawyerTask::Reach).expect("env");
    for (axis, sign) in [
        (0, 1.0),
        (0, -1.0),
        (1, 1.0),
        (1, -1.0),
        (2, 1.0),
        (2, -1.0),
    ] {
        env.reset(3, None).expect("reset");
        let mut a = [0.0f32; 4];
        a[axis] = sign;
        let mut last = vec![];
        for _ in 0..100 {
            last = env.step(&a).expect("step").obs;
        }
        let bound = if sign > 0.0 {
            WORKSPACE[axis][1]
        } else {
            WORKSPACE[axis][0]
        };
        let reached = f64::from(last[axis]);
        assert!(
            (reached - bound).abs() < 0.01,
            "axis {axis} pushed to {sign}: hand at {reached}, bound {bound}"
        );
    }
}

/// The step's `grasp` reward part.
fn grasp(s: &StepOutcome) -> f32 {
    s.parts
        .iter()
        .find(|p| p.name == "grasp")
        .expect("part")
        .value
}

/// The Pick expert's grasp, then the gripper opened: the bonus needs both
/// fingers on the block *and* a closing command.
#[test]
fn the_grasp_bonus_needs_contact_and_closing() {
    let mut env = Sawyer::new(SawyerTask::Pick).expect("env");
    let mut expert = PickExpert;
    let mut obs = env.reset(5, None).expect("reset");
    let mut a = [0.0f32; 4];
    let mut grasped = false;
    for _ in 0..60 {
        expert.act(&obs, &mut a);
        let s = env.step(&a).expect("step");
        let bonus = grasp(&s);
        let both = s.obs[7] > 0.5 && s.obs[8] > 0.5;
        assert_eq!(
            bonus > 0.5,
            both && a[3] > 0.0,
            "bonus without its conditions"
        );
        grasped |= bonus > 0.5;
        obs = s.obs;
    }
    assert!(grasped, "the expert never grasped");
    // Contact is still there for a step with the gripper commanded open…
    let s = env.step(&[0.0, 0.0, 0.0, -0.5]).expect("step");
    let bonus = grasp(&s);
    assert_eq!(bonus, 0.0, "opening earns no bonus");
    // …and after a while open, the fingers have let go.
    let mut s = s;
    for _ in 0..20 {
        s = env.step(&[0.0, 0.0, 0.0, -1.0]).expect("step");
    }
    assert!(
        s.obs[7] < 0.5 && s.obs[8] < 0.5,
        "fingers still on the block"
    );
    assert!(s.obs[6] > 0.08, "gripper opening {}", s.obs[6]);
}

/// Reach's finger-contact flags (exempt from the constant-dimension check)
/// do fire when the hand closes on its distractor block.
#[test]
fn sawyer_reach_contact_flags_can_fire() {
    let mut env = Sawyer::new(SawyerTask::Reach).expect("env");
    let mut expert = PickExpert;
    let mut obs = env.reset(8, None).expect("reset");
    let mut a = [0.0f32; 4];
    let mut fired = [false; 2];
    for _ in 0..100 {
        expert.act(&obs, &mut a);
        obs = env.step(&a).expect("step").obs;
        fired[0] |= obs[7] > 0.5;
        fired[1] |= obs[8] > 0.5;
    }
    assert_eq!(fired, [true, true]);
}

/// Every MuJoCo task builds, resets and steps on a thread with half of
/// Rust's default 2 MiB stack (rayon's workers in `onedemo experiment` have
/// 2 MiB, and callers' frames take their share): MuJoCo 2.2.2's 2 MB
/// virtual file system must never be built on the stack.
#[test]
fn mujoco_tasks_run_on_a_one_mib_stack() {
    for id in [
        "reacher",
        "hopper",
        "sawyer-reach",
        "sawyer-pick",
        "cylinder",
    ] {
        let handle = std::thread::Builder::new()
            .stack_size(1 << 20)
            .spawn(move || {
                let mut env = onedemo_envs::make(id, Some(Backend::Mujoco)).expect("make");
                env.reset(0, None).expect("reset");
                let a = vec![0.1; env.spec().act_dim];
                env.step(&a).expect("step");
            })
            .expect("spawn");
        handle
            .join()
            .unwrap_or_else(|_| panic!("{id} failed on a 1 MiB stack"));
    }
}
