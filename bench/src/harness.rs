//! Load an FMU's shared library with dlopen and drive it through its C API.

use fmi_export::types::*;
use model_description::{Causality, FmiModelDescription, VariableKind};
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Free = unsafe extern "C" fn(fmi2Component);
type Setup = unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status;
type Phase = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type GetReal = unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status;
type SetReal = unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status;

/// The FMU functions the benchmarks call.
pub struct Library {
    _handle: *mut c_void,
    instantiate: Instantiate,
    free: Free,
    setup: Setup,
    enter: Phase,
    exit: Phase,
    pub get_real: GetReal,
    pub set_real: SetReal,
    pub do_step: DoStep,
    guid: CString,
    /// Value references of the outputs, in ModelVariables order.
    pub outputs: Vec<u32>,
    pub description: FmiModelDescription,
}

/// The benchmark's logger: prints errors (C-variadic callers pass the
/// message as the one vararg after "%s", which arrives as this argument on
/// the x86-64 and AArch64 Linux ABIs).
unsafe extern "C" fn print_logger(
    _env: *mut c_void,
    name: fmi2String,
    status: fmi2Status,
    _cat: fmi2String,
    _fmt: fmi2String,
    msg: *const c_char,
) {
    // SAFETY: the FMU passes NUL-terminated strings.
    let (name, msg) = unsafe { (CStr::from_ptr(name).to_string_lossy(), CStr::from_ptr(msg).to_string_lossy()) };
    eprintln!("[{name}] status {status}: {msg}");
}

fn logger() -> fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    // SAFETY: see print_logger.
    Some(unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(print_logger)
    })
}

/// # Safety
/// `handle` must be a live dlopen handle.
unsafe fn symbol<T: Copy>(handle: *mut c_void, name: &str) -> Result<T, String> {
    let c = CString::new(name).unwrap();
    // SAFETY: handle is live; the symbol's type is the FMI 2.0 signature.
    let p = unsafe { libc::dlsym(handle, c.as_ptr()) };
    if p.is_null() {
        return Err(format!("symbol {name} not found"));
    }
    Ok(unsafe { std::mem::transmute_copy::<*mut c_void, T>(&p) })
}

impl Library {
    /// Load from an unpacked FMU directory (modelDescription.xml + binaries/).
    pub fn load(fmu_dir: &Path) -> Result<Library, String> {
        let xml = std::fs::read_to_string(fmu_dir.join("modelDescription.xml")).map_err(|e| e.to_string())?;
        let description = FmiModelDescription::from_xml(&xml).map_err(|e| e.to_string())?;
        let id = description.co_simulation.as_ref().ok_or("not a co-simulation FMU")?.model_identifier.clone();
        let so = fmu_dir.join("binaries/linux64").join(format!("{id}.so"));
        let path = CString::new(so.to_string_lossy().as_bytes()).unwrap();
        // SAFETY: dlopen of an FMU binary; its initialisers are Rust statics only.
        let handle = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if handle.is_null() {
            return Err(format!("dlopen {} failed", so.display()));
        }
        let outputs = description
            .model_variables
            .variables
            .iter()
            .filter(|v| v.causality == Some(Causality::Output) && matches!(v.kind, VariableKind::Real(_)))
            .map(|v| v.value_reference)
            .collect();
        // SAFETY: handle is live; the names are FMI 2.0 functions of these types.
        unsafe {
            Ok(Library {
                instantiate: symbol(handle, "fmi2Instantiate")?,
                free: symbol(handle, "fmi2FreeInstance")?,
                setup: symbol(handle, "fmi2SetupExperiment")?,
                enter: symbol(handle, "fmi2EnterInitializationMode")?,
                exit: symbol(handle, "fmi2ExitInitializationMode")?,
                get_real: symbol(handle, "fmi2GetReal")?,
                set_real: symbol(handle, "fmi2SetReal")?,
                do_step: symbol(handle, "fmi2DoStep")?,
                _handle: handle,
                guid: CString::new(description.guid.clone()).unwrap(),
                outputs,
                description,
            })
        }
    }

    /// Instantiate and initialize one instance (start time 0).
    pub fn initialized_instance(&self, name: &str) -> Instance<'_> {
        let functions = Box::new(fmi2CallbackFunctions {
            logger: logger(),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        });
        let name = CString::new(name).unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (self.instantiate)(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                self.guid.as_ptr(),
                std::ptr::null(),
                &*functions,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed");
        // SAFETY: c is a live instance.
        unsafe {
            assert_eq!((self.setup)(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!((self.enter)(c), 0);
            assert_eq!((self.exit)(c), 0);
        }
        Instance { lib: self, c, _functions: functions, outputs: vec![0.0; self.outputs.len()] }
    }
}

pub struct Instance<'a> {
    lib: &'a Library,
    pub c: fmi2Component,
    _functions: Box<fmi2CallbackFunctions>,
    pub outputs: Vec<f64>,
}

impl Instance<'_> {
    /// One fmi2DoStep and one fmi2GetReal of all outputs: what a master does
    /// per communication step.
    #[inline]
    pub fn step_and_read(&mut self, t: f64, h: f64) {
        // SAFETY: live instance; the arrays have outputs.len() elements.
        unsafe {
            let s = (self.lib.do_step)(self.c, t, h, 1);
            debug_assert_eq!(s, 0);
            (self.lib.get_real)(self.c, self.lib.outputs.as_ptr(), self.lib.outputs.len(), self.outputs.as_mut_ptr());
        }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once.
        unsafe { (self.lib.free)(self.c) };
    }
}
