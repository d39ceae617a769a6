//! Packs FMUs: build each FMU crate as a release cdylib, run its describe
//! binary for the generated files, add the shared library and zip the lot as
//! `target/fmu/<modelIdentifier>.fmu`.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The FMU crates of the workspace, packed in this order (the last four are the
/// Reference FMUs ported to the layer, in `examples/`).
pub const FMU_CRATES: &[&str] =
    &["fmu-plant", "fmu-controller", "fmu-sensors", "dahlquist", "vanderpol", "bouncing-ball", "stair"];

/// The FMI 2.0 platform folder and shared-library name for the build host
/// (standard section 2.4: `binaries/linux64/<id>.so`, `win64/<id>.dll`,
/// `darwin64/<id>.dylib`).
pub fn platform() -> (&'static str, &'static str, &'static str, &'static str) {
    // (folder, built library prefix, extension, FMU binary extension)
    if cfg!(target_os = "windows") {
        ("win64", "", "dll", "dll")
    } else if cfg!(target_os = "macos") {
        ("darwin64", "lib", "dylib", "dylib")
    } else if cfg!(target_pointer_width = "32") {
        ("linux32", "lib", "so", "so")
    } else {
        ("linux64", "lib", "so", "so")
    }
}

/// The workspace root (the parent of this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("packaging sits in the workspace").to_path_buf()
}

/// Where cargo puts build output: CARGO_TARGET_DIR or `<root>/target`.
pub fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"))
}

fn run(cmd: &mut Command) -> Result<String, String> {
    let out = cmd.output().map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{cmd:?} failed ({}):\n{}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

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

impl Toolchain {
    /// Where this toolchain puts release artifacts under `target`.
    pub fn release_dir(&self, target: &Path) -> PathBuf {
        match self {
            Toolchain::Zig { triple, .. } => target.join(triple).join("release"),
            Toolchain::Host => target.join("release"),
        }
    }
}

/// `name` in the project's venv (`<root>/.venv/bin`, where scripts/venv.sh
/// installs cargo-zigbuild and ziglang) or on PATH.
fn find_program(root: &Path, name: &str) -> Option<PathBuf> {
    let venv = root.join(".venv").join("bin").join(name);
    if venv.is_file() {
        return Some(venv);
    }
    std::env::split_paths(&std::env::var_os("PATH")?).map(|d| d.join(name)).find(|p| p.is_file())
}

/// PATH with the venv's bin first, so cargo-zigbuild finds zig (`python3 -m
/// ziglang`, from the venv) without an activated venv.
fn path_with_venv(root: &Path) -> std::ffi::OsString {
    let mut dirs = vec![root.join(".venv").join("bin")];
    if let Some(path) = std::env::var_os("PATH") {
        dirs.extend(std::env::split_paths(&path));
    }
    std::env::join_paths(dirs).unwrap_or_default()
}

/// The toolchain to use: zig where it is available on x86_64 Linux (unless
/// `FMU_HOST_BUILD=1`), else the host's, with a warning saying what that costs.
pub fn choose_toolchain(root: &Path) -> Toolchain {
    if !(cfg!(target_os = "linux") && cfg!(target_arch = "x86_64") && cfg!(target_env = "gnu")) {
        return Toolchain::Host;
    }
    if std::env::var_os("FMU_HOST_BUILD").is_some_and(|v| v == "1") {
        eprintln!("packaging: FMU_HOST_BUILD=1: building for this host's glibc");
        return Toolchain::Host;
    }
    let glibc = std::env::var("FMU_GLIBC").unwrap_or_else(|_| DEFAULT_GLIBC.to_string());
    match find_program(root, "cargo-zigbuild") {
        Some(cargo_zigbuild) => {
            Toolchain::Zig { cargo_zigbuild, triple: "x86_64-unknown-linux-gnu".to_string(), glibc }
        }
        None => {
            eprintln!(
                "packaging: warning: cargo-zigbuild not found (in .venv/bin or on PATH); building with the host \
                 toolchain, so the binaries need this machine's glibc and may not load on older Linux \
                 distributions. `bash scripts/venv.sh` installs cargo-zigbuild and ziglang (GLIBC_{glibc} builds)."
            );
            Toolchain::Host
        }
    }
}

/// Build every FMU crate in release mode with `toolchain`, into cargo's
/// target directory `target`.
pub fn build_release(root: &Path, target: &Path, crates: &[&str], toolchain: &Toolchain) -> Result<(), String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = match toolchain {
        Toolchain::Zig { cargo_zigbuild, triple, glibc } => {
            let mut cmd = Command::new(cargo_zigbuild);
            cmd.env("PATH", path_with_venv(root)).env("CARGO", &cargo);
            cmd.args(["build", "--release", "--target", &format!("{triple}.{glibc}")]);
            cmd
        }
        Toolchain::Host => {
            let mut cmd = Command::new(&cargo);
            cmd.args(["build", "--release"]);
            cmd
        }
    };
    cmd.current_dir(root).env("CARGO_TARGET_DIR", target);
    for c in crates {
        cmd.args(["-p", c]);
    }
    // Let the user see cargo's progress.
    let status = cmd.status().map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{cmd:?} failed ({status})"))
    }
}

/// Every file under `dir`, relative, sorted (so the archive is reproducible).
fn files_under(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).map_err(|e| format!("{}: {e}", d.display()))? {
            let path = entry.map_err(|e| e.to_string())?.path();
            if path.is_dir() {
                stack.push(path);
            } else {
                out.push(path.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Zip the contents of `dir` into `fmu` (paths with '/' separators).
pub fn zip_dir(dir: &Path, fmu: &Path) -> Result<(), String> {
    let file = fs::File::create(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    for rel in files_under(dir)? {
        let name = rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/");
        zip.start_file(name, options).map_err(|e| e.to_string())?;
        let mut bytes = Vec::new();
        fs::File::open(dir.join(&rel)).and_then(|mut f| f.read_to_end(&mut bytes)).map_err(|e| e.to_string())?;
        zip.write_all(&bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// Pack one FMU crate already built with `toolchain` into `<target>/fmu`;
/// returns the .fmu path.
pub fn pack(target: &Path, krate: &str, toolchain: &Toolchain) -> Result<PathBuf, String> {
    let release = toolchain.release_dir(target);
    let staging = target.join("fmu").join("staging").join(krate);
    if staging.exists() {
        fs::remove_dir_all(&staging).map_err(|e| format!("{}: {e}", staging.display()))?;
    }
    fs::create_dir_all(&staging).map_err(|e| e.to_string())?;
    let describe = release.join(format!("{krate}-describe{}", std::env::consts::EXE_SUFFIX));
    let id = run(Command::new(&describe).arg(&staging))?.trim().to_string();
    if id.is_empty() {
        return Err(format!("{} printed no modelIdentifier", describe.display()));
    }
    let (folder, prefix, ext, fmu_ext) = platform();
    let lib = release.join(format!("{prefix}{}.{ext}", krate.replace('-', "_")));
    let bin_dir = staging.join("binaries").join(folder);
    fs::create_dir_all(&bin_dir).map_err(|e| e.to_string())?;
    fs::copy(&lib, bin_dir.join(format!("{id}.{fmu_ext}"))).map_err(|e| format!("{}: {e}", lib.display()))?;
    let fmu = target.join("fmu").join(format!("{id}.fmu"));
    // Write beside and rename, so a reader never sees a half-written archive.
    let partial = fmu.with_extension("fmu.partial");
    zip_dir(&staging, &partial)?;
    fs::rename(&partial, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    // The parameter sets also go beside the .fmu, for users to load.
    let sets = staging.join("resources").join("parameter-sets");
    if sets.is_dir() {
        let dest = target.join("fmu").join("parameter-sets").join(&id);
        fs::create_dir_all(&dest).map_err(|e| e.to_string())?;
        for f in files_under(&sets)? {
            fs::copy(sets.join(&f), dest.join(&f)).map_err(|e| e.to_string())?;
        }
    }
    Ok(fmu)
}

/// Build and pack every FMU crate into `<target dir>/fmu`.
pub fn package_all(root: &Path) -> Result<Vec<PathBuf>, String> {
    package_into(root, &target_dir(root), FMU_CRATES)
}

/// Build `crates` with cargo's target directory `target` and pack them into
/// `<target>/fmu` (a separate `target` lets a test build FMUs while cargo
/// holds the lock of the workspace's own target directory).
pub fn package_into(root: &Path, target: &Path, crates: &[&str]) -> Result<Vec<PathBuf>, String> {
    let toolchain = choose_toolchain(root);
    let built = build_release(root, target, crates, &toolchain);
    let toolchain = match (built, &toolchain) {
        (Ok(()), _) => toolchain,
        (Err(e), Toolchain::Zig { .. }) => {
            eprintln!("packaging: warning: the zig build failed ({e}); falling back to the host toolchain");
            build_release(root, target, crates, &Toolchain::Host)?;
            Toolchain::Host
        }
        (Err(e), Toolchain::Host) => return Err(e),
    };
    let mut fmus = crates.iter().map(|c| pack(target, c, &toolchain)).collect::<Result<Vec<_>, _>>()?;
    for c in crates {
        fmus.push(pack_fmi3(target, c, &toolchain)?);
    }
    Ok(fmus)
}

/// The FMI 3.0 binaries folder for the build host (FMI 3.0 section 2.5.1:
/// `<arch>-<os>`, e.g. `x86_64-linux`).
pub fn fmi3_platform() -> &'static str {
    match (std::env::consts::ARCH, std::env::consts::OS) {
        ("x86_64", "linux") => "x86_64-linux",
        ("aarch64", "linux") => "aarch64-linux",
        ("x86", "linux") => "x86-linux",
        ("x86_64", "windows") => "x86_64-windows",
        ("x86", "windows") => "x86-windows",
        ("x86_64", "macos") => "x86_64-darwin",
        ("aarch64", "macos") => "aarch64-darwin",
        (arch, os) => panic!("no FMI 3.0 platform tuple for {arch}-{os}"),
    }
}

/// Pack the FMI 3.0 FMU of a crate already built: the same binary (it
/// exports the fmi3* symbols too), the FMI 3.0 modelDescription.xml and
/// documentation (`<describe> --fmi3`), as `<target>/fmu/fmi3/<id>.fmu`.
pub fn pack_fmi3(target: &Path, krate: &str, toolchain: &Toolchain) -> Result<PathBuf, String> {
    let release = toolchain.release_dir(target);
    let staging = target.join("fmu").join("staging-fmi3").join(krate);
    if staging.exists() {
        fs::remove_dir_all(&staging).map_err(|e| format!("{}: {e}", staging.display()))?;
    }
    fs::create_dir_all(&staging).map_err(|e| e.to_string())?;
    let describe = release.join(format!("{krate}-describe{}", std::env::consts::EXE_SUFFIX));
    let id = run(Command::new(&describe).arg("--fmi3").arg(&staging))?.trim().to_string();
    if id.is_empty() {
        return Err(format!("{} printed no modelIdentifier", describe.display()));
    }
    let (_, prefix, ext, fmu_ext) = platform();
    let lib = release.join(format!("{prefix}{}.{ext}", krate.replace('-', "_")));
    let bin_dir = staging.join("binaries").join(fmi3_platform());
    fs::create_dir_all(&bin_dir).map_err(|e| e.to_string())?;
    fs::copy(&lib, bin_dir.join(format!("{id}.{fmu_ext}"))).map_err(|e| format!("{}: {e}", lib.display()))?;
    let dir = target.join("fmu").join("fmi3");
    fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let fmu = dir.join(format!("{id}.fmu"));
    let partial = fmu.with_extension("fmu.partial");
    zip_dir(&staging, &partial)?;
    fs::rename(&partial, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    Ok(fmu)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zip_keeps_the_tree_with_forward_slashes_in_sorted_order() {
        let dir = std::env::temp_dir().join(format!("packaging-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("binaries/linux64")).unwrap();
        fs::write(dir.join("modelDescription.xml"), "<x/>").unwrap();
        fs::write(dir.join("binaries/linux64/M.so"), [0u8, 1, 2]).unwrap();
        let fmu = dir.with_extension("fmu");
        zip_dir(&dir, &fmu).unwrap();
        let mut archive = zip::ZipArchive::new(fs::File::open(&fmu).unwrap()).unwrap();
        let names: Vec<String> = (0..archive.len()).map(|i| archive.by_index(i).unwrap().name().to_string()).collect();
        assert_eq!(names, ["binaries/linux64/M.so", "modelDescription.xml"]);
        let mut content = String::new();
        archive.by_name("modelDescription.xml").unwrap().read_to_string(&mut content).unwrap();
        assert_eq!(content, "<x/>");
        let first = fs::read(&fmu).unwrap();
        zip_dir(&dir, &fmu).unwrap();
        assert_eq!(fs::read(&fmu).unwrap(), first, "packing must be reproducible");
        fs::remove_dir_all(&dir).unwrap();
        fs::remove_file(&fmu).unwrap();
    }

    #[test]
    fn platform_folder_is_a_standard_one() {
        let (folder, _, _, _) = platform();
        assert!(["linux64", "linux32", "win64", "darwin64"].contains(&folder));
    }
}
