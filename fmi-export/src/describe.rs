//! The files an FMU archive holds beside its binary, for one model and one
//! FMI version, taken from the model itself: [`describe`] returns them (the
//! tests read them), and the C symbol [`DESCRIBE_SYMBOL`] that
//! [`export_fmu!`](crate::export_fmu) adds to every FMU binary writes them
//! into a directory, which is how `cargo fmu` packs a crate it has just built
//! (dlopen of the built library, no describe program per crate).

use crate::core::model::FmuModel;
use crate::core::table::validate_table;
use crate::files::{check_parameter_set, parameter_set_json};
use std::ffi::{c_char, c_int, CStr};
use std::path::Path;

/// The name of the C function `export_fmu!` exports beside the `fmi2*` and
/// `fmi3*` ones (no `fmi` prefix: it is not part of either standard, and
/// the FMI symbol tests count only those). Its C signature:
///
/// ```c
/// /* Writes the files of FMI `fmi_version` (2 or 3) into the existing or
///  * new directory `dir` (UTF-8). Returns 0 and puts the modelIdentifier into
///  * `message`, or returns nonzero and puts the error there; `message` has
///  * room for `capacity` bytes and is always NUL-terminated (truncated). */
/// int fmu_export_describe(int fmi_version, const char *dir, char *message, size_t capacity);
/// ```
pub const DESCRIBE_SYMBOL: &str = "fmu_export_describe";

/// The C signature of [`DESCRIBE_SYMBOL`], for a loader.
pub type DescribeFn = unsafe extern "C" fn(c_int, *const c_char, *mut c_char, usize) -> c_int;

/// The FMI version of a description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0: modelDescription.xml with CoSimulation / ModelExchange.
    V2,
    /// FMI 3.0: the same model, the FMI 3.0 schema.
    V3,
}

/// What an FMU archive of one FMI version holds besides its binary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Description {
    /// The modelIdentifier: the binary's and the archive's name.
    pub model_identifier: &'static str,
    /// The archive's files, by path relative to its root ('/' separators):
    /// modelDescription.xml, documentation/index.html and
    /// resources/parameter-sets/<name>.json.
    pub files: Vec<(String, String)>,
}

impl Description {
    /// The text of the file at `path` (e.g. "modelDescription.xml").
    pub fn file(&self, path: &str) -> Option<&str> {
        self.files.iter().find(|(p, _)| p == path).map(|(_, text)| text.as_str())
    }

    /// Write every file under `dir`, creating the folders.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        for (path, text) in &self.files {
            let file = dir.join(path);
            if let Some(parent) = file.parent() {
                std::fs::create_dir_all(parent)?;
            }
            std::fs::write(file, text)?;
        }
        Ok(())
    }
}

/// The description of `M` for FMI `version`, or the first inconsistency of
/// its variable table (naming the row) or of a parameter set. Everything
/// comes from `M::variable_table()`, `M::parameter_sets()` and the
/// constants of [`FmuModel`].
pub fn describe<M: FmuModel>(version: FmiVersion) -> Result<Description, String> {
    // Checked here, before `M::info()` (which panics on a bad table), so
    // that `cargo fmu build` reports it as an error.
    validate_table(&M::variable_table())
        .map_err(|e| format!("{}: invalid variable table: {e}", M::MODEL_IDENTIFIER))?;
    let (xml, documentation) = match version {
        FmiVersion::V2 => (M::info().xml.clone(), crate::fmi2::describe::documentation_html::<M>()),
        FmiVersion::V3 => (crate::fmi3::describe::xml::<M>(), crate::fmi3::describe::documentation_html::<M>()),
    };
    let mut files =
        vec![("modelDescription.xml".to_string(), xml), ("documentation/index.html".to_string(), documentation)];
    for set in M::parameter_sets() {
        check_parameter_set::<M>(&set)?;
        files.push((format!("resources/parameter-sets/{}.json", set.name), parameter_set_json(&set)));
    }
    Ok(Description { model_identifier: M::MODEL_IDENTIFIER, files })
}

/// What the C function [`DESCRIBE_SYMBOL`] does, in safe Rust: describe `M`
/// for FMI `fmi_version` (2 or 3) and write it into `dir`; the
/// modelIdentifier or the error.
pub fn describe_into<M: FmuModel>(fmi_version: c_int, dir: &Path) -> Result<&'static str, String> {
    let version = match fmi_version {
        2 => FmiVersion::V2,
        3 => FmiVersion::V3,
        v => return Err(format!("FMI version {v}: {} is built for FMI 2 and 3", M::MODEL_IDENTIFIER)),
    };
    let description = describe::<M>(version)?;
    description
        .write(dir)
        .map_err(|e| format!("cannot write the description of {} into {}: {e}", M::MODEL_IDENTIFIER, dir.display()))?;
    Ok(description.model_identifier)
}

/// The body of the exported [`DESCRIBE_SYMBOL`]: checks the pointers,
/// catches any panic, and copies the answer into `message`.
///
/// # Safety
/// `dir` must be NULL or a NUL-terminated string; `message` must be NULL or
/// point to `capacity` writable bytes.
pub unsafe fn describe_c<M: FmuModel>(
    fmi_version: c_int,
    dir: *const c_char,
    message: *mut c_char,
    capacity: usize,
) -> c_int {
    let answer = if dir.is_null() {
        Err("dir is NULL".to_string())
    } else {
        // SAFETY: a NUL-terminated string, per the contract.
        match unsafe { CStr::from_ptr(dir) }.to_str() {
            Err(_) => Err("dir is not UTF-8".to_string()),
            Ok(dir) => {
                std::panic::catch_unwind(|| describe_into::<M>(fmi_version, Path::new(dir))).unwrap_or_else(|p| {
                    Err(format!("{}: panic: {}", M::MODEL_IDENTIFIER, crate::shim::panic_message(&*p)))
                })
            }
        }
    };
    let (code, text) = match &answer {
        Ok(id) => (0, *id),
        Err(e) => (1, e.as_str()),
    };
    if !message.is_null() && capacity > 0 {
        let n = text.len().min(capacity - 1);
        // SAFETY: `message` has `capacity` > n bytes, per the contract.
        unsafe {
            std::ptr::copy_nonoverlapping(text.as_ptr() as *const c_char, message, n);
            *message.add(n) = 0;
        }
    }
    code
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::Decay;
    use std::ffi::CString;

    #[test]
    fn both_versions_hold_the_description_and_the_documentation() {
        for (version, marker) in [(FmiVersion::V2, "fmiVersion=\"2.0\""), (FmiVersion::V3, "fmiVersion=\"3.0\"")] {
            let d = describe::<Decay>(version).unwrap();
            assert_eq!(d.model_identifier, Decay::MODEL_IDENTIFIER);
            assert!(d.file("modelDescription.xml").unwrap().contains(marker), "{version:?}");
            assert!(d.file("documentation/index.html").unwrap().contains("<h2>Variables</h2>"));
        }
        assert_eq!(describe::<Decay>(FmiVersion::V2).unwrap().file("modelDescription.xml").unwrap(), Decay::info().xml);
    }

    #[test]
    fn the_c_function_writes_the_files_or_says_why_not() {
        let dir = std::env::temp_dir().join(format!("fmi-export-describe-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let c_dir = CString::new(dir.to_str().unwrap()).unwrap();
        let mut message = [0 as c_char; 64];
        // SAFETY: a valid string and a buffer of the given size.
        let code = unsafe { describe_c::<Decay>(3, c_dir.as_ptr(), message.as_mut_ptr(), message.len()) };
        // SAFETY: describe_c NUL-terminates it.
        let text = unsafe { CStr::from_ptr(message.as_ptr()) }.to_str().unwrap().to_string();
        assert_eq!((code, text.as_str()), (0, Decay::MODEL_IDENTIFIER));
        let xml = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap();
        assert_eq!(xml, describe::<Decay>(FmiVersion::V3).unwrap().file("modelDescription.xml").unwrap());
        // SAFETY: as above; NULL dir is refused; a 4-byte buffer truncates.
        let code = unsafe { describe_c::<Decay>(4, c_dir.as_ptr(), message.as_mut_ptr(), 4) };
        let text = unsafe { CStr::from_ptr(message.as_ptr()) }.to_str().unwrap().to_string();
        assert_eq!((code, text.as_str()), (1, "FMI"));
        let code = unsafe { describe_c::<Decay>(2, std::ptr::null(), message.as_mut_ptr(), message.len()) };
        let text = unsafe { CStr::from_ptr(message.as_ptr()) }.to_str().unwrap().to_string();
        assert_eq!((code, text.as_str()), (1, "dir is NULL"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
