//! Every relative link in the repository's markdown resolves, and every
//! `docs/…` path a source comment cites exists: the docs travel with the
//! code (a clone stands alone).

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Files under `dir` ending in `ext`, skipping build output and run dirs.
fn files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if p.is_dir() {
            if !(name.starts_with('.') || name == "target" || name == "runs") {
                files(&p, ext, out);
            }
        } else if name.ends_with(ext) {
            out.push(p);
        }
    }
}

/// The targets of `[text](target)` links outside code spans and fences.
fn markdown_links(text: &str) -> Vec<String> {
    let mut links = vec![];
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        // Drop inline code spans.
        let mut plain = String::new();
        for (i, part) in line.split('`').enumerate() {
            if i % 2 == 0 {
                plain.push_str(part);
            }
        }
        let mut rest = plain.as_str();
        while let Some(i) = rest.find("](") {
            rest = &rest[i + 2..];
            let end = rest.find(')').unwrap_or(rest.len());
            links.push(rest[..end].trim().to_string());
            rest = &rest[end..];
        }
    }
    links
}

fn is_relative(link: &str) -> bool {
    !(link.is_empty()
        || link.starts_with('#')
        || link.contains("://")
        || link.starts_with("mailto:"))
}

#[test]
fn every_relative_markdown_link_resolves() {
    let mut mds = vec![];
    files(&repo(), ".md", &mut mds);
    assert!(mds.len() > 10, "found only {} markdown files", mds.len());
    let mut broken = vec![];
    for md in &mds {
        let text = std::fs::read_to_string(md).expect("read");
        for link in markdown_links(&text).into_iter().filter(|l| is_relative(l)) {
            let path = link.split('#').next().unwrap_or_default();
            let path = path.split_whitespace().next().unwrap_or_default();
            if !md.parent().expect("parent").join(path).exists() {
                broken.push(format!("{}: {link}", md.display()));
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

/// `docs/…` paths in `text` (up to the first character that cannot be in one).
fn docs_paths(text: &str) -> Vec<String> {
    let mut paths = vec![];
    let mut rest = text;
    while let Some(i) = rest.find("docs/") {
        let before = rest[..i].chars().next_back();
        let tail = &rest[i..];
        let end = tail
            .find(|c: char| !(c.is_ascii_alphanumeric() || "/._-".contains(c)))
            .unwrap_or(tail.len());
        let p = tail[..end].trim_end_matches(['.', '/']);
        // Only whole paths (not `../shared/docs/` or `crates/x/docs/`).
        if before.is_none_or(|c| !(c.is_ascii_alphanumeric() || "/._-".contains(c)))
            && p.contains('.')
        {
            paths.push(p.to_string());
        }
        rest = &tail[end.max(5)..];
    }
    paths
}

#[test]
fn every_docs_path_cited_in_the_source_exists() {
    let mut sources = vec![];
    for dir in ["crates", "tests", "scripts"] {
        files(&repo().join(dir), ".rs", &mut sources);
    }
    let mut n = 0;
    let mut missing = vec![];
    // This file's own scanner examples are not citations.
    for src in sources.iter().filter(|s| !s.ends_with("doc_links.rs")) {
        let text = std::fs::read_to_string(src).expect("read");
        for p in docs_paths(&text) {
            n += 1;
            if !repo().join(&p).exists() {
                missing.push(format!("{}: {p}", src.display()));
            }
        }
    }
    assert!(n > 20, "found only {n} docs/ citations");
    assert!(missing.is_empty(), "missing:\n{}", missing.join("\n"));
}

#[test]
fn the_link_scanners_find_what_they_should() {
    let md = "see [a](docs/a.md#x), [web](https://x.y), `[no](code.md)`\n```\n[no](fence.md)\n```\n[b](../b.md)";
    assert_eq!(
        markdown_links(md),
        ["docs/a.md#x", "https://x.y", "../b.md"]
    );
    let rs = "//! (docs/algorithm.md, §3) and docs/results/bench/x.txt. Not ../shared/docs/y.md";
    assert_eq!(
        docs_paths(rs),
        ["docs/algorithm.md", "docs/results/bench/x.txt"]
    );
}
