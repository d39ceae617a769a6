//! The .fmu archive: stage the files the library describes and the library
//! itself under the standard's binary folder, zip them reproducibly.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The FMI 2.0 binary folder and the FMU binary's extension for the build
/// host (standard section 2.4: binaries/linux64/<id>.so, win64/<id>.dll,
/// darwin64/<id>.dylib).
pub fn fmi2_platform() -> (&'static str, &'static str) {
    if cfg!(target_os = "windows") {
        ("win64", "dll")
    } else if cfg!(target_os = "macos") {
        ("darwin64", "dylib")
    } else if cfg!(target_pointer_width = "32") {
        ("linux32", "so")
    } else {
        ("linux64", "so")
    }
}

/// The FMI 3.0 binaries folder for the build host (FMI 3.0 section 2.5.1:
/// `<arch>-<os>`, e.g. `x86_64-linux`).
pub fn fmi3_platform() -> Result<&'static str, String> {
    Ok(match (std::env::consts::ARCH, std::env::consts::OS) {
        ("x86_64", "linux") => "x86_64-linux",
        ("aarch64", "linux") => "aarch64-linux",
        ("x86", "linux") => "x86-linux",
        ("x86_64", "windows") => "x86_64-windows",
        ("x86", "windows") => "x86-windows",
        ("x86_64", "macos") => "x86_64-darwin",
        ("aarch64", "macos") => "aarch64-darwin",
        (arch, os) => return Err(format!("no FMI 3.0 platform tuple for {arch}-{os}")),
    })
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
                out.push(path.strip_prefix(dir).expect("under dir").to_path_buf());
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Zip the contents of `dir` into `fmu` (paths with '/' separators, fixed
/// timestamps: the same tree gives the same bytes).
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

fn fresh_dir(dir: &Path) -> Result<(), String> {
    if dir.exists() {
        fs::remove_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))
}

/// Pack the FMI `version` (2 or 3) FMU of crate `krate`, built as `library`,
/// into `out`: `<out>/<id>.fmu` (FMI 2.0, and its parameter sets under
/// `<out>/parameter-sets/<id>/`) or `<out>/fmi3/<id>.fmu`. Returns the path.
pub fn pack(out: &Path, krate: &str, library: &Path, version: i32) -> Result<PathBuf, String> {
    let (staging, folder, dest) = match version {
        2 => (out.join("staging").join(krate), fmi2_platform().0, out.to_path_buf()),
        3 => (out.join("staging-fmi3").join(krate), fmi3_platform()?, out.join("fmi3")),
        v => return Err(format!("FMI version {v}: cargo fmu packs FMI 2 and 3")),
    };
    fresh_dir(&staging)?;
    let id = crate::load::describe(library, version, &staging).map_err(|e| format!("{krate}: {e}"))?;
    let bin_dir = staging.join("binaries").join(folder);
    fs::create_dir_all(&bin_dir).map_err(|e| e.to_string())?;
    let binary = bin_dir.join(format!("{id}.{}", fmi2_platform().1));
    fs::copy(library, &binary).map_err(|e| format!("{} -> {}: {e}", library.display(), binary.display()))?;
    fs::create_dir_all(&dest).map_err(|e| format!("{}: {e}", dest.display()))?;
    let fmu = dest.join(format!("{id}.fmu"));
    // Write beside and rename, so a reader never sees a half-written archive.
    let partial = fmu.with_extension("fmu.partial");
    zip_dir(&staging, &partial)?;
    fs::rename(&partial, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let sets = staging.join("resources").join("parameter-sets");
    if version == 2 && sets.is_dir() {
        let dest = out.join("parameter-sets").join(&id);
        fs::create_dir_all(&dest).map_err(|e| e.to_string())?;
        for f in files_under(&sets)? {
            fs::copy(sets.join(&f), dest.join(&f)).map_err(|e| e.to_string())?;
        }
    }
    Ok(fmu)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zip_keeps_the_tree_with_forward_slashes_in_sorted_order() {
        let dir = std::env::temp_dir().join(format!("cargo-fmu-test-{}", std::process::id()));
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
        assert!(["linux64", "linux32", "win64", "darwin64"].contains(&fmi2_platform().0));
    }
}
