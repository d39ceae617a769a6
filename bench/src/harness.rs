//! Load an FMU's shared library with dlopen and drive it through its C API.

use fmi_export::fmi2::api::Fmi2Api;
use fmi_export::fmi2::types::*;
use model_description::{Causality, FmiModelDescription, VariableKind};
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};

/// An FMU's shared library and its C API (the export layer's one list of
/// FMI 2.0 functions, resolved with dlsym).
pub struct Library {
    _handle: *mut c_void,
    pub api: Fmi2Api,
    /// The shared library that was loaded (for the benchmark's report).
    pub library_path: PathBuf,
    guid: CString,
    /// Value references of the Real outputs, in ModelVariables order.
    pub outputs: Vec<u32>,
    /// Value references of the Integer and Enumeration outputs (e.g. Stair's counter).
    pub integer_outputs: Vec<u32>,
    /// Value references and start values of the Real inputs, in ModelVariables order.
    pub inputs: Vec<(u32, f64)>,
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

impl Library {
    /// Load from an unpacked FMU directory (modelDescription.xml + binaries/):
    /// its `binaries/linux64/<modelIdentifier>.so`, or `library` instead (another
    /// build of the same model, e.g. the host-toolchain one, to compare).
    pub fn load(fmu_dir: &Path, library: Option<&Path>) -> Result<Library, String> {
        let md = fmu_dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md).map_err(|e| format!("{}: {e}", md.display()))?;
        let description = FmiModelDescription::from_xml(&xml).map_err(|e| e.to_string())?;
        let id = description.co_simulation.as_ref().ok_or("not a co-simulation FMU")?.model_identifier.clone();
        let so = match library {
            Some(l) => l.to_path_buf(),
            None => fmu_dir.join("binaries/linux64").join(format!("{id}.so")),
        };
        let so = so.canonicalize().map_err(|e| format!("{}: {e}", so.display()))?;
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
        let integer_outputs = description
            .model_variables
            .variables
            .iter()
            .filter(|v| v.causality == Some(Causality::Output))
            .filter(|v| matches!(v.kind, VariableKind::Integer(_) | VariableKind::Enumeration(_)))
            .map(|v| v.value_reference)
            .collect();
        let inputs = description
            .model_variables
            .variables
            .iter()
            .filter(|v| v.causality == Some(Causality::Input))
            .filter_map(|v| match &v.kind {
                VariableKind::Real(r) => Some((v.value_reference, r.start.unwrap_or(0.0))),
                _ => None,
            })
            .collect();
        // SAFETY: handle is live; the names are FMI 2.0 functions of these types.
        let api = unsafe { Fmi2Api::load(|name| libc::dlsym(handle, name.as_ptr()))? };
        Ok(Library {
            api,
            library_path: so,
            _handle: handle,
            guid: CString::new(description.guid.clone()).unwrap(),
            outputs,
            integer_outputs,
            inputs,
            description,
        })
    }

    fn variable(&self, name: &str) -> Result<&model_description::ScalarVariable, String> {
        self.description
            .model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| format!("no variable {name:?} in the model description"))
    }

    /// Set `name` to `value` on the instance `c` through fmi2SetReal,
    /// fmi2SetInteger (Integer and Enumeration) or fmi2SetBoolean, resolved
    /// from the model description (with `read_back`: check it with the
    /// matching fmi2GetXXX instead, which the Instantiated state forbids).
    ///
    /// # Safety
    /// `c` must be a live instance of this library.
    unsafe fn set_or_check(&self, c: fmi2Component, name: &str, value: &str, read_back: bool) -> Result<(), String> {
        let v = self.variable(name)?;
        let vr = [v.value_reference];
        let bad = |e: String| format!("{name} = {value}: {e}");
        let status = |s: fmi2Status, f: &str| if s == 0 { Ok(()) } else { Err(bad(format!("{f} returned {s}"))) };
        let differs = |back: String| Err(bad(format!("reads back as {back}")));
        // SAFETY: live instance; one-element arrays.
        unsafe {
            match &v.kind {
                VariableKind::Real(_) => {
                    let x: f64 = value.parse().map_err(|e| bad(format!("{e}")))?;
                    if !read_back {
                        return status((self.api.set_real)(c, vr.as_ptr(), 1, &x), "fmi2SetReal");
                    }
                    let mut back = f64::NAN;
                    status((self.api.get_real)(c, vr.as_ptr(), 1, &mut back), "fmi2GetReal")?;
                    if back != x {
                        return differs(back.to_string());
                    }
                }
                VariableKind::Integer(_) | VariableKind::Enumeration(_) => {
                    let x: i32 = value.parse().map_err(|e| bad(format!("{e}")))?;
                    if !read_back {
                        return status((self.api.set_integer)(c, vr.as_ptr(), 1, &x), "fmi2SetInteger");
                    }
                    let mut back = i32::MIN;
                    status((self.api.get_integer)(c, vr.as_ptr(), 1, &mut back), "fmi2GetInteger")?;
                    if back != x {
                        return differs(back.to_string());
                    }
                }
                VariableKind::Boolean(_) => {
                    let x = crate::measure::parse_bool(value).map_err(bad)? as fmi2Boolean;
                    if !read_back {
                        return status((self.api.set_boolean)(c, vr.as_ptr(), 1, &x), "fmi2SetBoolean");
                    }
                    let mut back = -1;
                    status((self.api.get_boolean)(c, vr.as_ptr(), 1, &mut back), "fmi2GetBoolean")?;
                    if back != x {
                        return differs(back.to_string());
                    }
                }
                VariableKind::String(_) => return Err(bad("String variables are not supported".into())),
            }
        }
        Ok(())
    }

    /// Instantiate and initialize one instance (start time 0), with
    /// `settings` (name, value) applied between fmi2Instantiate and
    /// fmi2SetupExperiment and read back in Initialization Mode.
    pub fn initialized_instance(&self, name: &str, settings: &[(String, String)]) -> Result<Instance<'_>, String> {
        self.initialized_as(name, settings, FMI2_CO_SIMULATION)
    }

    /// The value reference of the variable `name`.
    pub fn value_reference(&self, name: &str) -> Result<u32, String> {
        Ok(self.variable(name)?.value_reference)
    }

    /// As [`Library::initialized_instance`] for `kind` (fmi2CoSimulation or
    /// fmi2ModelExchange; an ME instance is left in Continuous-Time Mode).
    pub fn initialized_as(
        &self,
        name: &str,
        settings: &[(String, String)],
        kind: fmi2Type,
    ) -> Result<Instance<'_>, String> {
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
            (self.api.instantiate)(name.as_ptr(), kind, self.guid.as_ptr(), std::ptr::null(), &*functions, 0, 0)
        };
        if c.is_null() {
            return Err("fmi2Instantiate failed".into());
        }
        // Owned from here, so an error below frees it.
        let inst = Instance {
            lib: self,
            c,
            _functions: functions,
            outputs: vec![0.0; self.outputs.len()],
            integer_outputs: vec![0; self.integer_outputs.len()],
        };
        let ok = |s: fmi2Status, f: &str| if s == 0 { Ok(()) } else { Err(format!("{f} returned {s}")) };
        // SAFETY: c is a live instance of this library.
        unsafe {
            for (n, v) in settings {
                self.set_or_check(c, n, v, false)?;
            }
            ok((self.api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment")?;
            ok((self.api.enter_initialization_mode)(c), "fmi2EnterInitializationMode")?;
            for (n, v) in settings {
                self.set_or_check(c, n, v, true)?;
            }
            ok((self.api.exit_initialization_mode)(c), "fmi2ExitInitializationMode")?;
            if kind == FMI2_MODEL_EXCHANGE {
                let mut info = fmi2EventInfo::default();
                ok((self.api.new_discrete_states)(c, &mut info), "fmi2NewDiscreteStates")?;
                ok((self.api.enter_continuous_time_mode)(c), "fmi2EnterContinuousTimeMode")?;
            }
        }
        Ok(inst)
    }
}

pub struct Instance<'a> {
    lib: &'a Library,
    pub c: fmi2Component,
    _functions: Box<fmi2CallbackFunctions>,
    pub outputs: Vec<f64>,
    pub integer_outputs: Vec<i32>,
}

impl Instance<'_> {
    /// One fmi2DoStep and one fmi2GetReal of all Real outputs (and one
    /// fmi2GetInteger of the Integer outputs, if any): what a master does
    /// per communication step. Returns the worst of the statuses (a failing
    /// step must not pass for a cheap one).
    #[inline]
    pub fn step_and_read(&mut self, t: f64, h: f64) -> fmi2Status {
        let lib = self.lib;
        // SAFETY: live instance; the arrays have the lengths passed.
        unsafe {
            let mut s = (lib.api.do_step)(self.c, t, h, 1);
            if !lib.outputs.is_empty() {
                let g = (lib.api.get_real)(self.c, lib.outputs.as_ptr(), lib.outputs.len(), self.outputs.as_mut_ptr());
                s = s.max(g);
            }
            if !lib.integer_outputs.is_empty() {
                let n = lib.integer_outputs.len();
                let g =
                    (lib.api.get_integer)(self.c, lib.integer_outputs.as_ptr(), n, self.integer_outputs.as_mut_ptr());
                s = s.max(g);
            }
            s
        }
    }

    /// The first output read (Real if any, else Integer), for printing.
    pub fn first_output(&self) -> String {
        match (self.outputs.first(), self.integer_outputs.first()) {
            (Some(x), _) => x.to_string(),
            (None, Some(n)) => n.to_string(),
            (None, None) => String::new(),
        }
    }
}

impl Instance<'_> {
    /// The closed-loop call pattern of a master: set `values` of the inputs
    /// `vrs` (in one fmi2SetReal, or one call per input), fmi2DoStep, then
    /// fmi2GetReal of the one output `out` the other FMU needs.
    #[inline]
    pub fn set_step_get(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        one_by_one: bool,
        t: f64,
        h: f64,
        out: u32,
    ) -> fmi2Status {
        let api = &self.lib.api;
        // SAFETY: live instance; the arrays have the lengths passed.
        unsafe {
            let mut worst = 0;
            if one_by_one {
                for (vr, v) in vrs.iter().zip(values) {
                    worst = worst.max((api.set_real)(self.c, vr, 1, v));
                }
            } else {
                worst = (api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr());
            }
            worst = worst.max((api.do_step)(self.c, t, h, 1));
            worst.max((api.get_real)(self.c, &out, 1, self.outputs.as_mut_ptr()))
        }
    }

    /// A Gauss-Seidel master's order on the FMU it updates first: set `values`
    /// of the inputs `vrs` (one fmi2SetReal), fmi2GetReal of the output `out`
    /// at those inputs (for the other FMU), then fmi2DoStep.
    #[inline]
    pub fn set_get_step(&mut self, vrs: &[u32], values: &[f64], t: f64, h: f64, out: u32) -> fmi2Status {
        let api = &self.lib.api;
        // SAFETY: live instance; the arrays have the lengths passed.
        unsafe {
            let mut worst = (api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr());
            worst = worst.max((api.get_real)(self.c, &out, 1, self.outputs.as_mut_ptr()));
            worst.max((api.do_step)(self.c, t, h, 1))
        }
    }

    /// One fmi2SetReal of `values` of the inputs `vrs`.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        // SAFETY: live instance; the arrays have the lengths passed.
        unsafe { (self.lib.api.set_real)(self.c, vrs.as_ptr(), vrs.len().min(values.len()), values.as_ptr()) }
    }

    /// fmi2DoStep, then fmi2GetReal of the one output `out`: the step and the
    /// read without any set (what the Gauss-Seidel order costs beyond).
    #[inline]
    pub fn step_get(&mut self, t: f64, h: f64, out: u32) -> fmi2Status {
        let api = &self.lib.api;
        // SAFETY: live instance; the array has the length passed.
        unsafe {
            let worst = (api.do_step)(self.c, t, h, 1);
            worst.max((api.get_real)(self.c, &out, 1, self.outputs.as_mut_ptr()))
        }
    }

    /// One fmi2GetDerivatives of a Model Exchange instance into `dx`.
    #[inline]
    pub fn derivatives(&mut self, dx: &mut [f64]) -> fmi2Status {
        // SAFETY: live instance; dx has dx.len() elements.
        unsafe { (self.lib.api.get_derivatives)(self.c, dx.as_mut_ptr(), dx.len()) }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once.
        unsafe { (self.lib.api.free_instance)(self.c) };
    }
}
