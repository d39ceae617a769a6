//! The FMI 3.0 path against the FMI 2.0 path of one FMU binary (it exports
//! both): ns per fmi3DoStep + fmi3GetFloat64(outputs) beside ns per
//! fmi2DoStep + fmi2GetReal(outputs), the two measured in alternating rounds
//! so that the load of a shared machine hits both alike. Prints, asserts nothing.
//!
//! `fmi3-vs-fmi2 --fmu-dir DIR [--library SO] --h 0.01 --steps N --rounds R [--set NAME=VALUE ...]`
//! (DIR: an unpacked FMI 2.0 FMU, as for fmi-harness). `--count fmi2|fmi3`: only N steps
//! of that path, no timing (run it under callgrind for instruction counts).

use bench::harness::Library;
use bench::measure::{arg, ns_per_iteration, parameter_settings};
use fmi_export::fmi3::api::Fmi3Api;
use std::ffi::CString;
use std::path::PathBuf;

fn fail(e: impl std::fmt::Display) -> ! {
    eprintln!("fmi3-vs-fmi2: {e}");
    std::process::exit(2);
}

fn main() {
    let dir: PathBuf = arg("--fmu-dir", String::new()).into();
    let library: Option<PathBuf> = Some(arg("--library", String::new())).filter(|s| !s.is_empty()).map(PathBuf::from);
    let h: f64 = arg("--h", 0.01);
    let steps: usize = arg("--steps", 5_000);
    let rounds: usize = arg("--rounds", 5);
    let settings = parameter_settings().unwrap_or_else(|e| fail(e));
    let lib = Library::load(&dir, library.as_deref()).unwrap_or_else(|e| fail(e));
    let path = CString::new(lib.library_path.to_string_lossy().as_bytes()).unwrap();
    // SAFETY: the library Library::load opened (the same handle comes back).
    let handle = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    if handle.is_null() {
        fail("dlopen failed");
    }
    // SAFETY: handle is live; the names are FMI 3.0 functions of these types.
    let api = unsafe { Fmi3Api::load(|name| libc::dlsym(handle, name.as_ptr())) }.unwrap_or_else(|e| fail(e));
    let (instantiate, enter, exit, free, get, step) = (
        api.instantiate_co_simulation,
        api.enter_initialization_mode,
        api.exit_initialization_mode,
        api.free_instance,
        api.get_float64,
        api.do_step,
    );
    let token = CString::new(lib.description.guid.clone()).unwrap();
    let outputs = lib.outputs.clone();
    let mut out3 = vec![0.0; outputs.len()];
    let mut inst2 = lib.initialized_instance("fmi2", &settings).unwrap_or_else(|e| fail(e));
    if !settings.is_empty() {
        eprintln!("fmi3-vs-fmi2: --set applies to the FMI 2.0 instance only; the FMI 3.0 one keeps the defaults");
    }
    // SAFETY: valid strings; no logger (errors show as statuses).
    let c3 = unsafe {
        instantiate(
            c"fmi3".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        )
    };
    if c3.is_null() {
        fail("fmi3InstantiateCoSimulation failed");
    }
    // SAFETY: live instance.
    unsafe {
        if enter(c3, 0, 0.0, 0.0, 0, 0.0) != 0 || exit(c3) != 0 {
            fail("FMI 3.0 initialization failed");
        }
    }
    let (mut t2, mut t3) = (0.0, 0.0);
    let (mut worst2, mut worst3) = (0, 0);
    let count: String = arg("--count", String::new());
    if !count.is_empty() {
        for _ in 0..steps {
            if count == "fmi3" {
                let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
                // SAFETY: live instance; the arrays have outputs.len() elements.
                let s = unsafe {
                    step(c3, t3, h, 1, &mut e, &mut term, &mut early, &mut last).max(get(
                        c3,
                        outputs.as_ptr(),
                        outputs.len(),
                        out3.as_mut_ptr(),
                        out3.len(),
                    ))
                };
                worst3 = worst3.max(s);
                t3 += h;
            } else {
                worst2 = worst2.max(inst2.step_and_read(t2, h));
                t2 += h;
            }
        }
        if worst2 != 0 || worst3 != 0 {
            fail(format!("a step failed (FMI 2.0 status {worst2}, FMI 3.0 status {worst3})"));
        }
        // SAFETY: live instance, freed once.
        unsafe { free(c3) };
        return;
    }
    let (mut ns2, mut ns3) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        ns2.push(ns_per_iteration(3, steps, |_| {
            worst2 = worst2.max(inst2.step_and_read(t2, h));
            t2 += h;
        }));
        ns3.push(ns_per_iteration(3, steps, |_| {
            let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
            // SAFETY: live instance; the arrays have outputs.len() elements.
            let s = unsafe {
                step(c3, t3, h, 1, &mut e, &mut term, &mut early, &mut last).max(get(
                    c3,
                    outputs.as_ptr(),
                    outputs.len(),
                    out3.as_mut_ptr(),
                    out3.len(),
                ))
            };
            worst3 = worst3.max(s);
            t3 += h;
        }));
    }
    if worst2 != 0 || worst3 != 0 {
        fail(format!("a step failed (FMI 2.0 status {worst2}, FMI 3.0 status {worst3})"));
    }
    // SAFETY: live instance, freed once.
    unsafe { free(c3) };
    let median = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v[v.len() / 2]
    };
    let (a, b) = (median(&mut ns2), median(&mut ns3));
    println!(
        "{}: fmi2DoStep+fmi2GetReal {a:.1} ns, fmi3DoStep+fmi3GetFloat64 {b:.1} ns per step ({} outputs): FMI 3.0 / FMI 2.0 = {:.3}",
        lib.description.model_name,
        outputs.len(),
        b / a
    );
}
