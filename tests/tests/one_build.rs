//! The README's two commands share one build (issue 24): every dependency
//! that `cargo run --release -p onedemo-cli` compiles is compiled with the
//! same features by `cargo test --workspace --release`, so the second command
//! recompiles nothing the first built. Cargo resolves features per command
//! (the CLI alone, or every member with its dev-dependencies); a crate built
//! with another feature set is rebuilt together with everything above it
//! (burn included). `crates/onedemo-cli/Cargo.toml` asks for the union.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// "name version" → features, for every package `cargo tree` lists.
fn features(args: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(repo())
        .args(["tree", "--locked", "--prefix", "none", "--no-dedupe"])
        .args(["--format", "{p}|{f}"])
        .args(args)
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "cargo tree {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Some((package, feats)) = line.split_once('|') else {
            continue;
        };
        // "name vX.Y.Z (path or proc-macro)": the name and version identify it.
        let id: Vec<&str> = package.split_whitespace().take(2).collect();
        map.entry(id.join(" "))
            .or_default()
            .extend(feats.split(',').filter(|f| !f.is_empty()).map(String::from));
    }
    map
}

#[test]
fn the_cli_build_and_the_workspace_test_build_resolve_the_same_features() {
    let cli = features(&["-p", "onedemo-cli", "-e", "normal,build"]);
    let workspace = features(&["--workspace", "-e", "normal,build,dev"]);
    assert!(cli.len() > 50, "cargo tree listed {} packages", cli.len());
    let differing: Vec<String> = cli
        .iter()
        .filter_map(|(id, f)| {
            let w = workspace.get(id)?;
            (w != f).then(|| {
                let only_ws: Vec<_> = w.difference(f).collect();
                format!("{id}: the workspace test build adds {only_ws:?}")
            })
        })
        .collect();
    assert!(
        differing.is_empty(),
        "the README's two commands would build these (and all above them) twice; \
         add the features to crates/onedemo-cli/Cargo.toml:\n{}",
        differing.join("\n")
    );
}
