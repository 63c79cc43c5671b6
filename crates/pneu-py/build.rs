//! With the `fmu-binary` feature, builds the FMU library (`crates/pneu-fmi`, a cdylib) in a
//! target folder of its own and leaves it in `OUT_DIR/pneu_fmu.so`, which the module embeds
//! (`pneu fmu export` writes it into every FMU). Cargo cannot depend on a cdylib, hence the
//! nested build; it shares the outer build's job slots (the jobserver) and cache folder.

// a build script reports failure by panicking
#![allow(clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_FMU_BINARY").is_none() {
        return;
    }
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let root = manifest.join("../..");
    for dir in ["crates/pneu-fmi", "crates/pneu-fmu", "crates/pneu-sim", "crates/pneu-core", "Cargo.lock"] {
        println!("cargo:rerun-if-changed={}", root.join(dir).display());
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let target = out.join("fmu-target");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "-p", "pneu-fmi", "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target)
        // the outer build's target and flags are the extension module's, not the library's
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("RUSTFLAGS")
        .status()
        .expect("running cargo for the FMU library");
    assert!(status.success(), "building the FMU library (crates/pneu-fmi) failed");
    let lib = target.join("release/libpneu_fmi.so");
    std::fs::copy(&lib, out.join("pneu_fmu.so")).expect("copying the FMU library");
}
