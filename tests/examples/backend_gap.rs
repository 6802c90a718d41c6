//! Prints rapier vs MuJoCo point-mass states under a constant action (a
//! diagnostic for the cross-backend tolerance). `--features mujoco`.
use onedemo_core::prelude::*;
fn main() {
    let mut r = onedemo_envs::make("point-multi-goal", Some(Backend::Rapier)).expect("rapier");
    let mut m = onedemo_envs::make("point-multi-goal", Some(Backend::Mujoco)).expect("mujoco");
    let a = r.reset(0, None).expect("reset");
    let b = m.reset(0, None).expect("reset");
    println!("start {:?} {:?}", &a[..4], &b[..4]);
    for k in 1..=100 {
        let act = if k <= 50 { [0.5, 0.0] } else { [0.0, 0.0] };
        let x = r.step(&act).expect("step").obs;
        let y = m.step(&act).expect("step").obs;
        if [1, 2, 10, 50, 51, 100].contains(&k) {
            println!("step {k}: rapier {:?} mujoco {:?}", &x[..4], &y[..4]);
        }
    }
}
