//! The MuJoCo backend's cost: env steps of every task on MuJoCo (the point
//! tasks vs rapier in `env_step`), random actions with resets as episodes
//! end; and the safe wrapper's `Sim::step` against a bare `mj_step` on the
//! same model, for the point arena and Hopper (issue 6's ≤ 5% overhead goal).
//! `cargo bench -p onedemo-envs --features mujoco --bench mujoco_step`

#![allow(missing_docs)] // criterion_group! generates undocumented items.
#![allow(unsafe_code)] // the bare mj_step baseline

use criterion::{Criterion, criterion_group, criterion_main};
use onedemo_core::prelude::*;
use onedemo_envs::hopper::HOPPER_MJCF;
use onedemo_envs::mujoco::Sim;
use onedemo_envs::mujoco::point::POINT_MJCF;
use std::hint::black_box;

fn env_steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("mujoco_env_step");
    for id in [
        "point-chase",
        "point-multi-goal",
        "cylinder",
        "reacher",
        "hopper",
        "sawyer-reach",
        "sawyer-pick",
    ] {
        let mut env = onedemo_envs::make(id, Some(Backend::Mujoco)).expect("make");
        let mut policy = RandomPolicy::new(Seeds::new(0).rng("bench"));
        let mut obs = env.reset(0, None).expect("reset");
        let mut a = vec![0.0; env.spec().act_dim];
        let mut seed = 0;
        g.bench_function(id, |b| {
            b.iter(|| {
                policy.act(&obs, &mut a);
                let s = env.step(black_box(&a)).expect("step");
                obs = if s.truncated || s.terminated {
                    seed += 1;
                    env.reset(seed, None).expect("reset")
                } else {
                    s.obs
                };
            })
        });
    }
    g.finish();
}

/// `Sim::step` vs bare `mj_step` on `xml`, with the same constant controls
/// and a reset every 400 steps in both loops.
fn wrapper_pair(c: &mut Criterion, name: &str, xml: &str) {
    let mut g = c.benchmark_group(format!("mj_step {name}"));
    let mut sim = Sim::from_xml_str(xml, name).expect("load");
    let ctrl: Vec<f64> = (0..sim.nu()).map(|k| 0.3 - 0.25 * k as f64).collect();
    sim.set_ctrl(&ctrl).expect("ctrl");
    g.bench_function("wrapper Sim::step", |b| {
        b.iter(|| {
            if sim.steps() > 400 {
                sim.reset();
                sim.set_ctrl(&ctrl).expect("ctrl");
            }
            sim.step().expect("step");
        })
    });
    let mut raw = Sim::from_xml_str(xml, name).expect("load");
    raw.set_ctrl(&ctrl).expect("ctrl");
    let (m, d) = raw.as_raw();
    let mut k = 0u32;
    g.bench_function("bare mj_step", |b| {
        b.iter(|| {
            k += 1;
            if k > 400 {
                k = 0;
                // SAFETY: m and d come from a live Sim that nothing else
                // uses; ctrl holds nu values. The same reset and controls
                // as the wrapper's loop, so both simulate the same.
                unsafe {
                    onedemo_mujoco_sys::mj_resetData(m, d);
                    for (j, c) in ctrl.iter().enumerate() {
                        (*d).ctrl.add(j).write(*c);
                    }
                }
            }
            // SAFETY: as above.
            unsafe { onedemo_mujoco_sys::mj_step(m, black_box(d)) };
        })
    });
    g.finish();
}

fn wrapper_overhead(c: &mut Criterion) {
    wrapper_pair(c, "point", POINT_MJCF);
    wrapper_pair(c, "hopper", HOPPER_MJCF);
}

criterion_group!(benches, env_steps, wrapper_overhead);
criterion_main!(benches);
