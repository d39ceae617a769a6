//! The built shared library of AuvDepthPlant exports exactly the FMI 3.0
//! functions of the export layer's one list (`fmi_export::fmi3::api`, which
//! fmi-export/tests/fmi3_api_standard.rs checks against the standard's
//! headers): its dynamic symbol table (`nm -D`) has every one and no other
//! `fmi3*` symbol, and `Fmi3Api::load` finds them all through dlsym.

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

#[test]
fn the_library_exports_exactly_the_listed_fmi3_functions() {
    let so = library();
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .unwrap_or_else(|e| panic!("nm (binutils, scripts/system-packages.sh) failed to run: {e}"));
    assert!(out.status.success(), "nm -D {}: {}", so.display(), String::from_utf8_lossy(&out.stderr));
    // Lines `0000000000123450 T fmi3DoStep`.
    let text = String::from_utf8(out.stdout).unwrap();
    let exported: BTreeSet<&str> =
        text.lines().filter_map(|l| l.split_whitespace().last()).filter(|s| s.starts_with("fmi3")).collect();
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
