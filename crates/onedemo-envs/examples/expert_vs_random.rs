//! Each env's expert against the uniform random policy over 20 seeded
//! episodes (seeds 0..20): mean ± std and worst of the env's metric, and the
//! margin (expert − random) / |random|. The figures in docs/environments.md
//! come from this command:
//!
//! ```text
//! cargo run --release -p onedemo-envs --example expert_vs_random
//! ```

use onedemo_core::prelude::*;

fn summary(v: &[f64]) -> (f64, f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
    (m, s, v.iter().cloned().fold(f64::INFINITY, f64::min))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("| env | metric | expert mean ± std (worst) | random mean ± std (worst) | margin |");
    println!("|---|---|---|---|---|");
    for e in onedemo_envs::list() {
        let id = &e.spec.id;
        let mut env = onedemo_envs::make(id, None)?;
        let mut expert = onedemo_envs::expert(id)?;
        let mut random = RandomPolicy::new(Seeds::new(0).rng("random-policy"));
        let (mut ex, mut rn) = (vec![], vec![]);
        for seed in 0..20 {
            ex.push(
                rollout(env.as_mut(), &mut expert, seed, None)?
                    .trajectory
                    .score(e.spec.metric),
            );
            rn.push(
                rollout(env.as_mut(), &mut random, seed, None)?
                    .trajectory
                    .score(e.spec.metric),
            );
        }
        let (em, es, ew) = summary(&ex);
        let (rm, rs, rw) = summary(&rn);
        println!(
            "| {id} | {} | {em:.4} ± {es:.4} ({ew:.4}) | {rm:.4} ± {rs:.4} ({rw:.4}) | {:.2} |",
            e.spec.metric.name(),
            (em - rm) / rm.abs()
        );
    }
    Ok(())
}
