//! Packs FMUs: build each FMU crate as a release cdylib, run its describe
//! binary for the generated files, add the shared library and zip the lot as
//! `target/fmu/<modelIdentifier>.fmu`.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The FMU crates of the workspace, packed in this order.
pub const FMU_CRATES: &[&str] = &["fmu-plant", "fmu-controller"];

/// The FMI 2.0 platform folder and shared-library name for the build host
/// (standard section 2.4: binaries/linux64/<id>.so, win64/<id>.dll,
/// darwin64/<id>.dylib).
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

/// Build every FMU crate in release mode.
pub fn build_release(root: &Path, crates: &[&str]) -> Result<(), String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).args(["build", "--release"]);
    for c in crates {
        cmd.args(["-p", c]);
    }
    // Let the user see cargo's progress.
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("cargo build --release failed ({status})"))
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

/// Pack one already-built FMU crate; returns the .fmu path.
pub fn pack(root: &Path, krate: &str) -> Result<PathBuf, String> {
    let target = target_dir(root);
    let release = target.join("release");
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

/// Build and pack every FMU crate.
pub fn package_all(root: &Path) -> Result<Vec<PathBuf>, String> {
    build_release(root, FMU_CRATES)?;
    FMU_CRATES.iter().map(|c| pack(root, c)).collect()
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
