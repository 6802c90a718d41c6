//! `onedemo envs`.

/// Arguments of `onedemo envs`.
#[derive(clap::Args)]
pub struct Args {
    /// Print the specs as JSON lines instead of a table.
    #[arg(long)]
    json: bool,
}

/// Prints the registry.
pub fn run(args: Args) -> anyhow::Result<()> {
    let entries = onedemo_envs::list();
    if args.json {
        for e in &entries {
            println!("{}", serde_json_line(&e.spec)?);
        }
        return Ok(());
    }
    println!(
        "{:<18} {:<13} {:>4} {:>4} {:>6} {:>6} {:<13} {:>5}  expert",
        "id", "backends", "obs", "act", "T", "dt", "metric", "tasks"
    );
    for e in entries {
        let s = &e.spec;
        let backends: Vec<_> = e.backends.iter().map(|b| b.name()).collect();
        println!(
            "{:<18} {:<13} {:>4} {:>4} {:>6} {:>6} {:<13} {:>5}  {}",
            s.id,
            backends.join(","),
            s.obs_dim,
            s.act_dim,
            s.horizon,
            s.dt,
            s.metric.name(),
            s.num_tasks,
            e.expert
        );
    }
    Ok(())
}

fn serde_json_line(spec: &onedemo_core::env::EnvSpec) -> anyhow::Result<String> {
    Ok(format!(
        "{{\"id\":\"{}\",\"version\":{},\"backend\":\"{}\",\"obs_dim\":{},\"act_dim\":{},\"horizon\":{},\"dt\":{},\"metric\":\"{}\",\"num_tasks\":{}}}",
        spec.id,
        spec.version,
        spec.backend.name(),
        spec.obs_dim,
        spec.act_dim,
        spec.horizon,
        spec.dt,
        spec.metric.name(),
        spec.num_tasks
    ))
}
