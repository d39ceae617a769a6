//! The FMU's files from the built library itself: dlopen it and call the
//! `fmu_export_describe` function that fmi-export's `export_fmu!` exports.

use std::ffi::{c_char, c_int, CStr, CString};
use std::path::Path;

/// The exported function's name (fmi-export's `describe::DESCRIBE_SYMBOL`).
pub const DESCRIBE_SYMBOL: &str = "fmu_export_describe";

/// Write the files of FMI `version` (2 or 3) of the model in `library`
/// into `dir`; its modelIdentifier.
pub fn describe(library: &Path, version: i32, dir: &Path) -> Result<String, String> {
    let lib = CString::new(library.to_string_lossy().as_bytes()).map_err(|_| "a library path with NUL".to_string())?;
    let out = CString::new(dir.to_string_lossy().as_bytes()).map_err(|_| "an output path with NUL".to_string())?;
    let symbol = CString::new(DESCRIBE_SYMBOL).expect("no NUL");
    let mut message = vec![0 as c_char; 64 * 1024];
    // SAFETY: NUL-terminated strings; `message` has message.len() bytes.
    let code = unsafe { call(&lib, &symbol, version, &out, &mut message) }.map_err(|e| {
        format!(
            "{e}\ncargo fmu reads the model's description from the built library, so the library must be built for \
             a platform this machine can load ({}-{}), and the crate must call fmi_export::export_fmu!",
            std::env::consts::ARCH,
            std::env::consts::OS
        )
    })?;
    // SAFETY: the function NUL-terminates within the buffer.
    let text = unsafe { CStr::from_ptr(message.as_ptr()) }.to_string_lossy().into_owned();
    if code == 0 {
        Ok(text)
    } else {
        Err(text)
    }
}

/// dlopen `library`, look up `symbol` and call it.
///
/// # Safety
/// `library` must be a shared library whose initialisers are safe to run in
/// this process, and `symbol`, if it exports it, of fmi-export's
/// `DescribeFn` type.
#[cfg(unix)]
unsafe fn call(
    library: &CStr,
    symbol: &CStr,
    version: i32,
    dir: &CStr,
    message: &mut [c_char],
) -> Result<c_int, String> {
    type DescribeFn = unsafe extern "C" fn(c_int, *const c_char, *mut c_char, usize) -> c_int;
    let dlerror = || {
        // SAFETY: dlerror returns NULL or a NUL-terminated string.
        let e = unsafe { libc::dlerror() };
        if e.is_null() {
            "unknown error".to_string()
        } else {
            unsafe { CStr::from_ptr(e) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: per the contract. The handle is never closed: the process is
    // short-lived and a Rust library's thread-local destructors may outlive dlclose.
    let handle = unsafe { libc::dlopen(library.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    if handle.is_null() {
        return Err(format!("cannot load {}: {}", library.to_string_lossy(), dlerror()));
    }
    // SAFETY: a live handle and a NUL-terminated name.
    let f = unsafe { libc::dlsym(handle, symbol.as_ptr()) };
    if f.is_null() {
        return Err(format!(
            "{} does not export {} (is fmi_export::export_fmu! called in the crate?)",
            library.to_string_lossy(),
            symbol.to_string_lossy()
        ));
    }
    // SAFETY: the symbol has this type (per the contract); the arguments meet its contract.
    let f: DescribeFn = unsafe { std::mem::transmute::<*mut libc::c_void, DescribeFn>(f) };
    Ok(unsafe { f(version, dir.as_ptr(), message.as_mut_ptr(), message.len()) })
}

/// Not on this platform: say so.
///
/// # Safety
/// None needed; it calls nothing.
#[cfg(not(unix))]
unsafe fn call(library: &CStr, _: &CStr, _: i32, _: &CStr, _: &mut [c_char]) -> Result<c_int, String> {
    Err(format!("cannot load {}: cargo fmu loads libraries with dlopen (Unix only)", library.to_string_lossy()))
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    /// This process's libc, as a shared library on disk (from /proc/self/maps).
    fn mapped_libc() -> std::path::PathBuf {
        let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
        let line = maps.lines().find(|l| l.contains("/libc.so") || l.contains("/libc-")).expect("libc mapped");
        line.split_whitespace().last().unwrap().into()
    }

    #[test]
    fn a_library_built_for_another_machine_is_a_clear_error() {
        let dir = std::env::temp_dir().join(format!("cargo-fmu-load-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A real shared library whose ELF header says aarch64 (e_machine, bytes 18-19: 183).
        let mut bytes = std::fs::read(mapped_libc()).unwrap();
        bytes[18..20].copy_from_slice(&183u16.to_le_bytes());
        let foreign = dir.join("libforeign.so");
        std::fs::write(&foreign, bytes).unwrap();
        let e = describe(&foreign, 2, &dir).unwrap_err();
        assert!(e.contains(&format!("cannot load {}", foreign.display())), "{e}");
        let host = format!("({}-{})", std::env::consts::ARCH, std::env::consts::OS);
        assert!(e.contains(&format!("must be built for a platform this machine can load {host}")), "{e}");
        // A library that loads but is no FMU of fmi-export.
        let e = describe(&mapped_libc(), 2, &dir).unwrap_err();
        assert!(e.contains("does not export fmu_export_describe"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
