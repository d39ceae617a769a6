//! The built shared library of AuvDepthPlant exports exactly the FMI 3.0
//! functions of the export layer's one list (`fmi_export::fmi3::api`, which
//! fmi-export/tests/fmi3_api_standard.rs checks against the standard's
//! headers): its dynamic symbol table (`nm -D`) has every one and no other
//! `fmi3*` symbol, and `Fmi3Api::load` finds them all through dlsym. Beside
//! the `fmi2*` and `fmi3*` functions it exports exactly one more,
//! `fmu_export_describe` (what `cargo fmu` calls to take the FMU's files from
//! the library), and it writes the files `fmi_export::describe` gives.

use fmi_export::fmi3::api::{Fmi3Api, FUNCTIONS};
use std::collections::BTreeSet;
use std::ffi::{CStr, CString};
use std::path::PathBuf;
use std::process::Command;

/// The cdylib cargo built with this test: `target/<profile>/deps/libfmu_plant.so`,
/// beside the test executable.
fn library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let so = exe.parent().unwrap().join("libfmu_plant.so");
    assert!(so.exists(), "{} not built (crate-type cdylib)", so.display());
    so
}

/// The library's defined dynamic symbols (`nm -D --defined-only`).
fn dynamic_symbols() -> BTreeSet<String> {
    let so = library();
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .unwrap_or_else(|e| panic!("nm (binutils, scripts/system-packages.sh) failed to run: {e}"));
    assert!(out.status.success(), "nm -D {}: {}", so.display(), String::from_utf8_lossy(&out.stderr));
    // Lines `0000000000123450 T fmi3DoStep`.
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines().filter_map(|l| l.split_whitespace().last()).map(String::from).collect()
}

#[test]
fn the_library_exports_exactly_the_listed_fmi3_functions() {
    let symbols = dynamic_symbols();
    let exported: BTreeSet<&str> = symbols.iter().map(String::as_str).filter(|s| s.starts_with("fmi3")).collect();
    let listed: BTreeSet<&str> = FUNCTIONS.iter().map(|f| f.name).collect();
    let missing: Vec<_> = listed.difference(&exported).collect();
    let extra: Vec<_> = exported.difference(&listed).collect();
    assert!(missing.is_empty() && extra.is_empty(), "not exported: {missing:?}; exported, not listed: {extra:?}");
    assert_eq!(exported.len(), 75, "the 75 functions of fmi3FunctionTypes.h");
}

#[test]
fn the_fmi3_loader_finds_every_function_and_they_answer() {
    let path = CString::new(library().to_string_lossy().as_bytes()).unwrap();
    // SAFETY: dlopen of the FMU binary; its initialisers are Rust statics only.
    let handle = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    assert!(!handle.is_null(), "dlopen failed");
    // SAFETY: handle is live (never closed); the names are the FMI 3.0 functions of these types.
    let api = unsafe { Fmi3Api::load(|name| libc::dlsym(handle, name.as_ptr())) }.unwrap();
    // SAFETY: a static string; NULL instances and names are refused, not read.
    unsafe {
        assert_eq!(CStr::from_ptr((api.get_version)()).to_str().unwrap(), "3.0");
        assert_eq!((api.enter_configuration_mode)(std::ptr::null_mut()), 3, "fmi3Error for a NULL instance");
        let refused = (api.instantiate_model_exchange)(
            std::ptr::null(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
            std::ptr::null_mut(),
            None,
        );
        assert!(refused.is_null(), "a NULL instance name must be refused");
    }
}

#[test]
fn the_one_other_export_is_the_describe_function_and_it_writes_the_shipped_files() {
    use fmi_export::describe::{describe, DescribeFn, FmiVersion, DESCRIBE_SYMBOL};
    let symbols = dynamic_symbols();
    let others: Vec<&str> =
        symbols.iter().map(String::as_str).filter(|s| !s.starts_with("fmi2") && !s.starts_with("fmi3")).collect();
    assert_eq!(others, [DESCRIBE_SYMBOL]);
    let path = CString::new(library().to_string_lossy().as_bytes()).unwrap();
    // SAFETY: dlopen of the FMU binary; its initialisers are Rust statics only.
    let handle = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    assert!(!handle.is_null(), "dlopen failed");
    let name = CString::new(DESCRIBE_SYMBOL).unwrap();
    // SAFETY: a live handle; the symbol is export_fmu!'s function of type DescribeFn.
    let f: DescribeFn = unsafe {
        let p = libc::dlsym(handle, name.as_ptr());
        assert!(!p.is_null(), "dlsym {DESCRIBE_SYMBOL}");
        std::mem::transmute::<*mut libc::c_void, DescribeFn>(p)
    };
    let dir = std::env::temp_dir().join(format!("fmu-plant-describe-{}", std::process::id()));
    let c_dir = CString::new(dir.to_str().unwrap()).unwrap();
    for (code, version) in [(2, FmiVersion::V2), (3, FmiVersion::V3)] {
        let _ = std::fs::remove_dir_all(&dir);
        let mut message = [0 as std::ffi::c_char; 256];
        // SAFETY: a NUL-terminated path and a buffer of the given size.
        let rc = unsafe { f(code, c_dir.as_ptr(), message.as_mut_ptr(), message.len()) };
        // SAFETY: the function NUL-terminates within the buffer.
        let text = unsafe { CStr::from_ptr(message.as_ptr()) }.to_str().unwrap().to_string();
        assert_eq!((rc, text.as_str()), (0, "AuvDepthPlant"), "FMI {code}");
        let expected = describe::<fmu_plant::AuvDepthPlant>(version).unwrap();
        assert!(expected.files.len() >= 3, "XML, documentation and the parameter sets");
        for (file, text) in &expected.files {
            let written = std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
            assert_eq!(&written, text, "FMI {code}: {file}");
        }
    }
    let mut message = [0 as std::ffi::c_char; 256];
    // SAFETY: as above.
    let rc = unsafe { f(4, c_dir.as_ptr(), message.as_mut_ptr(), message.len()) };
    let text = unsafe { CStr::from_ptr(message.as_ptr()) }.to_str().unwrap().to_string();
    assert_eq!(rc, 1, "{text}");
    assert!(text.contains("FMI version 4"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}
