//! Generates bindings to `<mujoco/mujoco.h>` and links `libmujoco`.
//!
//! Paths: `MUJOCO_INCLUDE_DIR` (the directory holding `mujoco/mujoco.h`,
//! default `/usr/include`) and `MUJOCO_LIB_DIR` (holding `libmujoco.so`,
//! default the Debian multiarch directory). Debian ships no pkg-config file.

use std::path::PathBuf;

#[cfg(feature = "link")]
const HELP: &str = "MuJoCo headers not found: install Debian's packages with \
`apt-get install libmujoco-dev libclang-dev` (MuJoCo 2.2.2 and the libclang bindgen needs), \
or set MUJOCO_INCLUDE_DIR (the directory containing mujoco/mujoco.h) and MUJOCO_LIB_DIR";

/// Without the feature `link`: no bindings, no link (an empty crate).
#[cfg(not(feature = "link"))]
fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("bindings.rs"), "").expect("write bindings.rs");
}

#[cfg(feature = "link")]
fn main() {
    println!("cargo:rerun-if-env-changed=MUJOCO_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=MUJOCO_LIB_DIR");
    let include = std::env::var_os("MUJOCO_INCLUDE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/include"));
    let header = include.join("mujoco/mujoco.h");
    if !header.is_file() {
        panic!("{HELP} (looked for {})", header.display());
    }
    let lib_dir = std::env::var_os("MUJOCO_LIB_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
            PathBuf::from(format!("/usr/lib/{arch}-linux-gnu"))
        });
    println!("cargo:rustc-link-search=native={}", lib_dir.display());
    println!("cargo:rustc-link-lib=dylib=mujoco");
    println!("cargo:include={}", include.display());
    println!("cargo:rerun-if-changed={}", header.display());

    let bindings = bindgen::Builder::default()
        .header(header.to_string_lossy())
        .clang_arg(format!("-I{}", include.display()))
        .allowlist_function("mj.*")
        .allowlist_type("mj.*")
        .allowlist_var("mj.*")
        .derive_default(true)
        .layout_tests(false)
        .generate()
        .unwrap_or_else(|e| panic!("bindgen on {}: {e}. {HELP}", header.display()));
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindings
        .write_to_file(out.join("bindings.rs"))
        .expect("write bindings.rs");
}
