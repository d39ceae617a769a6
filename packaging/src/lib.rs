//! Packs the workspace's FMUs: `cargo fmu build` (the `cargo-fmu` crate's
//! library) of every crate in [`FMU_CRATES`], into `target/fmu/<id>.fmu`
//! (FMI 2.0) and `target/fmu/fmi3/<id>.fmu` (FMI 3.0).

use std::path::{Path, PathBuf};

/// The FMU crates of the workspace, packed in this order (the last four are the
/// Reference FMUs ported to the layer, in `examples/`).
pub const FMU_CRATES: &[&str] =
    &["fmu-plant", "fmu-controller", "fmu-sensors", "dahlquist", "vanderpol", "bouncing-ball", "stair"];

/// The workspace root (the parent of this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("packaging sits in the workspace").to_path_buf()
}

/// Where cargo puts build output: CARGO_TARGET_DIR or `<root>/target`.
pub fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"))
}

/// Build and pack every FMU crate into `<target dir>/fmu`.
pub fn package_all(root: &Path) -> Result<Vec<PathBuf>, String> {
    package_into(root, &target_dir(root), FMU_CRATES)
}

/// Build `crates` with cargo's target directory `target` and pack them into
/// `<target>/fmu` (a separate `target` lets a test build FMUs while cargo
/// holds the lock of the workspace's own target directory): what
/// `cargo fmu build --manifest-path <root>/Cargo.toml -p <crate>... --fmi both`
/// does.
pub fn package_into(root: &Path, target: &Path, crates: &[&str]) -> Result<Vec<PathBuf>, String> {
    cargo_fmu::build(&cargo_fmu::Options {
        manifest_path: Some(root.join("Cargo.toml")),
        packages: crates.iter().map(|c| c.to_string()).collect(),
        fmi: cargo_fmu::Fmi::Both,
        out_dir: Some(target.join("fmu")),
        target_dir: Some(target.to_path_buf()),
        host: false,
    })
}
