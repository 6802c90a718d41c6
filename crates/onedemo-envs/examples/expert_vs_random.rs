//! Prints each env's expert and random scores over 20 seeded episodes.
use onedemo_core::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for e in onedemo_envs::list() {
        let id = &e.spec.id;
        let mut env = onedemo_envs::make(id, None)?;
        let mut expert = onedemo_envs::expert(id)?;
        let mut random = RandomPolicy::new(Seeds::new(0).rng("random"));
        let (mut ex, mut rn) = (vec![], vec![]);
        for seed in 0..20 {
            ex.push(rollout(env.as_mut(), &mut expert, seed, None)?.trajectory.score(e.spec.metric));
            rn.push(rollout(env.as_mut(), &mut random, seed, None)?.trajectory.score(e.spec.metric));
        }
        let stats = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            let worst = v.iter().cloned().fold(f64::INFINITY, f64::min);
            (m, worst)
        };
        println!("{id:18} expert mean/worst {:?}  random mean/worst {:?}", stats(&ex), stats(&rn));
    }
    Ok(())
}
