//! Rendering in the env contract (issue 30), held for every registered env
//! and backend (MuJoCo ones with `--features mujoco`, which renders through
//! EGL on Mesa's software rasteriser: this is CI's MuJoCo frame).

use onedemo_core::prelude::*;
use onedemo_core::render::{Camera, Frame, RenderError, RenderSpec};
use onedemo_tests::{all_envs, make};

/// The share of pixels that differ from the most common colour.
fn detail(f: &Frame) -> f64 {
    let mut counts = std::collections::HashMap::new();
    for px in f.rgb.chunks_exact(3) {
        *counts.entry([px[0], px[1], px[2]]).or_insert(0usize) += 1;
    }
    let top = counts.values().copied().max().unwrap_or(0);
    1.0 - top as f64 / (f.rgb.len() / 3) as f64
}

fn steps(env: &mut dyn Env, n: usize, seed: u64) {
    let mut policy = RandomPolicy::new(Seeds::new(seed).rng("render"));
    let mut a = vec![0.0; env.spec().act_dim];
    let mut obs = vec![0.0; env.spec().obs_dim];
    for _ in 0..n {
        policy.act(&obs, &mut a);
        let s = env.step(&a).expect("step");
        obs = s.obs;
        if s.terminated || s.truncated {
            break;
        }
    }
}

#[test]
fn every_env_renders_a_deterministic_picture_of_its_state() {
    let size = RenderSpec::new(96, 64);
    for (id, b) in all_envs() {
        let mut env = make(&id, b);
        assert_eq!(
            env.render(&size),
            Err(RenderError::NotReset { env: id.clone() }),
            "{id}: a render before reset"
        );
        env.reset(5, None).expect("reset");
        let first = env.render(&size).unwrap_or_else(|e| panic!("{id}: {e}"));
        assert_eq!((first.width, first.height), (96, 64), "{id}");
        assert_eq!(first.rgb.len(), 96 * 64 * 3, "{id}");
        assert!(
            detail(&first) > 0.02,
            "{id}: the frame is nearly blank ({:.4} of pixels off the background)",
            detail(&first)
        );
        assert_eq!(
            env.render(&size).expect("again"),
            first,
            "{id}: same state, same pixels"
        );
        // Rendering does not change the episode: an env that rendered and
        // one that did not step to the same observations.
        let mut quiet = make(&id, b);
        quiet.reset(5, None).expect("reset");
        steps(env.as_mut(), 40, 1);
        steps(quiet.as_mut(), 40, 1);
        let moved = env.render(&size).expect("after steps");
        assert_ne!(moved, first, "{id}: the picture changes with the state");
        let a = vec![0.0; env.spec().act_dim];
        if let (Ok(x), Ok(y)) = (env.step(&a), quiet.step(&a)) {
            assert_eq!(x.obs, y.obs, "{id}: rendering changed the state");
        }
        // A fresh env in the same state draws the same frame.
        let mut fresh = make(&id, b);
        fresh.reset(5, None).expect("reset");
        steps(fresh.as_mut(), 40, 1);
        assert_eq!(
            fresh.render(&size).expect("fresh"),
            moved,
            "{id}: fresh env"
        );
    }
}

#[test]
fn bad_sizes_and_unknown_cameras_are_typed_errors() {
    for (id, b) in all_envs() {
        let mut env = make(&id, b);
        env.reset(0, None).expect("reset");
        assert_eq!(
            env.render(&RenderSpec::new(8, 64)),
            Err(RenderError::BadSize {
                width: 8,
                height: 64
            }),
            "{id}"
        );
        let named = RenderSpec {
            camera: Camera::Named("no-such-camera".into()),
            ..RenderSpec::new(64, 64)
        };
        match env.render(&named) {
            Err(RenderError::UnknownCamera { camera, known, .. }) => {
                assert_eq!(camera, "no-such-camera");
                assert!(known.starts_with("default"), "{id}: {known}");
            }
            other => panic!("{id}: {other:?}"),
        }
    }
}

/// "The agent moved → the pixels in its region differ": point-multi-goal's
/// agent is drawn where its observed position maps to, and nowhere else
/// changes but its trail.
#[test]
fn the_point_agent_is_drawn_where_it_is() {
    let mut env = make("point-multi-goal", Backend::Rapier);
    let size = RenderSpec::new(200, 200);
    let obs = env.reset(3, None).expect("reset");
    let before = env.render(&size).expect("render");
    // The arena [-1, 1]² fills the frame with a 5% margin, y up.
    let px = |x: f32, y: f32| {
        let s = 200.0 / 2.1;
        ((100.0 + x * s) as u32, (100.0 - y * s) as u32)
    };
    let (ax, ay) = px(obs[0], obs[1]);
    assert_eq!(
        before.pixel(ax, ay),
        [0, 114, 178],
        "the agent's colour at its position"
    );
    let mut last = obs;
    for _ in 0..60 {
        last = env.step(&[1.0, 1.0]).expect("step").obs;
    }
    let after = env.render(&size).expect("render");
    let (bx, by) = px(last[0], last[1]);
    assert!((bx, by) != (ax, ay));
    assert_eq!(after.pixel(bx, by), [0, 114, 178], "the agent moved there");
    assert_ne!(after.pixel(ax, ay), [0, 114, 178], "and left its start");
    // The far corner (a wall region the agent never reached) is unchanged.
    assert!(!after.region_differs(&before, 0, 190, 10, 200));
}
