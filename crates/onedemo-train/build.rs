//! Embeds the repository's default demo sets (`assets/demos/<env>/` and
//! `assets/demos/mujoco/<env>/`, not the validation and held-out sets) and
//! configs (`configs/**.toml`) into the library, so an installed `onedemo`
//! works from any directory (src/builtin.rs). It reads them through
//! `builtin/demos` and `builtin/configs`, links inside the crate, so the
//! packaged crate (which holds the files themselves) builds the same.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn files(root: &Path, dir: &Path, ext: &str, skip: &[&str], out: &mut Vec<(String, PathBuf)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for path in paths {
        let rel = path
            .strip_prefix(root)
            .map(|p| p.to_string_lossy().replace('\\', "/"))
            .unwrap_or_default();
        if path.is_dir() {
            if !skip.contains(&rel.as_str()) {
                files(root, &path, ext, skip, out);
            }
        } else if rel.ends_with(ext) {
            out.push((rel, path));
        }
    }
}

fn table(name: &str, entries: &[(String, PathBuf)]) -> String {
    let mut s = format!("pub(crate) static {name}: &[(&str, &str)] = &[\n");
    for (key, path) in entries {
        let _ = writeln!(
            s,
            "    ({key:?}, include_str!({:?})),",
            path.display().to_string()
        );
    }
    s.push_str("];\n");
    s
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    // builtin/demos and builtin/configs: links to the repository's
    // assets/demos and configs, packaged as files (Cargo.toml's comment).
    let demos_root = manifest.join("builtin/demos");
    let configs_root = manifest.join("builtin/configs");
    if !demos_root.is_dir() || !configs_root.is_dir() {
        panic!(
            "{} and {} are missing: they link to the repository's assets/demos and configs",
            demos_root.display(),
            configs_root.display()
        );
    }
    println!("cargo:rerun-if-changed={}", demos_root.display());
    println!("cargo:rerun-if-changed={}", configs_root.display());
    let mut demos = vec![];
    files(
        &demos_root,
        &demos_root,
        ".json",
        &["validation", "heldout"],
        &mut demos,
    );
    let mut configs = vec![];
    files(&configs_root, &configs_root, ".toml", &[], &mut configs);
    for (_, p) in demos.iter().chain(&configs) {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap_or_default()).join("builtin_assets.rs");
    let code = table("DEMOS", &demos) + &table("CONFIGS", &configs);
    if let Err(e) = std::fs::write(&out, code) {
        panic!("writing {}: {e}", out.display());
    }
}
