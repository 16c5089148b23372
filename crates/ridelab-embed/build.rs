//! Build the libraries that `ridelab export` writes (docs/model.md §15) and leave them in
//! `OUT_DIR` for `include_bytes!`: a nested `cargo build --release -p ridelab-ffi -p
//! ridelab-fmu` of this workspace, in its own target folder (`<target>/ridelab-embed`,
//! shared by the debug and release builds), with the user's RUSTFLAGS and any clippy
//! wrapper removed, so the libraries are the portable baseline build for the host and carry
//! no debug information. The same happens under `cargo install --path crates/ridelab`
//! (the sources are the workspace's), so the installed binary carries them too.
//!
//! On a host other than x86_64 Linux (the FMU's `linux64`) nothing is built and the
//! files are empty; `ridelab export` then says so.

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

const FILES: [(&str, &str); 3] = [
    ("libridelab_controller.a", "libridelab_controller.a"),
    ("libridelab_controller.so", "libridelab_controller.so"),
    ("libridelab_fmu.so", "ridelab_fmu.so"),
];

fn main() {
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    let root = manifest.join("../..");
    for watched in [
        "crates/ridelab-ffi/src",
        "crates/ridelab-ffi/Cargo.toml",
        "crates/ridelab-fmu/src",
        "crates/ridelab-fmu/Cargo.toml",
        "crates/ridelab-control/src",
        "crates/ridelab-control/Cargo.toml",
        "Cargo.lock",
        "Cargo.toml",
    ] {
        println!("cargo:rerun-if-changed={}", root.join(watched).display());
    }
    let out = PathBuf::from(env::var("OUT_DIR").unwrap());
    let target = env::var("TARGET").unwrap_or_default();
    let host = env::var("HOST").unwrap_or_default();
    let supported = target == "x86_64-unknown-linux-gnu" && target == host;
    println!("cargo:rustc-env=RIDELAB_EMBED_TARGET={target}");
    println!(
        "cargo:rustc-env=RIDELAB_EMBED_BUILT={}",
        if supported { "1" } else { "0" }
    );
    if !supported {
        for (_, to) in FILES {
            std::fs::write(out.join(to), b"").unwrap();
        }
        return;
    }
    // <target>/<profile>/build/ridelab-embed-<hash>/out → <target>/ridelab-embed
    let target_dir = out
        .ancestors()
        .nth(4)
        .map(|t| t.join("ridelab-embed"))
        .unwrap_or_else(|| out.join("target"));
    let cargo = env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.args([
        "build",
        "--release",
        "--quiet",
        "-p",
        "ridelab-ffi",
        "-p",
        "ridelab-fmu",
    ])
    .arg("--manifest-path")
    .arg(root.join("Cargo.toml"))
    .arg("--target-dir")
    .arg(&target_dir)
    .env("CARGO_PROFILE_RELEASE_DEBUG", "false")
    .env("CARGO_PROFILE_RELEASE_STRIP", "debuginfo")
    .env("CARGO_PROFILE_RELEASE_LTO", "true")
    .env("CARGO_PROFILE_RELEASE_CODEGEN_UNITS", "1");
    for var in [
        "RUSTFLAGS",
        "CARGO_ENCODED_RUSTFLAGS",
        "CARGO_BUILD_RUSTFLAGS",
        "CARGO_TARGET_DIR",
        "CARGO_BUILD_TARGET",
        "RUSTC_WORKSPACE_WRAPPER",
        "CLIPPY_ARGS",
        "CARGO_PRIMARY_PACKAGE",
    ] {
        cmd.env_remove(var);
    }
    let output = cmd.output().expect("run cargo for the exported libraries");
    if !output.status.success() {
        panic!(
            "building ridelab-ffi and ridelab-fmu for `ridelab export` failed:\n{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
    }
    let release = target_dir.join("release");
    for (from, to) in FILES {
        copy(&release.join(from), &out.join(to));
    }
}

fn copy(from: &Path, to: &Path) {
    std::fs::copy(from, to)
        .unwrap_or_else(|e| panic!("{} → {}: {e}", from.display(), to.display()));
}
