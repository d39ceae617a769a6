//! What cargo says about the crates (`cargo metadata`) and builds
//! (`cargo build --message-format=json`: the path of each built cdylib).

use crate::toolchain::{path_with_venv, Toolchain};
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A package with a cdylib library target.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Package {
    pub name: String,
    pub manifest_path: PathBuf,
}

/// What `cargo metadata --no-deps` gives.
#[derive(Debug, Clone)]
pub struct Metadata {
    pub workspace_root: PathBuf,
    pub target_directory: PathBuf,
    /// Every workspace package: (package, has a cdylib library target).
    pub packages: Vec<(Package, bool)>,
}

fn cargo() -> std::ffi::OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}

fn json_output(cmd: &mut Command) -> Result<Value, String> {
    let out = cmd.output().map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!("{cmd:?} failed ({}):\n{}", out.status, String::from_utf8_lossy(&out.stderr)));
    }
    serde_json::from_slice(&out.stdout).map_err(|e| format!("{cmd:?}: not JSON: {e}"))
}

fn str_field<'a>(v: &'a Value, key: &str) -> Result<&'a str, String> {
    v[key].as_str().ok_or_else(|| format!("cargo's JSON has no string '{key}'"))
}

/// `cargo metadata --format-version 1 --no-deps` of the manifest (or of the
/// current directory's).
pub fn metadata(manifest_path: Option<&Path>) -> Result<Metadata, String> {
    let mut cmd = Command::new(cargo());
    cmd.args(["metadata", "--format-version", "1", "--no-deps"]);
    if let Some(m) = manifest_path {
        cmd.arg("--manifest-path").arg(m);
    }
    let v = json_output(&mut cmd)?;
    let mut packages = Vec::new();
    for p in v["packages"].as_array().ok_or("cargo metadata: no packages")? {
        let cdylib = p["targets"]
            .as_array()
            .into_iter()
            .flatten()
            .any(|t| t["crate_types"].as_array().into_iter().flatten().any(|c| c == "cdylib"));
        let package =
            Package { name: str_field(p, "name")?.to_string(), manifest_path: str_field(p, "manifest_path")?.into() };
        packages.push((package, cdylib));
    }
    Ok(Metadata {
        workspace_root: str_field(&v, "workspace_root")?.into(),
        target_directory: str_field(&v, "target_directory")?.into(),
        packages,
    })
}

/// The nearest Cargo.toml from the current directory (`cargo locate-project`).
fn nearest_manifest() -> Result<PathBuf, String> {
    let v = json_output(Command::new(cargo()).args(["locate-project"]))?;
    Ok(str_field(&v, "root")?.into())
}

/// The packages to pack: those named with `-p`, else the manifest's own
/// package. Each must have a cdylib target.
pub fn select(meta: &Metadata, manifest_path: Option<&Path>, names: &[String]) -> Result<Vec<Package>, String> {
    let chosen: Vec<&(Package, bool)> = if names.is_empty() {
        let manifest = match manifest_path {
            Some(m) => m.to_path_buf(),
            None => nearest_manifest()?,
        };
        let manifest = manifest.canonicalize().map_err(|e| format!("{}: {e}", manifest.display()))?;
        let found = meta.packages.iter().find(|(p, _)| p.manifest_path.canonicalize().ok().as_ref() == Some(&manifest));
        vec![found.ok_or_else(|| {
            format!("{} is a virtual workspace manifest: name the crates to pack with -p NAME", manifest.display())
        })?]
    } else {
        names
            .iter()
            .map(|n| {
                meta.packages
                    .iter()
                    .find(|(p, _)| &p.name == n)
                    .ok_or_else(|| format!("no package '{n}' in the workspace at {}", meta.workspace_root.display()))
            })
            .collect::<Result<_, _>>()?
    };
    chosen
        .into_iter()
        .map(|(p, cdylib)| {
            if *cdylib {
                Ok(p.clone())
            } else {
                Err(format!(
                    "package '{}' ({}) builds no cdylib: an FMU crate needs `[lib] crate-type = [\"cdylib\"]`",
                    p.name,
                    p.manifest_path.display()
                ))
            }
        })
        .collect()
}

/// The cdylib among `filenames` of a compiler-artifact message.
fn shared_library(artifact: &Value) -> Option<PathBuf> {
    let kinds = artifact["target"]["crate_types"].as_array()?;
    if !kinds.iter().any(|k| k == "cdylib") {
        return None;
    }
    artifact["filenames"]
        .as_array()?
        .iter()
        .filter_map(|f| f.as_str())
        .find(|f| f.ends_with(".so") || f.ends_with(".dylib") || f.ends_with(".dll"))
        .map(PathBuf::from)
}

/// One `cargo build --release --lib` of `packages` with `toolchain`;
/// the built shared library of each package, in order.
fn build_once(
    root: &Path,
    manifest: &Path,
    target: &Path,
    packages: &[Package],
    toolchain: &Toolchain,
) -> Result<Vec<PathBuf>, String> {
    let mut cmd = match toolchain {
        Toolchain::Zig { cargo_zigbuild, triple, glibc } => {
            let mut cmd = Command::new(cargo_zigbuild);
            cmd.env("PATH", path_with_venv(root)).env("CARGO", cargo());
            cmd.args(["build", "--release", "--target", &format!("{triple}.{glibc}")]);
            cmd
        }
        Toolchain::Host => {
            let mut cmd = Command::new(cargo());
            cmd.args(["build", "--release"]);
            cmd
        }
    };
    cmd.arg("--lib").arg("--manifest-path").arg(manifest).arg("--message-format=json-render-diagnostics");
    cmd.env("CARGO_TARGET_DIR", target);
    for p in packages {
        cmd.arg("-p").arg(&p.name);
    }
    // Cargo's progress and diagnostics go to the user; the JSON to us.
    cmd.stdout(Stdio::piped()).stderr(Stdio::inherit());
    let mut child = cmd.spawn().map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    let mut libraries: Vec<Option<PathBuf>> = vec![None; packages.len()];
    for line in BufReader::new(child.stdout.take().expect("piped")).lines() {
        let line = line.map_err(|e| e.to_string())?;
        let Ok(msg) = serde_json::from_str::<Value>(&line) else { continue };
        if msg["reason"] != "compiler-artifact" {
            continue;
        }
        let Some(lib) = shared_library(&msg) else { continue };
        let manifest = msg["manifest_path"].as_str().map(Path::new);
        if let Some(i) = packages.iter().position(|p| Some(p.manifest_path.as_path()) == manifest) {
            libraries[i] = Some(lib);
        }
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    if !status.success() {
        return Err(format!("{cmd:?} failed ({status})"));
    }
    packages
        .iter()
        .zip(libraries)
        .map(|(p, lib)| lib.ok_or_else(|| format!("cargo built no shared library for '{}'", p.name)))
        .collect()
}

/// Build `packages` in release mode with `toolchain` (falling back to the
/// host toolchain, with a warning, when the zig build fails); the built
/// shared library of each package.
pub fn build_release(
    root: &Path,
    manifest: &Path,
    target: &Path,
    packages: &[Package],
    toolchain: &Toolchain,
) -> Result<Vec<PathBuf>, String> {
    match (build_once(root, manifest, target, packages, toolchain), toolchain) {
        (Ok(libs), _) => Ok(libs),
        (Err(e), Toolchain::Zig { .. }) => {
            eprintln!("cargo fmu: warning: the zig build failed ({e}); falling back to the host toolchain");
            build_once(root, manifest, target, packages, &Toolchain::Host)
        }
        (Err(e), Toolchain::Host) => Err(e),
    }
}
