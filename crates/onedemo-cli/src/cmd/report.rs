//! `onedemo report`: the tables and curves of a manifest's runs, merged
//! from any number of run directories (one per shard, or one for all).

use onedemo_lab::manifest::{Manifest, collect, report_markdown, write_report};
use std::path::PathBuf;

/// Arguments of `onedemo report`.
#[derive(clap::Args)]
pub struct Args {
    /// The `--out` directories of `onedemo experiment --manifest` (e.g. one per shard).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The manifest: section titles, claims, and its order of entries, settings and envs.
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    /// Where report.md and the curves (<entry>/<setting>--<env>.svg/.png) go. Default: the first directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Collects, prints and writes the report.
pub fn run(args: Args) -> anyhow::Result<()> {
    for d in &args.dirs {
        anyhow::ensure!(d.is_dir(), "{}: no such directory", d.display());
    }
    let manifest = args.manifest.as_deref().map(Manifest::load).transpose()?;
    let cells = collect(&args.dirs)?;
    anyhow::ensure!(
        !cells.is_empty(),
        "no finished runs under {}",
        args.dirs
            .iter()
            .map(|d| d.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let out = args.out.unwrap_or_else(|| args.dirs[0].clone());
    std::fs::create_dir_all(&out)?;
    write_report(&cells, manifest.as_ref(), &out)?;
    println!("{}", report_markdown(&cells, manifest.as_ref()));
    println!("written: {}/report.md and the curves", out.display());
    Ok(())
}
