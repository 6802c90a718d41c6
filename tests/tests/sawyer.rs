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

/// Reach's goal is its task (version 2, issue 31): the same drawn task from
/// two reset seeds poses the same goal from different block positions; no
/// task means the reset seed's own draw; Pick has no drawn task.
#[test]
fn reach_poses_the_drawn_task_from_any_start() {
    let mut env = Sawyer::new(SawyerTask::Reach).expect("env");
    assert_eq!(env.spec().version, 2);
    let a = env.reset(11, Some(Task::Drawn { seed: 5 })).expect("reset");
    assert_eq!(env.task(), Task::Drawn { seed: 5 });
    let b = env.reset(12, Some(Task::Drawn { seed: 5 })).expect("reset");
    assert_eq!(a[15..18], b[15..18], "the same goal");
    assert_ne!(a[9..11], b[9..11], "another block position");
    let c = env.reset(5, None).expect("reset");
    assert_eq!(env.task(), Task::Drawn { seed: 5 });
    assert_eq!(a[15..18], c[15..18]);
    let d = env.reset(6, None).expect("reset");
    assert_ne!(a[15..18], d[15..18]);
    let mut pick = Sawyer::new(SawyerTask::Pick).expect("env");
    assert!(pick.reset(1, Some(Task::Drawn { seed: 1 })).is_err());
    assert_eq!(pick.task(), Task::Empty);
}

/// Reacher's target is its task too (version 2, the same protocol fix as
/// Sawyer Reach): the same `Task::Drawn` poses the same target from another
/// reset seed, with another arm start; an unrelated task is refused.
#[test]
fn reacher_poses_the_drawn_target_from_any_start() {
    let mut env = onedemo_envs::make("reacher", Some(Backend::Mujoco)).expect("env");
    assert_eq!(env.spec().version, 2);
    let a = env.reset(11, Some(Task::Drawn { seed: 5 })).expect("reset");
    assert_eq!(env.task(), Task::Drawn { seed: 5 });
    let b = env.reset(12, Some(Task::Drawn { seed: 5 })).expect("reset");
    assert_eq!(a[4..6], b[4..6], "the same target");
    assert_ne!(a[0..4], b[0..4], "another arm start");
    let c = env.reset(5, None).expect("reset");
    assert_eq!(env.task(), Task::Drawn { seed: 5 });
    assert_eq!(a[4..6], c[4..6]);
    let d = env.reset(6, None).expect("reset");
    assert_ne!(a[4..6], d[4..6]);
    assert!(env.reset(1, Some(Task::Goal { index: 0 })).is_err());
}

/// The covering explorer (issue 31 § 3) reaches the target it drew: the
/// episode ends within 2 cm of it, and targets differ between episodes. On
/// Pick it closes the gripper near the block.
#[test]
fn the_covering_explorer_reaches_its_own_targets() {
    use onedemo_envs::covering::covering_explorer;
    use onedemo_envs::sawyer_expert::SawyerCoverExplorer;
    let mut env = Sawyer::new(SawyerTask::Reach).expect("env");
    let mut ex = SawyerCoverExplorer::new(
        SawyerTask::Reach,
        onedemo_core::seed::Seeds::new(3).rng("cover"),
    );
    let mut ends = vec![];
    for seed in 0..4 {
        let ep = rollout(&mut env, &mut ex, seed, None).expect("rollout");
        let t = &ep.trajectory;
        let last = t.obs(t.len());
        let target = ex.target();
        let miss: f64 = (0..3)
            .map(|k| (f64::from(last[k]) - target[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(miss < 0.02, "ended {miss} m from its target {target:?}");
        ends.push([last[0], last[1], last[2]]);
    }
    for w in ends.windows(2) {
        let d: f32 = (0..3)
            .map(|k| (w[0][k] - w[1][k]).powi(2))
            .sum::<f32>()
            .sqrt();
        assert!(d > 0.02, "the episodes end at different places: {ends:?}");
    }
    // Every end lies in the workspace (the hand tracks the clipped target).
    for e in &ends {
        for (k, [lo, hi]) in WORKSPACE.iter().enumerate() {
            assert!(
                f64::from(e[k]) > lo - 0.03 && f64::from(e[k]) < hi + 0.03,
                "{e:?}"
            );
        }
    }
    assert!(covering_explorer("sawyer-pick", onedemo_core::seed::Seeds::new(1).rng("c")).is_some());
    assert!(covering_explorer("hopper", onedemo_core::seed::Seeds::new(1).rng("c")).is_none());
}

/// The view without the task entries on the real env: 18 entries, the
/// hand and block where they were (the scripted explorers read them there).
#[test]
fn the_view_without_task_keeps_hand_and_block_in_place() {
    use onedemo_envs::view::{ObservationView, Viewed};
    let env = Sawyer::new(SawyerTask::Reach).expect("env");
    let view = ObservationView::without_task(env.spec()).expect("view");
    assert_eq!(view.spec().obs_dim, 18);
    assert_eq!(view.spec().goal_space, vec![0, 1, 2]);
    let mut full = Sawyer::new(SawyerTask::Reach).expect("env");
    let o = full.reset(4, None).expect("reset");
    let mut seen = Viewed::new(Box::new(env), view);
    let v = seen.reset(4, None).expect("reset");
    assert_eq!(v.len(), 18);
    assert_eq!(v[..15], o[..15]);
    assert_eq!(v[15..18], o[18..21]);
}
