//! How the FMU binaries are built: cargo-zigbuild against GLIBC_2.17 where
//! it is available on x86_64 Linux, else the host toolchain.

use std::path::{Path, PathBuf};

/// The glibc version the Linux binaries are linked against by default: old
/// enough for RHEL/Rocky 7-8, Ubuntu 18.04+ and Debian 9+ (`FMU_GLIBC` overrides).
pub const DEFAULT_GLIBC: &str = "2.17";

/// How the FMU binaries are built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Toolchain {
    /// `cargo zigbuild --target <triple>.<glibc>`: links against an old glibc
    /// so the binaries load on older Linux distributions than the build host.
    Zig { cargo_zigbuild: PathBuf, triple: String, glibc: String },
    /// Plain `cargo build --release` for the host.
    Host,
}

/// `name` in the workspace's venv (`<root>/.venv/bin`, where the project's
/// scripts/venv.sh installs cargo-zigbuild and ziglang) or on PATH.
pub fn find_program(root: &Path, name: &str) -> Option<PathBuf> {
    let venv = root.join(".venv").join("bin").join(name);
    if venv.is_file() {
        return Some(venv);
    }
    std::env::split_paths(&std::env::var_os("PATH")?).map(|d| d.join(name)).find(|p| p.is_file())
}

/// PATH with the venv's bin first, so cargo-zigbuild finds zig (`python3 -m
/// ziglang`, from the venv) without an activated venv.
pub fn path_with_venv(root: &Path) -> std::ffi::OsString {
    let mut dirs = vec![root.join(".venv").join("bin")];
    if let Some(path) = std::env::var_os("PATH") {
        dirs.extend(std::env::split_paths(&path));
    }
    std::env::join_paths(dirs).unwrap_or_default()
}

/// The toolchain to use: zig where it is available on x86_64 Linux (unless
/// `FMU_HOST_BUILD=1`), else the host's, with a warning saying what that
/// costs. `root`: the workspace root, whose `.venv/bin` is searched first.
pub fn choose(root: &Path) -> Toolchain {
    if !(cfg!(target_os = "linux") && cfg!(target_arch = "x86_64") && cfg!(target_env = "gnu")) {
        return Toolchain::Host;
    }
    if std::env::var_os("FMU_HOST_BUILD").is_some_and(|v| v == "1") {
        eprintln!("cargo fmu: FMU_HOST_BUILD=1: building for this host's glibc");
        return Toolchain::Host;
    }
    let glibc = std::env::var("FMU_GLIBC").unwrap_or_else(|_| DEFAULT_GLIBC.to_string());
    match find_program(root, "cargo-zigbuild") {
        Some(cargo_zigbuild) => {
            Toolchain::Zig { cargo_zigbuild, triple: "x86_64-unknown-linux-gnu".to_string(), glibc }
        }
        None => {
            eprintln!(
                "cargo fmu: warning: cargo-zigbuild not found (in .venv/bin or on PATH); building with the host \
                 toolchain, so the binaries need this machine's glibc and may not load on older Linux \
                 distributions. `pip install cargo-zigbuild ziglang` gives GLIBC_{glibc} builds; --host asks \
                 for a host build without this warning."
            );
            Toolchain::Host
        }
    }
}
